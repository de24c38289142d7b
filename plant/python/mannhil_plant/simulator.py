"""What a plant author writes: a :class:`Simulator` subclass, and the types it sees.

The SDK (:func:`mannhil_plant.serve`) does everything else: the handshake,
the clock, deadlines, zero-order hold of the controller's ``u`` and ``s``,
misses, the END message and signals.
"""

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple, Union


class Diverged(Exception):
    """Raise it from ``reset`` or ``advance`` when the plant left its envelope.

    For example an aircraft departing from controlled flight. The run ends
    with END ``diverged`` and ``str(exception)`` as its ``end_text`` (at most
    96 bytes); the plant exits with status 1. Any other exception ends the
    run with END ``failed`` instead.
    """


class Unfit(Exception):
    """Raise it from ``reset`` when the run does not fit the simulator's options.

    For example an event scheduled past the run's end, which only the run's
    length shows. The run ends with END ``failed`` and ``str(exception)`` as
    its ``end_text``; the plant exits with status 2, as for bad arguments.
    """


@dataclass
class Outputs:
    """What :meth:`Simulator.reset` or :meth:`Simulator.advance` may return.

    A plain sequence of floats may be returned instead: it means
    ``Outputs(x)``. Every sequence given must have its declared length and
    finite values, else the run ends with END ``failed``.

    Attributes:
        x: The ``n_outputs`` values sent to the controller as the state's ``x``.
        f: The true matched uncertainty, ``n_inputs`` values, for logging
            only; ``None`` sends zeros.
        u_applied: The input the simulator actually applied over the period
            just integrated, ``n_inputs`` values as deviations from trim;
            ``None`` sends the ``u`` it was given, already clipped to
            ``u_min``/``u_max``.
        extra: The values of the ``extra_names`` signals, in their order;
            ``None`` sends zeros.
    """

    x: Sequence[float]
    f: Optional[Sequence[float]] = None
    u_applied: Optional[Sequence[float]] = None
    extra: Optional[Sequence[float]] = None


@dataclass(frozen=True)
class RunParams:
    """The run's parameters, as the controller set them in its ``HelloAck``.

    The SDK builds it and hands it to :meth:`Simulator.reset`.

    Attributes:
        run_id: The run id; the run's services live under
            ``mannhil/<run_id as 16 hex digits>/``.
        realtime: True on the wall clock (realtime), False in lockstep.
        rate_hz: The tick rate, Hz.
        period_s: The control period ``h = 1 / rate_hz``, s: what
            :meth:`Simulator.advance` gets as ``h``.
        period_ns: The period in whole nanoseconds: the realtime tick spacing.
        deadline_ns: A control is on time until this long after its tick, ns.
        steps: The number of ticks of the run.
        peer_timeout_ns: The silence after which a peer counts as gone, ns.
        n: Outputs per state (the simulator's ``n_outputs``).
        m: Inputs per control (the simulator's ``n_inputs``).
    """

    run_id: int
    realtime: bool
    rate_hz: float
    period_s: float
    period_ns: int
    deadline_ns: int
    steps: int
    peer_timeout_ns: int
    n: int
    m: int

    @property
    def duration_s(self) -> float:
        """The simulated duration ``steps · h``, s."""
        return self.steps * self.period_s


#: What ``reset`` and ``advance`` return: ``x`` alone, or :class:`Outputs`.
Returned = Union[Sequence[float], Outputs]


class Simulator:
    """Base class of a plant: set the class attributes, write ``reset`` and ``advance``.

    The SDK reads the attributes (on the class or the instance) once, before
    the handshake, and refuses to start (exit status 1) when the protocol
    cannot carry them. Only ``n_outputs``, ``n_inputs``, ``reset`` and
    ``advance`` are required; the rest are optional. The SDK calls
    ``reset`` once, then ``advance`` once per tick, from one thread.

    Attributes:
        n_outputs: Values of ``x`` sent per state, 1..16.
        n_inputs: Values of ``u`` received per control, 1..4.
        extra_names: Names of extra logged signals, at most 8, each 1..23
            bytes of UTF-8 (a tuple: mind a 1-tuple's trailing comma); they
            become columns of ``trajectory.csv``, their values
            :attr:`Outputs.extra`.
        u_min: Lower input limits, ``n_inputs`` deviations from trim; set
            both limits or neither. The SDK clips every ``u`` to them before
            ``advance``.
        u_max: Upper input limits, ``n_inputs`` deviations from trim, each
            above its ``u_min``.
        u_trim: The operating-point input the simulator adds to ``u``,
            ``n_inputs`` values (information for the controller's report).
        plant_id: What the plant is, at most 63 bytes of UTF-8; compared with
            the config's ``plant.id`` when that is set.
        clock: ``"lockstep"`` or ``"realtime"`` if the simulator needs that
            clock, ``None`` for either.
        rate_hz: The tick rate the simulator needs, Hz; 0 for any.
        s: Set by the SDK, not by you: the controller's command ``s`` held
            over the tick being integrated (0 before the first control), for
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
        """Starts a run: puts the model at ``t = 0``. Required.

        Args:
            run: The run's parameters (clock, rate, period, number of ticks).

        Returns:
            The outputs at ``t = 0``: ``x`` alone or :class:`Outputs`.

        Raises:
            Diverged: The initial state is outside the envelope: END ``diverged``.
            Unfit: The run does not fit the simulator's options: END ``failed``, exit status 2.
        """
        raise NotImplementedError(f"{type(self).__name__}.reset")

    def advance(self, u: Sequence[float], h: float) -> Returned:
        """Integrates one period with ``u`` (and ``self.s``) held. Required.

        Any exception other than :class:`Diverged` ends the run with END
        ``failed`` and its message.

        Args:
            u: The SDK's list of ``n_inputs`` inputs, deviations from trim,
                clipped to ``u_min``/``u_max``; it is overwritten by the next
                control, so copy it to keep it.
            h: The period to integrate, s (:attr:`RunParams.period_s`).

        Returns:
            The outputs at the end of the period: ``x`` alone or :class:`Outputs`.

        Raises:
            Diverged: The plant left its envelope: END ``diverged`` with its message.
        """
        raise NotImplementedError(f"{type(self).__name__}.advance")

    def limits(self) -> Optional[Tuple[Tuple[float, ...], Tuple[float, ...]]]:
        """The input limits the SDK declares and clips to; override to compute them.

        Returns:
            ``(u_min, u_max)`` as tuples of floats, or ``None`` when the
            simulator declares no limits.

        Raises:
            ValueError: Only one of ``u_min`` and ``u_max`` is set.
        """
        if self.u_min is None and self.u_max is None:
            return None
        if self.u_min is None or self.u_max is None:
            raise ValueError(f"{type(self).__name__} declares only one of u_min and u_max")
        return tuple(float(v) for v in self.u_min), tuple(float(v) for v in self.u_max)
