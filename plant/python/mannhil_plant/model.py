"""The paper's plant (docs/model.md §1): B747 dynamics, uncertainty examples 1-4, RK4.

``ẋ = A x + B (u + f_t(x)) + B_r s``, integrated over one control period with
``u`` and ``s`` held (zero-order hold) by classic RK4 with ``substeps`` equal
sub-steps.

Every floating-point operation happens in the same order as in
``plant/src/integrator.rs`` and ``plant/src/uncertainty.rs`` (including the
multiplications by zero entries of ``A`` and ``B``), so a lockstep run with
this plant reproduces the built-in plant's trajectory to the last bit or
nearly so. Plain Python floats are IEEE-754 doubles, like Rust's ``f64``; for
a 3-state model they are also faster than numpy arrays, whose per-call
overhead dominates at this size.
"""

import math
from dataclasses import dataclass, field
from typing import List, Sequence, Tuple

#: The B747 state matrix ``A`` (x = [e_I, α, q]).
B747_A = ((0.0, 1.0, 0.0), (0.0, -0.32, 0.86), (0.0, -0.93, -0.43))
#: The B747 input matrix ``B`` (n × m, m = 1).
B747_B = ((0.0,), (-0.02,), (-1.16,))
#: The B747 command input ``B_r``.
B747_B_R = (-1.0, 0.0, 0.0)

#: Uncertainty form ``f = C_f xᵀx`` (example 1).
FORM_QUADRATIC = "quadratic"
#: Uncertainty form ``f = xᵀx + 0.1 C_f`` (examples 2-4).
FORM_QUADRATIC_PLUS_OFFSET = "quadratic_plus_offset"
#: No uncertainty (example 0).
FORM_ZERO = "zero"


@dataclass(frozen=True)
class Coefficient:
    """``C_f`` during one phase: a constant, or ``k ‖x‖`` when ``norm_scaled``."""

    value: float
    norm_scaled: bool = False

    def at(self, norm_x: float) -> float:
        """``C_f`` at a state of Euclidean norm ``norm_x``."""
        return self.value * norm_x if self.norm_scaled else self.value


@dataclass(frozen=True)
class Uncertainty:
    """``f_t(x)``: a form and the ``C_f`` of each phase between abrupt changes."""

    form: str
    phases: Tuple[Coefficient, ...]
    change_times: Tuple[float, ...]

    def phase_at(self, t_k: float, h: float) -> int:
        """The phase in force in the period starting at ``t_k`` (tolerance ``h/2``)."""
        count = 0
        for at in self.change_times:
            if not t_k >= at - 0.5 * h:
                break
            count += 1
        return count

    def value(self, phase: int, x: Sequence[float]) -> float:
        """``f_t(x)`` in ``phase``; ``C_f = k‖x‖`` is re-evaluated at every ``x``."""
        xtx = 0.0
        for v in x:
            xtx += v * v
        c_f = self.phases[phase].at(math.sqrt(xtx))
        if self.form == FORM_QUADRATIC:
            return c_f * xtx
        if self.form == FORM_QUADRATIC_PLUS_OFFSET:
            return xtx + 0.1 * c_f
        return 0.0


def example(number: int) -> Uncertainty:
    """The paper's uncertainty example 1-4 (docs/model.md §1 table); 0 means none.

    Raises ``ValueError`` for any other number.
    """
    c0 = Coefficient(0.1)
    if number == 0:
        return Uncertainty(FORM_ZERO, (Coefficient(0.0),), ())
    if number in (1, 2, 3):
        form = FORM_QUADRATIC if number == 1 else FORM_QUADRATIC_PLUS_OFFSET
        first = {1: 50.0, 2: 10.0, 3: 100.0}[number]
        c1 = Coefficient(c0.value * first)
        c2 = Coefficient(c1.value * 2.0)
        return Uncertainty(form, (c0, c1, c2), (5.0, 25.0))
    if number == 4:
        return Uncertainty(
            FORM_QUADRATIC_PLUS_OFFSET,
            (c0, Coefficient(1.0, True), Coefficient(10.0, True)),
            (5.0, 25.0),
        )
    raise ValueError(f"example must be 0, 1, 2, 3 or 4, got {number}")


@dataclass
class Plant:
    """A plant being simulated: model, uncertainty, state ``x_k`` and tick ``k``.

    ``advance`` integrates exactly one period ``h``; ``time`` is ``k·h``.
    """

    uncertainty: Uncertainty
    h: float
    substeps: int = 10
    a: Tuple[Tuple[float, ...], ...] = B747_A
    b: Tuple[Tuple[float, ...], ...] = B747_B
    b_r: Tuple[float, ...] = B747_B_R
    tick: int = 0
    x: List[float] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.substeps < 1:
            raise ValueError(f"substeps must be >= 1, got {self.substeps}")
        if not (math.isfinite(self.h) and self.h > 0.0):
            raise ValueError(f"h must be finite and > 0, got {self.h}")
        if not self.x:
            self.x = [0.0] * self.n

    @property
    def n(self) -> int:
        """State dimension."""
        return len(self.a)

    @property
    def m(self) -> int:
        """Input dimension."""
        return len(self.b[0])

    def time(self) -> float:
        """``t_k = k h``, s."""
        return float(self.tick) * self.h

    def uncertainty_now(self) -> float:
        """``f_t(x_k)`` at the current time and state."""
        return self.uncertainty.value(self.uncertainty.phase_at(self.time(), self.h), self.x)

    def derivative(self, phase: int, x: Sequence[float], u: Sequence[float], s: float) -> List[float]:
        """``A x + B (u + f_t(x)) + B_r s`` in the operation order of the Rust plant."""
        f = self.uncertainty.value(phase, x)
        out = []
        for i in range(len(x)):
            acc = self.b_r[i] * s
            row = self.a[i]
            for j in range(len(x)):
                acc += row[j] * x[j]
            brow = self.b[i]
            for j in range(len(u)):
                acc += brow[j] * (u[j] + f)
            out.append(acc)
        return out

    def advance(self, u: Sequence[float], s: float) -> None:
        """Integrates one period with ``u`` (length m) and ``s`` held, then ``k += 1``."""
        phase = self.uncertainty.phase_at(self.time(), self.h)
        dt = self.h / float(self.substeps)
        half = 0.5 * dt
        x = self.x
        n = len(x)
        for _ in range(self.substeps):
            k1 = self.derivative(phase, x, u, s)
            k2 = self.derivative(phase, [x[i] + half * k1[i] for i in range(n)], u, s)
            k3 = self.derivative(phase, [x[i] + half * k2[i] for i in range(n)], u, s)
            k4 = self.derivative(phase, [x[i] + dt * k3[i] for i in range(n)], u, s)
            x = [x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in range(n)]
        self.x = x
        self.tick += 1

