"""The bundled plant: the paper's B747 with uncertainty example 0-4, as an SDK :class:`Simulator`.

It sends the full state ``x = [e_I, α, q]`` and the true uncertainty ``f``,
and integrates ``ẋ = A x + B (u + f(x)) + B_r s`` with the controller's
command ``s`` (``self.s``) by RK4 in ``substeps`` sub-steps, in the operation
order of the Rust plant (:mod:`mannhil_plant.model`): a lockstep run
reproduces ``mannhil simulate``.
"""

from .model import Plant, example
from .simulator import Outputs, RunParams, Simulator


class B747(Simulator):
    """The B747 longitudinal model of docs/model.md §1 with uncertainty example ``number``."""

    n_outputs = 3
    n_inputs = 1

    def __init__(self, number: int = 1, substeps: int = 10) -> None:
        self.uncertainty = example(number)
        if substeps < 1:
            raise ValueError(f"substeps must be >= 1, got {substeps}")
        self.substeps = substeps
        self.plant_id = f"mannhil-b747 example={number} substeps={substeps}"
        self.plant = None

    def reset(self, run: RunParams) -> Outputs:
        """Starts at ``x = 0``, ``t = 0`` with the run's period."""
        self.plant = Plant(self.uncertainty, run.period_s, self.substeps)
        return Outputs(self.plant.x, f=[self.plant.uncertainty_now()])

    def advance(self, u, h: float) -> Outputs:
        """One period of RK4 with ``u`` and ``self.s`` held (``h`` is the run's, set at reset)."""
        self.plant.advance(u, self.s)
        return Outputs(self.plant.x, f=[self.plant.uncertainty_now()])
