"""mannhil_plant: an external plant for the mannhil HIL harness.

It speaks the mannhil wire protocol (docs/protocol.md) over iceoryx2 shared
memory, so ``mannhil run CONFIG --plant external`` can close the loop with a
simulator outside the harness. The package is both a working plant (the
paper's B747 model with uncertainty examples 1-4, ``python -m mannhil_plant``)
and a template: replace :mod:`mannhil_plant.model` with your simulator and
keep :mod:`mannhil_plant.plant`'s loop.
"""

__version__ = "0.1.0"
