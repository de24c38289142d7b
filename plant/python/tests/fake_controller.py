"""A minimal stand-in for the mannhil controller, so the plant's tests need no Rust build.

It answers the plant's ``Hello`` with a ``HelloAck`` it is given the fields
of, then answers every state with one control computed by ``law`` until the
plant's END state, optionally ending the run itself at a tick.
"""

import ctypes
import os
import subprocess
import sys
import time
from pathlib import Path

from mannhil_plant import wire
from mannhil_plant.endpoint import create_node, hello_service, now_ns, step_service

#: plant/python: the folder ``python -m mannhil_plant`` runs from.
PACKAGE_ROOT = Path(__file__).resolve().parents[1]


def copy(struct_type, ptr):
    """A private copy of the ``struct_type`` at ``ptr`` (a sample's memory)."""
    out = struct_type()
    ctypes.memmove(ctypes.byref(out), ptr, ctypes.sizeof(out))
    return out


def start_plant(args, env_run_id=None) -> subprocess.Popen:
    """Starts ``python args…`` from plant/python (on PYTHONPATH), stderr piped."""
    env = dict(os.environ, PYTHONPATH=str(PACKAGE_ROOT))
    if env_run_id is not None:
        env["MANNHIL_RUN_ID"] = f"{env_run_id:016x}"
    return subprocess.Popen([sys.executable, *args], cwd=PACKAGE_ROOT, env=env,
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)


class FakeController:
    """The controller side of one run (lockstep unless ``clock`` says otherwise)."""

    def __init__(self, run_id, steps=100, rate_hz=1000.0, clock=wire.CLOCK_LOCKSTEP,
                 accept=True, reason="", law=None, end_at=None, quiet_at=None):
        self.run_id, self.steps, self.rate_hz, self.clock = run_id, steps, rate_hz, clock
        self.accept, self.reason, self.end_at, self.quiet_at = accept, reason, end_at, quiet_at
        self.law = law or (lambda tick, state: ([0.0] * state.m, 0.0))
        node = create_node("mannhil-fake-controller")
        self.node = node
        self.hello_sub = (hello_service(node, run_id, "hello", wire.Hello)
                          .subscriber_builder().history_request(1).create())
        self.ack_pub = hello_service(node, run_id, "hello_ack", wire.HelloAck).publisher_builder().create()
        self.state_sub = step_service(node, run_id, "state", wire.StateMsg).subscriber_builder().create()
        self.control_pub = (step_service(node, run_id, "control", wire.ControlMsg)
                            .publisher_builder().max_loaned_samples(1).create())
        self.hello = None
        self.states = []

    def serve(self, timeout_s=20.0):
        """Answers the Hello, then every state until the plant's END (or ``timeout_s``).

        With ``quiet_at``, it returns without answering the first state of that tick or later.
        """
        give_up = now_ns() + int(timeout_s * 1e9)
        while self.hello is None:
            sample = self.hello_sub.receive()
            if sample is not None:
                self.hello = copy(wire.Hello, sample.payload_ptr)
                sample.delete()
            elif now_ns() > give_up:
                raise TimeoutError("no Hello")
            else:
                time.sleep(200e-6)
        period_ns = round(1e9 / self.rate_hz)
        ack = wire.HelloAck(accepted=int(self.accept), clock_mode=self.clock, rate_hz=self.rate_hz,
                            period_ns=period_ns, deadline_ns=period_ns, steps=self.steps,
                            peer_timeout_ns=200_000_000, n=self.hello.n, m=self.hello.m)
        wire.put_str(ack.reason, self.reason)
        self.ack_pub.send_copy(ack)
        if not self.accept:
            return
        seq = 0
        while now_ns() < give_up:
            sample = self.state_sub.receive()
            if sample is None:
                continue
            hdr = copy(wire.StepHeader, sample.user_header_ptr)
            msg = copy(wire.StateMsg, sample.payload_ptr)
            sample.delete()
            self.states.append((hdr, msg))
            if hdr.flags & wire.FLAG_END or (self.quiet_at is not None and hdr.tick >= self.quiet_at):
                return
            self.answer(hdr, msg, seq)
            seq += 1
        raise TimeoutError("no END state")

    def close(self):
        """Closes every port and the node, as a controller process that exits."""
        del self.hello_sub, self.ack_pub, self.state_sub, self.control_pub, self.node

    def answer(self, hdr, state, seq):
        """Publishes the control answering ``state`` (an END at tick ``end_at``)."""
        u, s = self.law(hdr.tick, state)
        sample = self.control_pub.loan_uninit()
        ctypes.memset(sample.payload_ptr, 0, ctypes.sizeof(wire.ControlMsg))
        msg = sample.payload().contents
        msg.state_seq = hdr.seq
        msg.m, msg.n, msg.s = len(u), self.hello.n, s
        msg.u[: len(u)] = u
        head = sample.user_header().contents
        head.protocol_version, head.run_id, head.seq, head.tick = wire.PROTOCOL_VERSION, self.run_id, seq, hdr.tick
        if self.end_at is not None and hdr.tick == self.end_at[0]:
            head.flags = wire.FLAG_END
            msg.end_code = self.end_at[1]
            wire.put_str(msg.end_text, self.end_at[2])
        head.publish_ns = now_ns()
        sample.assume_init().send()
