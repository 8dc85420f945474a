"""gaitopt: gait optimisation and gait-library tools for the humanoid-walking toolkit."""

__version__ = "0.1.0"
