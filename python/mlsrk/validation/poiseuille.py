"""Start-up of plane Poiseuille flow (Morris, Fox & Zhu 1997, J. Comput. Phys. 136, §4.1):
fluid at rest between no-slip walls y = 0 and y = L, periodic along x, driven from t = 0
by a uniform body force F along x. The series solution is

    u(y, t) = F/(2ν) y (L − y) − Σ_{k odd} 4 F L² / (ν π³ k³) sin(kπy/L) e^{−k²π²νt/L²},

steady at u_max = F L² / (8ν). The case of Morris et al.: L = 0.1 m (here the gap is
spanned by `rows` particle rows), ρ = 1000, ν = 10⁻³ m²/s, F = 10⁻² m/s² (u_max =
1.25 cm/s, Re = u_max L / ν = 1.25); c = 0.5 m/s (Ma 0.025).

Errors are in units of u_max: l2 is the RMS over particles of u_x − u(y, t); per row
(particles binned by their initial row) the mean u_x against u at the row's mean y gives
the profile, its odd–even zigzag (half the second difference of e_k, RMS over rows 2 to
rows − 3: the mode nodal integration does not see) and the first rows' speed against the
exact one there (the walls' contact condition).
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import Box, Fluid, Simulation, _validate


def poiseuille_velocity(y: np.ndarray, t: float, gap: float, nu: float, force: float,
                        terms: int = 200) -> np.ndarray:
    """The series solution u_x(y, t) (m/s) at heights y ∈ [0, gap]."""
    y = np.asarray(y, dtype=float)
    u = force / (2.0 * nu) * y * (gap - y)
    for k in range(1, 2 * terms, 2):
        decay = math.exp(-(k * math.pi) ** 2 * nu * t / gap ** 2)
        if decay < 1e-18:
            break
        u -= 4.0 * force * gap ** 2 / (nu * math.pi ** 3 * k ** 3) * np.sin(k * math.pi * y / gap) * decay
    return u


def poiseuille(rows: int = 20, t_end: float = 5.0, *, gap: float = 0.1, density: float = 1000.0,
               viscosity: float = 1.0, force: float = 0.01, sound_speed: float = 0.5,
               walls: str = "sticky", output_interval: float = 0.5, threads: int | None = None,
               **sim_options) -> dict:
    """Runs the start-up flow with `rows` particle rows across the gap (and rows/2 along
    the periodic length, at least 8) to `t_end` (s). viscosity is the dynamic μ (Pa·s); walls and
    `sim_options` go to Simulation. Samples every `output_interval` s. Returns the
    histories (t, l2, centre speed / exact), the final errors (l2, linf, centre, zigzag,
    first row), the final per-row profile, particles, steps and wall seconds; error is l2
    at t_end."""
    rows = _validate.integer("rows", rows, lo=4)
    t_end = _validate.positive("t_end", t_end)
    gap = _validate.positive("gap", gap)
    density = _validate.positive("density", density)
    viscosity = _validate.positive("viscosity", viscosity)
    force = _validate.positive("force", force)
    sound_speed = _validate.positive("sound_speed", sound_speed)
    output_interval = _validate.positive("output_interval", output_interval)
    dx = gap / rows
    length = dx * max(8, rows // 2)  # the periodic axis must span 6 kernel radii
    nu = viscosity / density
    u_max = force * gap ** 2 / (8.0 * nu)
    fluid = Fluid(density=density, bulk_modulus=density * sound_speed ** 2, viscosity=viscosity)
    sim = Simulation(dim=2, spacing=dx, domain=((0.0, 0.0), (length, gap)), periodic=(True, False),
                     gravity=(force, 0.0), walls=walls, threads=threads, **sim_options)
    sim.add(Box((0.0, 0.0), (length, gap)), fluid)
    row_of = np.clip(np.floor(np.asarray(sim.positions)[:, 1] / dx).astype(int), 0, rows - 1)
    row_by_id = np.empty(int(np.max(sim.ids)) + 1, dtype=int)
    row_by_id[np.asarray(sim.ids)] = row_of

    def errors():
        x, u = np.asarray(sim.positions), np.asarray(sim.velocities)
        e = (u[:, 0] - poiseuille_velocity(x[:, 1], sim.time, gap, nu, force)) / u_max
        row = row_by_id[np.asarray(sim.ids)]
        count = np.bincount(row, minlength=rows)
        y_row = np.bincount(row, x[:, 1], rows) / count
        u_row = np.bincount(row, u[:, 0], rows) / count
        exact_row = poiseuille_velocity(y_row, sim.time, gap, nu, force)
        e_row = (u_row - exact_row) / u_max

        def ratio(k):  # mean speed of rows k against the exact one there
            return float(u_row[k].sum() / exact_row[k].sum())

        return {"l2": float(np.sqrt(np.mean(e ** 2))), "linf": float(np.abs(e).max()),
                "centre": ratio([(rows - 1) // 2, rows // 2]),
                # the odd-even part: half the second difference, RMS over the rows
                # whose stencil stays off the wall rows
                "zigzag": float(np.sqrt(np.mean((0.5 * (e_row[2:-2] - 0.5 * (e_row[1:-3] + e_row[3:-1]))) ** 2))),
                "first_row": ratio([0, rows - 1]),
                "y_row": y_row, "u_row": u_row}

    hist = {"t": [], "l2": [], "centre": []}
    n_out = max(1, int(round(t_end / output_interval)))
    wall = time.perf_counter()
    for k in range(n_out):
        sim.advance(t_end * (k + 1) / n_out)
        final = errors()
        hist["t"].append(sim.time)
        hist["l2"].append(final["l2"])
        hist["centre"].append(final["centre"])
    wall = time.perf_counter() - wall
    return {"rows": rows, "particles": sim.num_particles, "steps": int(sim.steps),
            "wall_seconds": wall, "u_max": u_max, "history": hist,
            "l2": final["l2"], "linf": final["linf"], "centre": final["centre"],
            "zigzag": final["zigzag"], "first_row": final["first_row"],
            "profile": {"y": final["y_row"].tolist(), "u": final["u_row"].tolist(),
                        "exact": poiseuille_velocity(final["y_row"], sim.time, gap, nu, force).tolist()},
            "error": final["l2"]}
