"""Collapse of a 2D granular column (issue 12, item 3): a column of width L0 and height
H0 = a L0 released against a smooth back wall onto a rough (sticky) floor, as in Lube et
al.'s channel (the wall frictionless and one-sided, walls="separate": with the two-sided
"slip" wall, a symmetry plane, the grains next to it could never leave it and a single
file of them stood against it after the collapse, a stack in equilibrium only because
the wall held it: at a = 4, dx = 0.01, 0.19 m of it over a heap 0.135 m high, which the
height measured; docs/design.md §7). Measured at t = 10 √(H0/g), as the issue asks:

- area: area under the deposit's free surface over the column's (profile_area of
  repose.py); the grains' volume is kept, so a sound scheme keeps it near 1 (a
  sand deposit dilates by a few per cent at most),
- close: fraction of particles within Δx/2 of another (pairing, clustering),
- rest: max speed / √(g H0) over the last tenth of the run,
- runout (L∞ − L0)/L0 and height H∞/L0 against the planar laws of Lube et al. (2005,
  PRE 72, 041301): runout 1.2 a for a ≲ 1.8, 1.9 a^(2/3) for a ≳ 2.8 (blended
  linearly between); height a for a < 1.15, ∝ a^(2/5) above (scaled here by
  1.15^0.6 to meet a at 1.15; their data scatter by about as much) (see also Lajeunesse et al. 2005, Phys. Fluids 17; Lagrée,
  Staron & Popinet 2011, JFM 686, whose μ(I) continuum runs follow the same laws).
"""

from __future__ import annotations

import time

import numpy as np

from .neighbours import neighbour_counts
from .repose import profile_area


def lube_runout(aspect: float) -> float:
    """(L∞ − L0)/L0 of Lube et al. (2005), planar; linear blend over 1.8 < a < 2.8."""
    lo, hi = 1.2 * aspect, 1.9 * aspect ** (2.0 / 3.0)
    w = float(np.clip((aspect - 1.8) / 1.0, 0.0, 1.0))
    return (1.0 - w) * lo + w * hi


def lube_height(aspect: float) -> float:
    """H∞/L0 of Lube et al. (2005), planar."""
    return aspect if aspect < 1.15 else aspect ** 0.4 * 1.15 ** 0.6


def close_fraction(x: np.ndarray, distance: float) -> float:
    """Fraction of points with another point closer than `distance`."""
    return float(np.mean(neighbour_counts(x, distance) > 0))


def column_collapse(aspect: float = 2.0, spacing: float = 0.01, *, width: float | None = None,
                    friction_angle: float = 30.0, duration: float = 10.0, threads: int | None = 1,
                    sand=None, **options) -> dict:
    """Runs the collapse; returns the measures of the module docstring with the Lube
    references, particles, steps and wall seconds. duration in units of √(H0/g); width
    L0 (m), by default 0.1 m, or 0.1/a for a < 1 so that the column is at least 0.1 m
    high; options go to mlsrk.Simulation."""
    import mlsrk
    from .. import _validate

    aspect = _validate.positive("aspect", aspect)
    spacing = _validate.positive("spacing", spacing)
    duration = _validate.positive("duration", duration)
    g = 9.81
    L0 = _validate.positive("width", width) if width is not None else 0.1 * max(1.0, 1.0 / aspect)
    if L0 < 2.0 * spacing or aspect * L0 < 2.0 * spacing:
        raise ValueError(f"the column ({L0:g} m × {aspect * L0:g} m) must be at least 2 "
                         f"spacings ({spacing:g} m) wide and high")
    H0 = aspect * L0
    W = L0 * (2.0 + 1.2 * lube_runout(aspect)) + 0.1
    sim = mlsrk.Simulation(dim=2, spacing=spacing, domain=((0.0, 0.0), (W, H0 + 0.1)),
                           walls="separate", threads=threads, **options)
    sim.add_collider(mlsrk.Box((-0.1, -0.1), (W + 0.1, 0.0)), contact="sticky")  # rough floor
    sim.add(mlsrk.Box((0.0, 0.0), (L0, H0)),
            sand if sand is not None else mlsrk.Sand(friction_angle=friction_angle))
    T = duration * np.sqrt(H0 / g)
    t0 = time.perf_counter()
    speeds = []
    for k in range(1, 101):
        sim.advance(k * T / 100)
        speeds.append(float(np.linalg.norm(sim.velocities, axis=1).max() / np.sqrt(g * H0)))
    x = sim.positions
    return {"case": "column_collapse", "aspect": aspect, "spacing": spacing,
            "friction_angle": friction_angle, "area": profile_area(x, spacing) / (L0 * H0),
            "close": close_fraction(x, 0.5 * spacing), "rest": max(speeds[-10:]),
            "runout": (x[:, 0].max() + 0.5 * spacing - L0) / L0,
            "height": (x[:, 1].max() + 0.5 * spacing) / L0,
            "runout_lube": lube_runout(aspect), "height_lube": lube_height(aspect),
            "particles": sim.num_particles, "steps": sim.steps,
            "wall_seconds": time.perf_counter() - t0, "simulation": sim}
