"""mannhil_plant: plants for the mannhil HIL harness, in Python.

A plant process closes the loop with ``mannhil run`` over iceoryx2 shared
memory, speaking the mannhil wire protocol version 2 (docs/protocol.md).
The package is

- an SDK: subclass :class:`Simulator` (``n_outputs``, ``n_inputs``,
  ``reset``, ``advance``) and call :func:`serve`; it does the handshake,
  clock, deadlines, holds and END (:mod:`mannhil_plant.sdk`);
- a working plant built on it: the paper's B747 with uncertainty examples
  0-4 (:class:`~mannhil_plant.b747.B747`, ``python -m mannhil_plant``).
"""

from .sdk import Outputs, RunParams, Simulator, plant_arguments, run, serve
from .simulator import Diverged

__all__ = ["Diverged", "Outputs", "RunParams", "Simulator", "plant_arguments", "run", "serve"]
__version__ = "0.2.0"
