"""flexshape: command-shaped trajectories that move flexible machines without leaving them shaking."""

from flexshape.validate import InputError

__version__ = "0.1.0"

__all__ = ["InputError", "__version__"]
