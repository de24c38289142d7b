"""The Zenoh endpoint's session config (from MANNHIL_ZENOH_*, as the Rust SDK
builds it) and its decoding of a control payload (version first, then length)."""

import ctypes
import json
import os
import unittest
from unittest import mock

from mannhil_plant import wire
from mannhil_plant.endpoint import PlantError
from mannhil_plant.zenoh_endpoint import config_entries, decode_control


def _entries(env):
    with mock.patch.dict(os.environ, env, clear=False):
        return dict(config_entries())


class SessionConfig(unittest.TestCase):
    def test_defaults_listen_nowhere_and_scout_nothing(self):
        keys = {k: "" for k in os.environ if k.startswith("MANNHIL_ZENOH_")}
        e = _entries(keys)
        self.assertEqual(json.loads(e["mode"]), "peer")
        self.assertEqual(json.loads(e["listen/endpoints"]), [])
        self.assertEqual(e["scouting/multicast/enabled"], "false")
        self.assertEqual(e["transport/link/tx/lease"], "1000")
        self.assertNotIn("transport/link/tls/root_ca_certificate", e)

    def test_endpoints_lease_and_mutual_tls_reach_the_config(self):
        e = _entries({
            "MANNHIL_ZENOH_CONNECT": "tcp/10.0.0.1:7447,tls/10.0.0.1:7448",
            "MANNHIL_ZENOH_LEASE_MS": "500",
            "MANNHIL_ZENOH_TLS_ROOT_CA": "/ca.pem",
            "MANNHIL_ZENOH_TLS_CERTIFICATE": "/c.pem",
            "MANNHIL_ZENOH_TLS_PRIVATE_KEY": "/k.pem",
            "MANNHIL_ZENOH_TLS_MUTUAL": "true",
        })
        self.assertEqual(json.loads(e["connect/endpoints"]),
                         ["tcp/10.0.0.1:7447", "tls/10.0.0.1:7448"])
        self.assertEqual(e["transport/link/tx/lease"], "500")
        self.assertEqual(json.loads(e["transport/link/tls/connect_certificate"]), "/c.pem")
        self.assertEqual(json.loads(e["transport/link/tls/listen_private_key"]), "/k.pem")
        self.assertEqual(e["transport/link/tls/enable_mtls"], "true")

    def test_a_bad_mode_or_lease_is_named(self):
        for env, name in [({"MANNHIL_ZENOH_MODE": "router"}, "MANNHIL_ZENOH_MODE"),
                          ({"MANNHIL_ZENOH_LEASE_MS": "0"}, "MANNHIL_ZENOH_LEASE_MS")]:
            with self.assertRaises(PlantError) as caught:
                _entries(env)
            self.assertIn(name, str(caught.exception))


class Decoding(unittest.TestCase):
    def payload(self, version=wire.PROTOCOL_VERSION, cut=0):
        hdr = wire.StepHeader(protocol_version=version, seq=7, run_id=0x2A)
        msg = wire.ControlMsg(state_seq=6, m=1)
        data = bytes(hdr) + bytes(msg)
        return data[: len(data) - cut]

    def test_a_control_survives_the_bytes(self):
        c = decode_control(self.payload())
        self.assertEqual((c.user_header().contents.seq, c.payload().contents.state_seq), (7, 6))

    def test_another_version_and_a_short_payload_are_violations(self):
        for data, words in [(self.payload(version=wire.PROTOCOL_VERSION - 1), "protocol_version"),
                            (self.payload(cut=8), "expected"),
                            (b"\0" * 10, "shorter than a StepHeader")]:
            with self.assertRaises(PlantError) as caught:
                decode_control(data)
            self.assertEqual(caught.exception.code, wire.END_PROTOCOL_VIOLATION)
            self.assertIn(words, str(caught.exception))
        self.assertEqual(ctypes.sizeof(wire.StepHeader), 48)


if __name__ == "__main__":
    unittest.main()
