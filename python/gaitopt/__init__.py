"""gaitopt: gait optimisation and gait-library tools for the humanoid-walking toolkit.

Layers (each imports only those below it; docs/architecture.md, tests/test_layers.py):
:mod:`gaitopt.robot` (the robot: params.yaml, spec, mirror map, rotations, model generation),
:mod:`gaitopt.gaits` (the gait / gait-library HDF5 format and its query), then the optimizer
(:mod:`gaitopt.cli`, :mod:`gaitopt.solve`, :mod:`gaitopt.guess`, :mod:`gaitopt.verify`,
:mod:`gaitopt.libbuild`, :mod:`gaitopt.inspect_lib`, the compiled :mod:`gaitopt._core`).
This ``__init__`` imports nothing.
"""

__version__ = "0.1.0"
