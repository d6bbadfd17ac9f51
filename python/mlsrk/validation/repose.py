"""Repose angle of 2D sand: a pile built from a column under two lifted gates, its flank
angle against the Drucker–Prager friction angle φ (issue 4; benchmarks/sand_repose.py
runs the sweeps, tests/materials/test_plasticity.py the quick case).

The column (2 half_width × height) stands on a sticky (rough) floor between two
frictionless slip walls; the walls rise at lift_speed by `lift`, the sand runs out under
them and heaps up on both sides; then `settle` s at rest. With velocity damping
(Simulation(damping=c), c ≈ 20 /s ≈ 3√(g/H)) the heap builds up quasi-statically and its
flanks stand within 6 % below φ (18.9° / 29.1° / 37.6° at φ = 20° / 30° / 40°,
dx = 0.005); undamped, the column collapses once the gap is ~0.08 m and the run-out
leaves the flanks 14–16 % lower.

The flank angle: column tops over bins of 2 dx, fitted by a line on each side between 20 %
and 80 % of the peak height (the toe's thin layer and the rounded crest left out), the
mean of both sides. At dx = 0.01 a pile is ~10 particles high and single runs scatter by
±2–3°.
"""

from __future__ import annotations

import time

import numpy as np


def _column_tops(x: np.ndarray, dx: float):
    bins = np.arange(x[:, 0].min(), x[:, 0].max() + 2 * dx, 2 * dx)
    idx = np.digitize(x[:, 0], bins)
    cx = 0.5 * (bins[1:] + bins[:-1])
    h = np.array([x[idx == i, 1].max() + dx / 2 if np.any(idx == i) else 0.0
                  for i in range(1, len(bins))])
    return cx, h


def flank_angles(x: np.ndarray, xc: float, dx: float) -> list:
    """Slopes (deg) of the left and right free surface of a heap centered at xc: column
    tops over bins of 2 dx, fitted between 20% and 80% of the peak height. Bins without
    particles (a particle thrown off) do not count; a side with fewer than 2 bins is nan."""
    cx, h = _column_tops(x, dx)
    hmax = h.max()
    angles = []
    for side in (cx < xc, cx > xc):
        sel = side & (h > 0.2 * hmax) & (h < 0.8 * hmax)
        if np.count_nonzero(sel) < 2:
            angles.append(float("nan"))
            continue
        angles.append(float(np.degrees(np.arctan(abs(np.polyfit(cx[sel], h[sel], 1)[0])))))
    return angles


def profile_area(x: np.ndarray, dx: float) -> float:
    """Area under the free surface (column tops over bins of 2 dx, as in flank_angles)."""
    _, h = _column_tops(x, dx)
    return float(h.sum() * 2 * dx)


def lifted_gate_scene(friction_angle: float = 30.0, spacing: float = 0.005, *,
                      damping: float = 20.0, half_width: float = 0.075, height: float = 0.25,
                      lift_speed: float = 0.02, lift: float = 0.2, settle: float = 0.5,
                      width: float = 1.2, sand=None, threads: int | None = 1,
                      solver: dict | None = None):
    """The pile's scene, not yet run: returns (simulation, end time, heap center x).
    sand: the mlsrk.Sand to use (default Sand(friction_angle)); solver: further
    mlsrk.Simulation options (e.g. {"conservative": False})."""
    import mlsrk

    dx, W = spacing, width
    xc, t = W / 2, 0.02
    H = height + 0.1
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (W, H)), walls="sticky",
                           damping=damping, threads=threads, **(solver or {}))
    for lo, hi in (((xc - half_width - t, 0.0), (xc - half_width, height + 0.05)),
                   ((xc + half_width, 0.0), (xc + half_width + t, height + 0.05))):
        sim.add_collider(mlsrk.Box(lo, hi), contact="slip", friction=0.0,
                         velocity=(0.0, lift_speed))
    sim.add(mlsrk.Box((xc - half_width, 0.0), (xc + half_width, height)),
            sand if sand is not None else mlsrk.Sand(friction_angle=friction_angle))
    return sim, lift / lift_speed + settle, xc


def lifted_gate_pile(friction_angle: float = 30.0, spacing: float = 0.005, *,
                     lift_speed: float = 0.02, log=None, **scene):
    """Builds and runs the pile (scene options as in lifted_gate_scene); returns (flank
    angles (deg), packing, simulation). packing: rest volume of the sand over the area
    under its surface profile (1 for a heap as dense as the initial lattice). The run
    advances in 1 s chunks (log(message) after each, if given)."""
    sim, T, xc = lifted_gate_scene(friction_angle, spacing, lift_speed=lift_speed, **scene)
    dx = spacing
    for tt in np.arange(1.0, T + 1e-9, 1.0):
        sim.advance(min(tt, T))
        if log:
            log(f"  φ = {friction_angle:g}°, dx = {dx:g}: t = {sim.time:.1f} s, gate at "
                f"{lift_speed * sim.time:.3f} m, flanks "
                f"{np.round(flank_angles(sim.positions, xc, dx), 1)}, "
                f"KE {sim.kinetic_energy():.1e} J")
    if sim.time < T:
        sim.advance(T)
    x = sim.positions
    packing = float(sim.rest_volumes.sum() / profile_area(x, dx))
    return flank_angles(x, xc, dx), packing, sim


def repose_angle(friction_angle: float = 30.0, spacing: float = 0.01, *, damping: float = 20.0,
                 threads: int | None = 1, **options) -> dict:
    """The lifted-gate pile as a validation case: its repose angle (mean of both flanks)
    against φ. options go to lifted_gate_pile. Returns a dict with repose_angle, flank
    angles, error = angle/φ − 1, packing, particles, steps, wall_seconds."""
    t0 = time.perf_counter()
    angles, packing, sim = lifted_gate_pile(friction_angle, spacing, damping=damping,
                                            threads=threads, **options)
    angle = float(np.mean(angles))
    return {"case": "repose_angle", "friction_angle": friction_angle, "spacing": spacing,
            "damping": damping, "repose_angle": angle, "flank_angles": angles,
            "error": angle / friction_angle - 1.0, "packing": packing,
            "particles": sim.num_particles, "steps": sim.steps,
            "wall_seconds": time.perf_counter() - t0, "simulation": sim}
