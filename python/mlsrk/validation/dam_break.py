"""Dam break, column width a and height 2a (n² = 2), against the surge-front data of
Martin & Moyce (1952). Z = z/a, T = t√(2g/a); error over the measured points with T ≤ 3."""

from __future__ import annotations

import time

import numpy as np

from .. import Box, Fluid, Simulation, _validate
from .reference import martin_moyce


def dam_break(dim: int = 2, cells: int = 20, *, a: float = 0.1, t_end: float = 3.0,
              sound_speed_factor: float = 10.0, threads: int | None = None,
              return_sim: bool = False, **sim_options) -> dict:
    """Runs the dam break with `cells` particles across the column width.

    The tank is 5a long (x) and 2.5a high; in 3D the column spans a depth of a (y) with slip
    walls, and the front is measured on the mid-plane. Returns a dict with the front
    history (T, Z), the reference, the errors (rms and max of Z_sim − Z_ref at the
    reference times with 0 < T ≤ t_end; NaN for a run that ends before the first, T ≈ 0.4),
    particles, steps and wall seconds (and the
    Simulation itself under "sim" with return_sim=True)."""
    dim = _validate.integer("dim", dim, lo=2, hi=3)
    cells = _validate.integer("cells", cells, lo=2)
    a = _validate.positive("a", a)
    t_end = _validate.positive("t_end", t_end)
    sound_speed_factor = _validate.positive("sound_speed_factor", sound_speed_factor)
    g = 9.81
    dx = a / cells
    length, height, depth = 5.0 * a, 2.5 * a, a
    c = sound_speed_factor * np.sqrt(2.0 * g * 2.0 * a)  # 10× the largest free-fall speed
    water = Fluid(density=1000.0, bulk_modulus=1000.0 * c * c)
    if dim == 2:
        domain = ((0.0, 0.0), (length, height))
        column = Box((0.0, 0.0), (a, 2.0 * a))
        gravity = (0.0, -g)
    else:
        domain = ((0.0, 0.0, 0.0), (length, depth, height))
        column = Box((0.0, 0.0, 0.0), (a, depth, 2.0 * a))
        gravity = (0.0, 0.0, -g)
    sim = Simulation(dim=dim, spacing=dx, domain=domain, gravity=gravity, walls="separate",
                     threads=threads, **sim_options)
    sim.add(column, water)
    sim.set_hydrostatic()
    T_ref, Z_ref = martin_moyce()
    t_scale = np.sqrt(a / (2.0 * g))
    T_out = np.linspace(0.0, t_end, int(round(t_end / 0.05)) + 1)
    Z_out = []
    wall = time.perf_counter()
    for T in T_out:
        if T > 0:
            sim.advance(T * t_scale)
        x = sim.positions
        if dim == 3:  # the mid-plane slab of the depth
            mid = np.abs(x[:, 1] - 0.5 * depth) < 1.0 * dx
            x = x[mid]
        Z_out.append((x[:, 0].max() + 0.5 * dx) / a)
    wall = time.perf_counter() - wall
    Z_out = np.array(Z_out)
    sel = (T_ref > 0) & (T_ref <= t_end + 1e-9)
    Z_sim_at_ref = np.interp(T_ref[sel], T_out, Z_out)
    diff = Z_sim_at_ref - Z_ref[sel]
    # Martin & Moyce's first point is at T ≈ 0.4: a shorter run has no error to report.
    rms = float(np.sqrt(np.mean(diff ** 2))) if diff.size else float("nan")
    worst = float(np.max(np.abs(diff))) if diff.size else float("nan")
    return {
        "case": "dam_break", "dim": dim, "cells": cells, "particles": sim.num_particles,
        "steps": sim.steps, "threads": sim.threads, "wall_seconds": wall,
        "error_metric": f"rms(Z - Z_ref), T<={t_end:g}", "error": rms,
        "max_error": worst, "T": T_out.tolist(), "Z": Z_out.tolist(),
        "T_ref": T_ref[sel].tolist(), "Z_ref": Z_ref[sel].tolist(),
        "timings": sim.timings,
        **({"sim": sim} if return_sim else {}),
    }
