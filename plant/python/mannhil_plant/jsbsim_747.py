"""The paper's aircraft in a real flight-dynamics engine: JSBSim's Boeing 747
as a mannhil plant, on the plant SDK (``pip install './plant/python[jsbsim]'``).

    python -m mannhil_plant.jsbsim_747 [--mach 0.8] [--altitude-ft 19685] [--autothrottle]
        [--events | --uncertainty N [--uncertainty-jump K] [--uncertainty-times T1,T2]]

It loads JSBSim's ``B747`` (or ``--aircraft``), trims it in level flight at
the Mach number and altitude given, and then, each control period, sets the
elevator to ``trim + u`` (``u`` in rad, positive trailing edge down = nose
down, the sign of the paper's ``B``) within the elevator's real travel, and
steps JSBSim ``--substeps`` times. It sends the short-period state as
deviations from trim, ``[α − α_trim (rad), q (rad/s)]``; the controller keeps
the tracking-error integral itself (``controller.integrate_error = true``,
``configs/jsbsim_747_mann.toml``). Airspeed, altitude, pitch, load factor and
throttle are extra signals (``trajectory.csv`` columns). With
``--autothrottle`` a PI loop on calibrated airspeed holds the trim speed, so a
sustained α command is a steady condition; without it the aircraft trades
speed for height (phugoid) as a real one would.

With ``--events`` the aircraft gets the paper's two abrupt changes as a
centre-of-gravity shift: at 5 s the fuel tanks move 600 in aft (the CG about
15 in, a nose-up pitching moment), at 25 s 1200 in (about 30 in);
``plant.change_times_s = [5.0, 25.0]`` puts the metrics' windows there.

With ``--uncertainty N`` (instead of ``--events``) the elevator gets the
paper's matched uncertainty of example N (1-4, docs/model.md §1): the
aircraft flies ``trim + u + f_t(x)``, clamped to the elevator's travel, with
``x = [α − α_trim (rad), q (rad/s)]`` the state the plant sends (the built-in
plant's ``x`` also holds ``e_I``, which this plant does not have). ``f`` is
evaluated at the start of each period and held over it, like ``u``; its
coefficient ``C_f`` jumps at 5 s and 25 s as in the example's row of the
table. ``--uncertainty-jump K`` replaces the first jump (``C_f ← K C_f`` in
examples 1-3, ``C_f ← K ‖x‖`` in example 4; the second keeps its rule,
``× 2`` or ``10 K ‖x‖``); ``--uncertainty-times T1,T2`` moves the changes,
which must fall inside the run (else exit 2). ``f`` is logged
(``trajectory.csv``'s ``f``); ``u_applied`` stays the part of the elevator
that is the controller's, ``position − trim − f``. The plant id ends in
``ex=N`` instead of ``events=0``, then ``*K`` and ``@T1,T2`` when given.

Leaving the envelope (by default ``|α| > 15°``, load factor outside
[−1, 2.5] g, or calibrated airspeed below 150 kt; ``--alpha-max-deg``,
``--nz-min``, ``--nz-max``, ``--vc-min-kt``) ends the run as ``diverged`` with
the reason.
"""

import argparse
import contextlib
import math
import os
import sys

import jsbsim

from .model import Coefficient, Uncertainty, example
from .sdk import Outputs, RunParams, Simulator, plant_arguments, serve
from .simulator import Diverged, Unfit

#: The elevator's travel in JSBSim's B747: command −1 → −0.35 rad, +1 → +0.175 rad.
ELEVATOR_DOWN_RAD, ELEVATOR_UP_RAD = 0.175, -0.35
#: ``--events``: (time s, how far aft the fuel tanks move, in), as the paper's 5 s / 25 s changes.
EVENTS = ((5.0, 600.0), (25.0, 1200.0))
#: ``--uncertainty``: each example's first jump of ``C_f`` (docs/model.md §1 table).
FIRST_JUMP = {1: 50.0, 2: 10.0, 3: 100.0, 4: 1.0}
#: The longest plant id the handshake carries, bytes.
PLANT_ID_MAX = 63


def paper_uncertainty(number: int, jump=None, times=None) -> Uncertainty:
    """The paper's example ``number`` (:func:`mannhil_plant.model.example`), its first
    jump replaced by ``jump`` and its change times by ``times`` when given."""
    base = example(number)
    phases = base.phases
    if jump is not None:
        ratio = jump / FIRST_JUMP[number]
        phases = (phases[0],) + tuple(Coefficient(c.value * ratio, c.norm_scaled) for c in phases[1:])
    return Uncertainty(base.form, phases, tuple(times) if times else base.change_times)


def parse_jump(text: str) -> float:
    """Parses ``--uncertainty-jump``: a finite number >= 0."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value >= 0.0):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return value


def parse_times(text: str):
    """Parses ``--uncertainty-times T1,T2``: two finite times, 0 <= T1 <= T2."""
    try:
        times = tuple(float(v) for v in text.split(","))
    except ValueError:
        times = ()
    if len(times) != 2 or not all(math.isfinite(t) for t in times) or not 0.0 <= times[0] <= times[1]:
        raise argparse.ArgumentTypeError(f"must be two times in s, 0 <= T1 <= T2, got {text!r}")
    return times


def plant_id(args: argparse.Namespace) -> str:
    """The plant id: the aircraft, trim point and autothrottle, then ``events=0|1`` or
    ``ex=N[*K][@T1,T2]`` for ``--uncertainty``."""
    base = (f"jsbsim-{args.aircraft} mach={args.mach} h={args.altitude_ft:g}ft"
            f" autothrottle={int(args.autothrottle)}")
    if args.uncertainty is None:
        return f"{base} events={int(args.events)}"
    jump = "" if args.uncertainty_jump is None else f"*{args.uncertainty_jump:g}"
    times = "" if args.uncertainty_times is None else "@{:g},{:g}".format(*args.uncertainty_times)
    return f"{base} ex={args.uncertainty}{jump}{times}"


@contextlib.contextmanager
def banner_to_stderr():
    """JSBSim's C++ banner goes to stdout; send it to stderr instead."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def elevator_norm(position_rad: float) -> float:
    """The normalised elevator command that gives ``position_rad`` (piecewise linear map)."""
    return position_rad / (ELEVATOR_DOWN_RAD if position_rad >= 0 else -ELEVATOR_UP_RAD)


class Jsbsim747(Simulator):
    """JSBSim's B747 trimmed at a Mach number and altitude, short-period outputs."""

    n_outputs, n_inputs = 2, 1
    extra_names = ("vc_kt", "altitude_ft", "theta_deg", "nz_g", "throttle")

    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args
        self.plant_id = plant_id(args)
        self.uncertainty = None if args.uncertainty is None else paper_uncertainty(
            args.uncertainty, args.uncertainty_jump, args.uncertainty_times)
        self.fdm = None
        self.h = 0.0
        self.trim_fdm(substep_dt=1e-3)  # the limits depend on the trim elevator

    def trim_fdm(self, substep_dt: float) -> None:
        """Loads the aircraft, trims it level, and stores the trim point."""
        a = self.args
        with banner_to_stderr():
            fdm = jsbsim.FGFDMExec(None)
            fdm.set_debug_level(0)
            fdm.load_model(a.aircraft)
        fdm.set_dt(substep_dt)
        fdm["ic/h-sl-ft"], fdm["ic/mach"], fdm["ic/gamma-deg"] = a.altitude_ft, a.mach, 0.0
        fdm.run_ic()
        fdm["propulsion/set-running"] = -1
        fdm.run()
        fdm["simulation/do_simple_trim"] = 1
        self.fdm = fdm
        self.alpha_trim = fdm["aero/alpha-rad"]
        self.elevator_trim = fdm["fcs/elevator-pos-rad"]
        self.trim_norm = elevator_norm(self.elevator_trim) - fdm["fcs/elevator-cmd-norm"]
        self.throttle_trim = fdm["fcs/throttle-cmd-norm[0]"]
        self.vc_trim = fdm["velocities/vc-kts"]
        self.u_min = (ELEVATOR_UP_RAD - self.elevator_trim,)
        self.u_max = (ELEVATOR_DOWN_RAD - self.elevator_trim,)
        self.u_trim = (self.elevator_trim,)
        self.throttle_integral = 0.0
        self.tank_x = [fdm[f"propulsion/tank[{i}]/x-position"] for i in range(self.tanks())]
        self.t = 0.0

    def tanks(self) -> int:
        """How many tanks the aircraft has."""
        nodes, count = self.fdm.get_property_manager(), 0
        while nodes.hasNode(f"propulsion/tank[{count}]/x-position"):
            count += 1
        return count

    def shift_fuel(self) -> None:
        """Applies the ``--events`` due at the current time."""
        for at, aft_in in EVENTS:
            if self.t - 0.5 * self.h < at <= self.t + 0.5 * self.h:
                for i, x in enumerate(self.tank_x):
                    self.fdm[f"propulsion/tank[{i}]/x-position"] = x + aft_in

    def reset(self, run: RunParams) -> Outputs:
        """Trims afresh with JSBSim stepping ``h / substeps``.

        Raises :class:`Unfit` when an uncertainty change falls after the run's last tick.
        """
        self.h = run.period_s
        self.check_change_times(run)
        self.trim_fdm(run.period_s / self.args.substeps)
        return self.outputs(self.elevator_trim)

    def check_change_times(self, run: RunParams) -> None:
        """Raises :class:`Unfit` if a change of ``C_f`` would apply at no tick of ``run``."""
        last_tick_s = (run.steps - 1) * run.period_s
        for at in self.uncertainty.change_times if self.uncertainty else ():
            if at - 0.5 * run.period_s > last_tick_s:
                raise Unfit(f"--uncertainty-times: the change at {at:g} s is past the run "
                            f"({run.duration_s:g} s)")

    def uncertainty_now(self, x) -> float:
        """``f_t(x)`` at the current tick (docs/model.md §1); 0 without ``--uncertainty``."""
        if self.uncertainty is None:
            return 0.0
        return self.uncertainty.value(self.uncertainty.phase_at(self.t, self.h), x)

    def advance(self, u, h: float) -> Outputs:
        """One control period: elevator at trim + u + f (clamped to its travel), JSBSim
        stepped ``substeps`` times."""
        fdm, f = self.fdm, self.f
        elevator = min(ELEVATOR_DOWN_RAD, max(ELEVATOR_UP_RAD, self.elevator_trim + u[0] + f))
        fdm["fcs/elevator-cmd-norm"] = elevator_norm(elevator) - self.trim_norm
        if self.args.autothrottle:
            self.hold_speed(h)
        if self.args.events:
            self.shift_fuel()
        for _ in range(self.args.substeps):
            fdm.run()
        self.t += h
        self.check_envelope()
        return self.outputs(fdm["fcs/elevator-pos-rad"] - f)

    def hold_speed(self, h: float) -> None:
        """A PI autothrottle on calibrated airspeed around the trim throttle."""
        error = self.vc_trim - self.fdm["velocities/vc-kts"]
        self.throttle_integral += error * h
        throttle = self.throttle_trim + 0.05 * error + 0.01 * self.throttle_integral
        for e in range(4):
            self.fdm[f"fcs/throttle-cmd-norm[{e}]"] = min(1.0, max(0.0, throttle))

    def check_envelope(self) -> None:
        """Raises :class:`Diverged` once the aircraft has left its envelope."""
        fdm, a = self.fdm, self.args
        alpha, nz, vc = fdm["aero/alpha-deg"], fdm["accelerations/Nz"], fdm["velocities/vc-kts"]
        if abs(alpha) > a.alpha_max_deg:
            raise Diverged(f"alpha {alpha:.1f} deg is past ±{a.alpha_max_deg:g} deg (--alpha-max-deg)")
        if not a.nz_min <= nz <= a.nz_max:
            raise Diverged(f"load factor {nz:.2f} g is outside [{a.nz_min:g}, {a.nz_max:g}] g (--nz-min/--nz-max)")
        if vc < a.vc_min_kt:
            raise Diverged(f"calibrated airspeed {vc:.0f} kt is below {a.vc_min_kt:g} kt (--vc-min-kt)")

    def outputs(self, elevator_rad: float) -> Outputs:
        """The short-period deviations, ``f`` for the next period, the controller's share
        ``elevator_rad`` of the elevator applied, and the extra signals."""
        fdm = self.fdm
        x = [fdm["aero/alpha-rad"] - self.alpha_trim, fdm["velocities/q-rad_sec"]]
        self.f = self.uncertainty_now(x)
        extra = [fdm["velocities/vc-kts"], fdm["position/h-sl-ft"], fdm["attitude/theta-deg"],
                 fdm["accelerations/Nz"], fdm["fcs/throttle-cmd-norm[0]"]]
        return Outputs(x, f=[self.f], u_applied=[elevator_rad - self.elevator_trim], extra=extra)


def linearize(sim: Jsbsim747) -> str:
    """JSBSim's own linearisation at the trim point, reduced to the
    controller's state ``[e_I, α, q]`` (the integrator row prepended) and to
    the elevator in rad (the command's slope on the trim side of the travel),
    as the ``[plant]`` keys ``a``, ``b``, ``b_r`` to paste."""
    lin = jsbsim.FGLinearization(sim.fdm)
    names = list(lin.x_names)
    a_full, b_full = lin.system_matrix, lin.input_matrix
    i, j = names.index("Alpha"), names.index("Q")
    de = list(lin.u_names).index("DeCmd")
    slope = ELEVATOR_DOWN_RAD if sim.elevator_trim >= 0 else -ELEVATOR_UP_RAD
    a = [[0.0, 1.0, 0.0]] + [[0.0, a_full[r][i], a_full[r][j]] for r in (i, j)]
    b = [[0.0]] + [[b_full[r][de] / slope] for r in (i, j)]
    rows = lambda m: "[" + ", ".join("[" + ", ".join(f"{v:.6g}" for v in row) + "]" for row in m) + "]"
    return (f"# JSBSim {sim.args.aircraft} linearised at Mach {sim.args.mach}, "
            f"{sim.args.altitude_ft:g} ft (alpha_trim {math.degrees(sim.alpha_trim):.3f} deg, "
            f"elevator_trim {sim.elevator_trim:.4f} rad); x = [e_I, alpha, q], u = elevator (rad)\n"
            f"a = {rows(a)}\nb = {rows(b)}\nb_r = [-1.0, 0.0, 0.0]\n")


def main() -> None:
    """``python -m mannhil_plant.jsbsim_747``."""
    parser = plant_arguments(__doc__, prog="python -m mannhil_plant.jsbsim_747")
    parser.add_argument("--aircraft", default="B747", help="a JSBSim aircraft (default B747)")
    parser.add_argument("--mach", type=float, default=0.8, help="trim Mach number (default 0.8)")
    parser.add_argument("--altitude-ft", type=float, default=19685.0,
                        help="trim altitude, ft (default 19685 = 6000 m, the paper's)")
    parser.add_argument("--substeps", type=int, default=1,
                        help="JSBSim steps per control period (default 1)")
    parser.add_argument("--autothrottle", action="store_true",
                        help="hold the trim airspeed with a PI autothrottle")
    parser.add_argument("--events", action="store_true",
                        help="shift the CG aft at 5 s and 25 s (the paper's two abrupt changes)")
    add_uncertainty_arguments(parser)
    parser.add_argument("--alpha-max-deg", type=float, default=15.0, help="envelope: |alpha| (default 15)")
    parser.add_argument("--nz-min", type=float, default=-1.0, help="envelope: load factor, g (default -1)")
    parser.add_argument("--nz-max", type=float, default=2.5, help="envelope: load factor, g (default 2.5)")
    parser.add_argument("--vc-min-kt", type=float, default=150.0,
                        help="envelope: calibrated airspeed, kt (default 150)")
    parser.add_argument("--linearize", action="store_true",
                        help="print the nominal a, b, b_r at the trim point as TOML and exit")
    args = parser.parse_args()
    check_uncertainty_arguments(parser, args)
    sim = Jsbsim747(args)
    if args.linearize:
        print(linearize(sim), end="")
        return
    serve(sim, parser=_Parsed(args))


def add_uncertainty_arguments(parser: argparse.ArgumentParser) -> None:
    """``--uncertainty N``, ``--uncertainty-jump K``, ``--uncertainty-times T1,T2``."""
    parser.add_argument("--uncertainty", type=int, choices=sorted(FIRST_JUMP), metavar="N",
                        help="add the paper's matched uncertainty f_t(x) of example N (1-4, "
                             "docs/model.md) to the elevator; not with --events")
    parser.add_argument("--uncertainty-jump", type=parse_jump, metavar="K",
                        help="the first jump of C_f instead of the example's (>= 0)")
    parser.add_argument("--uncertainty-times", type=parse_times, metavar="T1,T2",
                        help="when C_f changes, s, inside the run (default 5,25)")


def check_uncertainty_arguments(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Exits 2 (``parser.error``) on options that do not go together or an id too long."""
    if args.uncertainty is None and (args.uncertainty_jump, args.uncertainty_times) != (None, None):
        parser.error("--uncertainty-jump and --uncertainty-times need --uncertainty")
    if args.uncertainty is not None and args.events:
        parser.error("--uncertainty and --events are two kinds of abrupt change: give one")
    if len(plant_id(args).encode("utf-8")) > PLANT_ID_MAX:
        parser.error(f"the plant id {plant_id(args)!r} is longer than {PLANT_ID_MAX} bytes: "
                     f"shorten --uncertainty-jump or --uncertainty-times")


class _Parsed:
    """Hands :func:`serve` the arguments already parsed."""

    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args

    def parse_args(self, _argv):
        """The parsed arguments."""
        return self.args


if __name__ == "__main__":
    main()
