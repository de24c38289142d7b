"""What a plant author writes: a :class:`Simulator` subclass, and the types it sees.

The SDK (:func:`mannhil_plant.serve`) does everything else: the handshake,
the clock, deadlines, zero-order hold of the controller's ``u`` and ``s``,
misses, the END message and signals.
"""

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple, Union


class Diverged(Exception):
    """Raised by ``advance`` when the plant left its envelope (e.g. an
    aircraft departing): the run ends with END ``diverged`` and this message."""


@dataclass
class Outputs:
    """What :meth:`Simulator.reset` or :meth:`Simulator.advance` may return.

    ``x``: the ``n_outputs`` values sent to the controller. ``f``: the true
    matched uncertainty (``n_inputs`` values, logging only; ``None`` = zeros).
    ``u_applied``: the input the simulator actually applied over the period
    just integrated, as a deviation from trim (``None`` = the ``u`` it was
    given, already clipped to ``u_min``/``u_max``). ``extra``: the values of
    the ``extra_names`` signals (``None`` = zeros).
    """

    x: Sequence[float]
    f: Optional[Sequence[float]] = None
    u_applied: Optional[Sequence[float]] = None
    extra: Optional[Sequence[float]] = None


@dataclass(frozen=True)
class RunParams:
    """The run's parameters, as the controller set them in its ``HelloAck``."""

    #: The run id (the services live under ``mannhil/<run_id as 16 hex digits>/``).
    run_id: int
    #: True on the wall clock (realtime), False in lockstep.
    realtime: bool
    #: The tick rate, Hz.
    rate_hz: float
    #: The control period ``h = 1 / rate_hz``, s (what :meth:`Simulator.advance` gets).
    period_s: float
    #: The period in whole nanoseconds (the realtime tick spacing).
    period_ns: int
    #: A control is on time until this long after its tick, ns.
    deadline_ns: int
    #: The number of ticks of the run.
    steps: int
    #: The silence after which a peer counts as gone, ns.
    peer_timeout_ns: int
    #: Outputs per state (``n_outputs``).
    n: int
    #: Inputs per control (``n_inputs``).
    m: int

    @property
    def duration_s(self) -> float:
        """Simulated duration ``steps · h``, s."""
        return self.steps * self.period_s


#: What ``reset`` and ``advance`` return: ``x`` alone, or :class:`Outputs`.
Returned = Union[Sequence[float], Outputs]


class Simulator:
    """Base class of a plant: set the class attributes, write ``reset`` and ``advance``.

    Class (or instance) attributes the SDK reads once, before the handshake:

    - ``n_outputs`` (1..16): values of ``x`` sent per state;
    - ``n_inputs`` (1..4): values of ``u`` received per control;
    - ``extra_names``: names of extra logged signals (at most 8, each 1..23
      bytes of UTF-8; they become columns of ``trajectory.csv``);
    - ``u_min`` / ``u_max``: input limits as deviations from trim (both or
      neither); the SDK clips every ``u`` to them before ``advance``;
    - ``u_trim``: the operating-point input the simulator adds to ``u``
      (information for the controller's report);
    - ``plant_id``: what the plant is (at most 63 bytes), compared with the
      config's ``plant.id`` when that is set;
    - ``clock``: ``"lockstep"`` or ``"realtime"`` if the simulator needs one,
      ``None`` (default) for either;
    - ``rate_hz``: the tick rate the simulator needs, 0 (default) for any.

    While running, ``self.s`` holds the controller's command ``s`` of the
    tick being integrated (zero-order hold, 0 before the first control), for
    models with a command input.
    """

    n_outputs: int = 0
    n_inputs: int = 0
    extra_names: Sequence[str] = ()
    u_min: Optional[Sequence[float]] = None
    u_max: Optional[Sequence[float]] = None
    u_trim: Optional[Sequence[float]] = None
    plant_id: str = ""
    clock: Optional[str] = None
    rate_hz: float = 0.0
    s: float = 0.0

    def reset(self, run: RunParams) -> Returned:
        """Starts a run with ``run``'s parameters; returns the outputs at ``t = 0``."""
        raise NotImplementedError(f"{type(self).__name__}.reset")

    def advance(self, u: Sequence[float], h: float) -> Returned:
        """Integrates one period ``h`` with ``u`` (and ``self.s``) held; returns the new outputs.

        ``u`` is the SDK's list of ``n_inputs`` values, clipped to the
        limits; it is overwritten by the next control, so copy it to keep it.
        Any exception ends the run with END ``failed`` and its message.
        """
        raise NotImplementedError(f"{type(self).__name__}.advance")

    def limits(self) -> Optional[Tuple[Tuple[float, ...], Tuple[float, ...]]]:
        """``(u_min, u_max)`` as tuples, or ``None`` when the simulator declares none."""
        if self.u_min is None and self.u_max is None:
            return None
        if self.u_min is None or self.u_max is None:
            raise ValueError(f"{type(self).__name__} declares only one of u_min and u_max")
        return tuple(float(v) for v in self.u_min), tuple(float(v) for v in self.u_max)
