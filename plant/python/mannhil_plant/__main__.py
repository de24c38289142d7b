"""``python -m mannhil_plant`` (``mannhil-plant``): the B747 plant against a waiting controller."""

import argparse
import sys
from typing import List, Optional

from .b747 import B747
from .sdk import plant_arguments, run

DESCRIPTION = """\
An external plant for mannhil: the paper's B747 longitudinal model, state
x = [e_I, alpha, q], with uncertainty example 0-4 (docs/model.md §1),
integrated by RK4 in --substeps sub-steps with the controller's input u and
command s held over each period, speaking the mannhil wire protocol version 2
(docs/protocol.md) over iceoryx2 0.10 shared memory.

The controller owns the run and its id. Either let it start the plant:

  mannhil run configs/ex1_mann_n4.toml --plant-cmd "python -m mannhil_plant --example 1"

(it hands the run id over in MANNHIL_RUN_ID), or start the controller with an
external plant (`--plant external`), which prints the run id, and run within
its start-up timeout:

  python -m mannhil_plant --run-id 3f2a9c0d11e4b7a8 --example 1 --substeps 10

The plant offers the run (n = 3 outputs, m = 1 input, any clock, any rate,
plant id "mannhil-b747 example=E substeps=S"); the controller answers with the
clock, rate, deadline and number of ticks of the run, or refuses it with a
reason naming the field, which the plant prints.

Clocks (the controller's run.clock decides):
  lockstep  no wall clock: each tick waits for its control for as long as it
            takes (checking every 50 ms that the controller lives);
            deterministic, equal to `mannhil simulate`.
  realtime  ticks on absolute CLOCK_MONOTONIC times, one period apart (sleep,
            then spin the last --spin-us); a control not there by the deadline
            is a miss: u and s stay held, the miss is counted, the late control
            discarded when it comes; a tick woken for only after its deadline
            is skipped. Python manages ~1 kHz, not 10 kHz.

Exit status: 0 every tick ran (or the controller ended the run as diverged),
1 the run failed (refused, no controller, the controller vanished or broke the
protocol, interrupted), 2 bad arguments.
"""


def _substeps(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text}")
    return value


def parser() -> argparse.ArgumentParser:
    """The SDK's options plus ``--example`` and ``--substeps``."""
    p = plant_arguments(DESCRIPTION, prog="python -m mannhil_plant")
    p.add_argument("--example", type=int, choices=range(0, 5), default=1, metavar="{0..4}",
                   help="uncertainty example of docs/model.md §1, 0 for none (default 1)")
    p.add_argument("--substeps", type=_substeps, default=10,
                   help="RK4 sub-steps per period (plant.substeps, default 10)")
    return p


def main(argv: Optional[List[str]] = None) -> int:
    """Runs the B747 plant; returns the exit status."""
    args = parser().parse_args(argv)
    return run(B747(args.example, args.substeps), args)


if __name__ == "__main__":
    sys.exit(main())
