"""The hidden ``--fault KIND@TICK`` test option: a plant that misbehaves on purpose.

The end-to-end tests (``tests/external_plant.rs``) use it to check that the
controller detects each fault and stops in bounded time.
"""

import os
import signal
import time

from . import wire
from .endpoint import PlantError, now_ns

#: The fault kinds.
FAULTS = ("wrong-seq", "wrong-run-id", "wrong-version", "nan-state", "hang", "die")
#: A hanging plant lingers at most this long, s, so a test never leaks it.
HANG_LIMIT_S = 60.0
#: How often a hanging plant looks whether the controller left, s.
HANG_POLL_S = 0.05


def inject(fault: str, loop) -> None:
    """Test-only faults of ``--fault KIND@TICK`` that act before a state is published.

    ``nan-state`` is applied to the payload by :meth:`TickLoop.publish`.
    """
    ep = loop.ep
    if fault == "die":
        os.kill(os.getpid(), signal.SIGKILL)
    elif fault == "hang":
        # Stop publishing but stay alive (the services open) until the
        # controller gives up, or HANG_LIMIT_S at most.
        give_up = now_ns() + int(HANG_LIMIT_S * 1e9)
        while now_ns() < give_up and ep.controller_alive() and not loop.stop.requested:
            time.sleep(HANG_POLL_S)
        raise PlantError(wire.END_FAILED,
                         "--fault hang: stopped publishing and hung until the controller left")
    elif fault == "wrong-seq":
        ep.next_seq -= 1
    elif fault == "wrong-run-id":
        ep.run_id ^= 0x1
    elif fault == "wrong-version":
        ep.protocol_version = wire.PROTOCOL_VERSION + 1
