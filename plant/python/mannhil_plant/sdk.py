"""The plant SDK: write a :class:`Simulator`, hand it to :func:`serve`.

.. code-block:: python

    from mannhil_plant import Simulator, serve

    class Integrator(Simulator):
        n_outputs, n_inputs = 1, 1
        def reset(self, run):
            self.y = 0.0
            return [self.y]
        def advance(self, u, h):
            self.y += h * u[0]
            return [self.y]

    if __name__ == "__main__":
        serve(Integrator())

:func:`serve` reads ``--run-id`` (or ``MANNHIL_RUN_ID``), offers the run to
the waiting controller, takes the clock, rate, deadline and length of the run
from its answer, runs every tick (docs/protocol.md §4) and exits with 0
(complete, or ended by the controller as diverged), 1 (failed) or 2 (bad
arguments), after one summary line on stderr.
"""

import argparse
import math
import os
import signal
import sys
import threading
from typing import List, NoReturn, Optional, Tuple

from . import wire
from .endpoint import Endpoint, PlantError
from .faults import FAULTS
from .loop import Stop, TickLoop
from .simulator import Outputs, RunParams, Simulator

__all__ = ["Outputs", "RunParams", "Simulator", "plant_arguments", "run", "serve"]

#: The environment variable ``mannhil run --plant-cmd`` passes the run id in.
RUN_ID_ENV = "MANNHIL_RUN_ID"
#: The transport, ``iceoryx2`` (default) or ``zenoh`` (its session from ``MANNHIL_ZENOH_*``).
TRANSPORT_ENV = "MANNHIL_TRANSPORT"
_CLOCKS = {None: wire.CLOCK_ANY, "lockstep": wire.CLOCK_LOCKSTEP, "realtime": wire.CLOCK_REALTIME}


def parse_run_id(text: str) -> int:
    """Parses a run id: hex, with or without ``0x``, as ``mannhil run`` prints it."""
    try:
        value = int(text.removeprefix("0x"), 16)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a run id is 16 hex digits, got {text!r}") from None
    if not 0 <= value < 2**64:
        raise argparse.ArgumentTypeError(f"a run id fits in 64 bits, got {text!r}")
    return value


def parse_fault(text: str) -> Tuple[str, int]:
    """Parses the hidden ``--fault KIND@TICK`` test option."""
    kind, _, tick = text.partition("@")
    if kind not in FAULTS or not tick.isdigit():
        raise argparse.ArgumentTypeError(
            f"expected KIND@TICK with KIND one of {', '.join(FAULTS)}, got {text!r}"
        )
    return kind, int(tick)


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def plant_arguments(description: str = "", prog: Optional[str] = None) -> argparse.ArgumentParser:
    """The SDK's command line; add your simulator's own options to it, then call :func:`run`.

    Args:
        description: The ``--help`` text above the options, kept as written.
        prog: The program name in ``--help`` and in errors; ``None`` takes
            it from ``sys.argv[0]``.

    Returns:
        A parser with ``--run-id HEX`` (default ``$MANNHIL_RUN_ID``),
        ``--startup-timeout-s S`` (how long to wait for the controller's
        answer, default 10), ``--spin-us US`` (realtime: spin this long
        before each tick, default 300) and the hidden test option
        ``--fault KIND@TICK``.
    """
    p = argparse.ArgumentParser(prog=prog, description=description or None,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--run-id", type=parse_run_id, metavar="HEX",
                   default=os.environ.get(RUN_ID_ENV) or None,
                   help="the run id the controller printed (16 hex digits; default: "
                        f"${RUN_ID_ENV}, which `mannhil run --plant-cmd` sets)")
    p.add_argument("--startup-timeout-s", type=_positive, default=10.0, metavar="S",
                   help="how long to wait for the controller's answer (default 10)")
    p.add_argument("--spin-us", type=float, default=300.0, metavar="US",
                   help="realtime: sleep until this long before a tick, then spin (default 300)")
    p.add_argument("--fault", type=parse_fault, default=None, help=argparse.SUPPRESS)
    return p


def check(sim: Simulator) -> None:
    """Raises ``ValueError`` naming the first attribute of ``sim`` the protocol cannot carry."""
    name = type(sim).__name__
    if not 1 <= sim.n_outputs <= wire.MAX_STATE or not 1 <= sim.n_inputs <= wire.MAX_INPUT:
        raise ValueError(f"{name}: n_outputs must be in 1..{wire.MAX_STATE} and n_inputs in "
                         f"1..{wire.MAX_INPUT}, got {sim.n_outputs} and {sim.n_inputs}")
    if isinstance(sim.extra_names, str):
        raise ValueError(f"{name}: extra_names must be a sequence of names, not one string "
                         f"(a 1-tuple needs its trailing comma)")
    if len(sim.extra_names) > wire.MAX_EXTRA:
        raise ValueError(f"{name}: at most {wire.MAX_EXTRA} extra_names, got {len(sim.extra_names)}")
    for extra in sim.extra_names:
        if not 1 <= len(extra.encode("utf-8")) < wire.EXTRA_NAME_LEN:
            raise ValueError(f"{name}: extra name {extra!r} must have 1..{wire.EXTRA_NAME_LEN - 1} bytes")
    if len(sim.plant_id.encode("utf-8")) >= wire.PLANT_ID_LEN:
        raise ValueError(f"{name}: plant_id must have at most {wire.PLANT_ID_LEN - 1} bytes")
    if sim.clock not in _CLOCKS:
        raise ValueError(f"{name}: clock must be None, 'lockstep' or 'realtime', got {sim.clock!r}")
    if not (math.isfinite(sim.rate_hz) and sim.rate_hz >= 0):
        raise ValueError(f"{name}: rate_hz must be finite and >= 0 (0 = any), got {sim.rate_hz}")
    vectors = [("u_trim", sim.u_trim)] + list(zip(("u_min", "u_max"), sim.limits() or ()))
    for field, values in vectors:
        if values is not None and (len(values) != sim.n_inputs
                                   or not all(math.isfinite(v) for v in values)):
            raise ValueError(f"{name}: {field} must be {sim.n_inputs} finite values, got {values}")
    limits = sim.limits()
    if limits and not all(lo < hi for lo, hi in zip(*limits)):
        raise ValueError(f"{name}: every u_min must be below its u_max, got {limits}")


def hello_for(sim: Simulator, run_id: int) -> wire.Hello:
    """The handshake offer of ``sim`` for run ``run_id`` (``sim`` passed :func:`check`)."""
    h = wire.Hello()
    h.protocol_version = wire.PROTOCOL_VERSION
    h.n, h.m = sim.n_outputs, sim.n_inputs
    h.clock_mode = _CLOCKS[sim.clock]
    h.rate_hz = sim.rate_hz
    h.run_id = run_id
    wire.put_str(h.iceoryx2_version, wire.ICEORYX2_VERSION)
    limits = sim.limits()
    if limits:
        h.flags |= wire.HELLO_HAS_LIMITS
        h.u_min[: sim.n_inputs], h.u_max[: sim.n_inputs] = limits
    if sim.u_trim is not None:
        h.flags |= wire.HELLO_HAS_TRIM
        h.u_trim[: sim.n_inputs] = [float(v) for v in sim.u_trim]
    wire.put_str(h.plant_id, sim.plant_id)
    for slot, extra in zip(h.extra_names, sim.extra_names):
        wire.put_str(slot, extra)
    h.n_extra = len(sim.extra_names)
    return h


def run_params(sim: Simulator, ack: wire.HelloAck, run_id: int) -> RunParams:
    """The run's parameters from an accepting ``ack``; a ``PlantError`` if they do not fit ``sim``."""
    def wrong(what: str) -> PlantError:
        return PlantError(wire.END_PROTOCOL_VIOLATION, f"the controller accepted with {what}")

    if ack.clock_mode not in (wire.CLOCK_LOCKSTEP, wire.CLOCK_REALTIME):
        raise wrong(f"clock_mode {ack.clock_mode}")
    if sim.clock is not None and ack.clock_mode != _CLOCKS[sim.clock]:
        raise wrong(f"clock_mode {ack.clock_mode}, the plant needs {sim.clock}")
    if not (math.isfinite(ack.rate_hz) and ack.rate_hz > 0) or ack.period_ns == 0 or ack.deadline_ns == 0:
        raise wrong(f"rate_hz {ack.rate_hz}, period_ns {ack.period_ns}, deadline_ns {ack.deadline_ns}")
    if sim.rate_hz and ack.rate_hz != sim.rate_hz:
        raise wrong(f"rate_hz {ack.rate_hz}, the plant needs {sim.rate_hz}")
    if (ack.n, ack.m) != (sim.n_outputs, sim.n_inputs):
        raise wrong(f"n = {ack.n}, m = {ack.m}; the plant offered {sim.n_outputs}, {sim.n_inputs}")
    return RunParams(run_id=run_id, realtime=ack.clock_mode == wire.CLOCK_REALTIME,
                     rate_hz=ack.rate_hz, period_s=1.0 / ack.rate_hz, period_ns=ack.period_ns,
                     deadline_ns=ack.deadline_ns, steps=ack.steps,
                     peer_timeout_ns=ack.peer_timeout_ns, n=ack.n, m=ack.m)


def _on_signals(stop: Stop) -> List[Tuple[int, object]]:
    """Makes SIGINT and SIGTERM request a stop (once; a second one acts as usual)."""
    if threading.current_thread() is not threading.main_thread():
        return []
    saved = [(sig, signal.getsignal(sig)) for sig in (signal.SIGINT, signal.SIGTERM)]

    def handler(signum, frame):
        stop.requested = True
        for sig, previous in saved:
            signal.signal(sig, previous)

    for sig, _ in saved:
        signal.signal(sig, handler)
    return saved


def run(sim: Simulator, args: argparse.Namespace) -> int:
    """Runs ``sim`` for one run with the options ``args`` of :func:`plant_arguments`.

    It checks the simulator's attributes, offers the run to the controller,
    runs every tick and sends the END state; SIGINT and SIGTERM (in the main
    thread) end the run as ``interrupted``. It prints one summary line, or
    an ``error:`` line, on stderr. A failed run does not raise: it is the
    returned status.

    Args:
        sim: The simulator to run.
        args: The parsed options of a :func:`plant_arguments` parser
            (``run_id``, ``startup_timeout_s``, ``spin_us``, ``fault``), with
            any options of the simulator's own beside them.

    Returns:
        The exit status: 0 every tick ran or the controller ended the run as
        diverged; 1 it failed (the attributes, a refusal, no controller in
        time, the controller vanished or broke the protocol, the simulator
        raised, a signal); 2 no run id, an unusable transport setting
        (``MANNHIL_TRANSPORT``, ``MANNHIL_ZENOH_*``), or ``reset`` raised
        :class:`~mannhil_plant.simulator.Unfit`.
    """
    if args.run_id is None:
        print(f"error: no run id: pass --run-id HEX (the id `mannhil run` prints) or set "
              f"{RUN_ID_ENV}", file=sys.stderr)
        return 2
    try:
        check(sim)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    stop = Stop()
    saved = _on_signals(stop)
    try:
        return _run(sim, args, stop)
    finally:
        for sig, previous in saved:
            signal.signal(sig, previous)


def _run(sim: Simulator, args: argparse.Namespace, stop: Stop) -> int:
    transport = os.environ.get(TRANSPORT_ENV) or "iceoryx2"
    try:
        if transport == "zenoh":
            from .zenoh_endpoint import ZenohEndpoint

            endpoint = ZenohEndpoint(args.run_id)
        elif transport == "iceoryx2":
            endpoint = Endpoint(args.run_id)
        else:
            print(f"error: {TRANSPORT_ENV} = {transport!r}: iceoryx2 or zenoh", file=sys.stderr)
            return 2
    except PlantError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # the iceoryx2 and Zenoh errors are plain Exceptions
        print(f"error: opening the {transport} transport of run {args.run_id:016x}: {e!r}",
              file=sys.stderr)
        return 1
    try:
        ack = endpoint.handshake(hello_for(sim, args.run_id), args.startup_timeout_s,
                                 lambda: stop.requested)
        params = run_params(sim, ack, args.run_id)
    except PlantError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    outcome = TickLoop(sim, endpoint, params, int(args.spin_us * 1e3), stop, args.fault).execute()
    endpoint.close()
    print(outcome.summary(), file=sys.stderr)
    return outcome.exit_status


def serve(sim: Simulator, argv: Optional[List[str]] = None,
          parser: Optional[argparse.ArgumentParser] = None) -> NoReturn:
    """Runs ``sim`` for the run its command line names, then exits with the run's status.

    The whole ``main`` of a plant: it parses the options and calls
    :func:`run`.

    Args:
        sim: The simulator to run.
        argv: The command-line arguments; ``None`` reads ``sys.argv[1:]``.
        parser: The parser of them, e.g. a :func:`plant_arguments` parser
            with the simulator's own options added; ``None`` makes one with
            the simulator class's docstring as its description.

    Raises:
        SystemExit: Always, with :func:`run`'s exit status, or 2 when
            argparse rejects the arguments.
    """
    args = (parser or plant_arguments(type(sim).__doc__ or "")).parse_args(argv)
    sys.exit(run(sim, args))
