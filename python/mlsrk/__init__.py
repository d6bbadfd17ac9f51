"""mlsrk: Moving Least Square Reproducing Kernel particle simulation of multiphase continua."""

from . import _core
from .shape_functions import ShapeFunctions, shape_functions

__version__ = "0.1.0"


def set_num_threads(n: int) -> None:
    """Threads used by the C++ core's parallel loops (OpenMP)."""
    if int(n) < 1:
        raise ValueError(f"n must be >= 1, got {n!r}")
    _core.set_num_threads(int(n))


def get_num_threads() -> int:
    return _core.get_max_threads()


__all__ = ["ShapeFunctions", "shape_functions", "set_num_threads", "get_num_threads"]
