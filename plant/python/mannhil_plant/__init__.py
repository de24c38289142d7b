"""mannhil_plant: plants for the mannhil HIL harness, in Python.

A plant process closes the loop with ``mannhil run`` over iceoryx2 shared
memory (or Zenoh, ``MANNHIL_TRANSPORT=zenoh``), speaking the mannhil wire
protocol version 2 (docs/protocol.md). The package is

- an SDK: subclass :class:`Simulator` (``n_outputs``, ``n_inputs``,
  ``reset``, ``advance``) and call :func:`serve`; it does the handshake,
  clock, deadlines, holds and END;
- a working plant built on it: the paper's B747 with uncertainty examples
  0-4 (:class:`~mannhil_plant.b747.B747`, ``python -m mannhil_plant``).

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
"""

from .sdk import Outputs, RunParams, Simulator, plant_arguments, run, serve
from .simulator import Diverged, Unfit

#: The public API, in the order of its reference (docs/python-sdk.md).
__all__ = ["Simulator", "serve", "run", "plant_arguments", "RunParams", "Outputs", "Diverged", "Unfit"]
__version__ = "0.2.0"
