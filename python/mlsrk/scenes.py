"""Built-in scenes: functions that build a ready-to-run Simulation."""

from __future__ import annotations

import numpy as np

from . import Box, Fluid, NeoHookean, Simulation


def default_scene(resolution: float = 1.0, threads: int | None = None) -> tuple[Simulation, float]:
    """A water column breaks against a tank wall and hits an elastic block resting on the
    floor (2D). resolution scales the particle count (1.0: ~3k particles). Returns the
    simulation and its end time (s)."""
    dx = 0.01 / resolution
    c = 10.0 * np.sqrt(2 * 9.81 * 0.4)
    sim = Simulation(dim=2, spacing=dx, domain=((0.0, 0.0), (1.0, 0.6)), walls="separate",
                     threads=threads)
    water = Fluid(density=1000.0, bulk_modulus=1000.0 * c * c)
    rubber = NeoHookean(density=500.0, youngs_modulus=2e5, poisson_ratio=0.3)
    sim.add(Box((0.0, 0.0), (0.25, 0.4)), water)
    sim.set_hydrostatic()
    sim.add(Box((0.6, 0.0), (0.7, 0.12)), rubber)
    return sim, 1.0


SCENES = {"default": default_scene}
