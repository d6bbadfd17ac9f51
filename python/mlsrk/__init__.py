"""mlsrk: Moving Least Square Reproducing Kernel particle simulation of multiphase continua
(Chen et al., SIGGRAPH Asia 2020).

Public surface: Simulation; materials Fluid, NeoHookean, Snow, Sand, VonMises, Mixture;
PhaseField (Cahn–Hilliard evolution of the concentrations);
shapes Box, Sphere, Cylinder, Mesh and sample(); colliders Plane (and the shapes);
load_scene() for TOML scene files and the built-in `scenes`; read_results() (iterable
Frames with units), show() for notebooks; shape_functions(); threads; sweep() runs
parameter sweeps on Dask.distributed (pip install "mlsrk[sweep]"; Dask loads only then)."""

from . import _openmp_env

_openmp_env.configure()  # before _core loads the OpenMP runtime

from . import _core  # noqa: E402
from ._core import DivergenceError
from ._validate import MlsrkWarning
from .colliders import Plane
from .materials import MODEL_CLASSES as _MODEL_CLASSES, Mixture
# The material classes, one per row of the core's model table (material_models.hpp):
# Fluid, NeoHookean, Snow, Sand, VonMises, and any row added there.
globals().update({_cls.__name__: _cls for _cls in _MODEL_CLASSES})
from .phase_field import PhaseField
from .shape_functions import ShapeFunctions, shape_functions
from .output import FrameWriter, read_results
from .frame import Frame
from .fields import FieldInfo
from .show import show
from .shapes import Box, Cylinder, Difference, Intersection, Sphere, Union, sample
from .mesh import Mesh
from .scene_file import SceneError, load_scene
from .simulation import ParticleGroup, RunSummary, Simulation
from . import scenes
from .sweeps import SweepError, SweepKeyError, sweep, sweep_keys

__version__ = "0.1.0"


def set_num_threads(n: int) -> None:
    """Threads used by the C++ core's parallel loops (OpenMP)."""
    from . import _validate

    _core.set_num_threads(_validate.threads("n", n))


def get_num_threads() -> int:
    return _core.get_max_threads()


__all__ = [
    "Simulation", "ParticleGroup", "RunSummary", "DivergenceError", "MlsrkWarning",
    *[_cls.__name__ for _cls in _MODEL_CLASSES], "Mixture", "PhaseField",
    "Box", "Sphere", "Cylinder", "Union", "Intersection", "Difference", "Plane", "Mesh", "sample",
    "FrameWriter", "read_results", "Frame", "FieldInfo", "show", "load_scene", "SceneError",
    "scenes", "sweep", "sweep_keys", "SweepError", "SweepKeyError",
    "ShapeFunctions", "shape_functions", "set_num_threads", "get_num_threads",
]
