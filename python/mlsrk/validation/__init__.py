"""Validation cases against published data, usable from Python and by tests and
benchmarks: each returns the error against its reference and the wall time."""

from .dam_break import dam_break

__all__ = ["dam_break"]
