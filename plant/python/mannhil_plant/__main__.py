"""``python -m mannhil_plant``: run the external plant against a waiting controller."""

import argparse
import sys
from typing import List, Optional, Tuple

from .plant import FAULTS, Options, PlantError, PlantLoop

DESCRIPTION = """\
An external plant for mannhil: the paper's B747 longitudinal model with
uncertainty example 1-4, integrated by RK4 with zero-order hold, speaking the
mannhil wire protocol (docs/protocol.md) over iceoryx2 0.10 shared memory.

Start the controller first; it prints the exact command line to use:

  mannhil run configs/ex1_mann_n4.toml --plant external --set run.clock=lockstep
    ...
    attach:   cd plant/python && python -m mannhil_plant --run-id 3f2a... \\
              --example 1 --rate-hz 1000 --duration-s 50 --clock lockstep \\
              --substeps 10 --amplitude-deg 3 --deadline-periods 1

then run that line (within run.startup_timeout_s, default 10 s). The plant
offers the run (Hello), the controller checks protocol version, run id, n, m,
clock mode, rate and iceoryx2 version and refuses any mismatch with a reason
that names the field; on acceptance the plant publishes one state per tick and
waits for the controller's control.

Clocks:
  lockstep  no wall clock: each tick waits for its control for as long as it
            takes (the controller must stay alive); bit-for-bit comparable with
            `mannhil simulate`.
  realtime  ticks on absolute CLOCK_MONOTONIC times, one period apart (sleep,
            then spin the last --spin-us); a control not there by the deadline
            is a miss: the last control is held, the miss counted, and the late
            control discarded when it comes. Python manages ~1 kHz, not 10 kHz.

Exit status: 0 every tick ran, 1 the run failed (refused, no controller, the
controller vanished or broke the protocol), 2 bad arguments.
"""


def parse_fault(text: str) -> Tuple[str, int]:
    """Parses the hidden ``--fault KIND@TICK`` test option."""
    kind, _, tick = text.partition("@")
    if kind not in FAULTS or not tick.isdigit():
        raise argparse.ArgumentTypeError(
            f"expected KIND@TICK with KIND one of {', '.join(FAULTS)}, got {text!r}"
        )
    return kind, int(tick)


def parse_run_id(text: str) -> int:
    """Parses a run id: hex, with or without ``0x``, as ``mannhil run`` prints it."""
    try:
        value = int(text.removeprefix("0x"), 16)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a run id is 16 hex digits, got {text!r}") from None
    if not 0 <= value < 2**64:
        raise argparse.ArgumentTypeError(f"a run id fits in 64 bits, got {text!r}")
    return value


def positive(kind):
    """An argparse type: ``kind(text)``, which must be > 0."""

    def parse(text: str):
        value = kind(text)
        if not value > 0:
            raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
        return value

    return parse


def parser() -> argparse.ArgumentParser:
    """The command line (``--fault`` is a hidden test option, see README.md)."""
    p = argparse.ArgumentParser(
        prog="python -m mannhil_plant",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--run-id", required=True, type=parse_run_id, metavar="HEX",
                   help="the run id `mannhil run` printed (16 hex digits); the services "
                        "live under mannhil/<run id>/")
    p.add_argument("--example", type=int, choices=range(0, 5), default=1, metavar="{0..4}",
                   help="uncertainty example of docs/model.md §1, 0 for none (default 1)")
    p.add_argument("--rate-hz", type=positive(float), default=1000.0,
                   help="tick rate, must equal the controller's run.rate_hz (default 1000)")
    p.add_argument("--duration-s", type=positive(float), default=50.0,
                   help="simulated duration; round(duration·rate) ticks (default 50)")
    p.add_argument("--clock", choices=("lockstep", "realtime"), default="lockstep",
                   help="must equal the controller's run.clock (default lockstep)")
    p.add_argument("--substeps", type=positive(int), default=10,
                   help="RK4 sub-steps per period (plant.substeps, default 10)")
    p.add_argument("--amplitude-deg", type=float, default=3.0,
                   help="height of the command step applied at t = 0, degrees "
                        "(command.amplitude_deg, default 3)")
    p.add_argument("--startup-timeout-s", type=positive(float), default=10.0,
                   help="how long to wait for the controller's answer (default 10)")
    p.add_argument("--deadline-periods", type=positive(float), default=1.0,
                   help="realtime: a control counts as on time until this many periods "
                        "after its tick (run.deadline_periods, default 1)")
    p.add_argument("--spin-us", type=float, default=300.0,
                   help="realtime: sleep until this long before a tick, then spin (default 300)")
    p.add_argument("--fault", type=parse_fault, default=None, help=argparse.SUPPRESS)
    return p


def main(argv: Optional[List[str]] = None) -> int:
    """Runs the plant; returns the exit status."""
    args = parser().parse_args(argv)
    fault, fault_tick = args.fault if args.fault else (None, 0)
    options = Options(
        run_id=args.run_id,
        example=args.example,
        rate_hz=args.rate_hz,
        duration_s=args.duration_s,
        clock=args.clock,
        substeps=args.substeps,
        amplitude_deg=args.amplitude_deg,
        startup_timeout_s=args.startup_timeout_s,
        deadline_periods=args.deadline_periods,
        spin_us=args.spin_us,
        fault=fault,
        fault_tick=fault_tick,
    )
    try:
        outcome = PlantLoop(options).run()
    except PlantError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(outcome.summary(), file=sys.stderr)
    return 0 if outcome.ending == "complete" else 1


if __name__ == "__main__":
    sys.exit(main())
