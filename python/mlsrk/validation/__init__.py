"""Validation cases against published data, usable from Python and by tests and
benchmarks: each returns the error against its reference and the wall time."""

from .column_collapse import column_collapse
from .dam_break import dam_break
from .oscillating_plate import oscillating_plate
from .poiseuille import poiseuille
from .repose import repose_angle
from .taylor_green import taylor_green

__all__ = ["column_collapse", "dam_break", "oscillating_plate", "poiseuille", "repose_angle", "taylor_green"]
