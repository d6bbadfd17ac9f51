"""Mixture dam break (2D).

Shows: two miscible liquids, water (ρ = 1000 kg/m³, μ_v = 0.01 Pa·s)
and a heavier syrup-like liquid (ρ = 1500 kg/m³, μ_v = 2 Pa·s), stand side by side in one
column behind a dam that is removed at t = 0 (syrup on the dam side). They collapse
together: the syrup leads the surge along the floor, the water follows behind and on top
of it, and the two mix by Cahn–Hilliard diffusion (quadratic free energy,
constant mobility: D = mobility·barrier = 1e-3 m²/s) while they flow. The mechanical
step (~1e-4 s) is far below the phase-field limit (~1e-3 s) here, so each step costs one
explicit phase-field evaluation.

Reproduces the talk's "mixture dam break" demo: one Mixture((water, syrup)) material for
every particle, viscosity mixed geometrically (log-linear) and density linearly in the
concentration the phase field evolves. Prints the phase totals at start and end (the
phase field conserves them to round-off) and the mixing (variance of c_syrup, 0.25 for a
sharp start of equal amounts, 0 once fully mixed) over time.

    python examples/mixture_dam_break.py                 # ~780 particles, 0.8 s, ~40 s on 1 thread
    python examples/mixture_dam_break.py --resolution 2  # 4x the particles
"""

from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _example import finish, parser, sampled_frames  # noqa: E402

import mlsrk  # noqa: E402

NAME = "mixture_dam_break"
TANK = ((0.0, 0.0), (0.8, 0.4))
WIDTH, HEIGHT = 0.2, 0.25   # the column: water in x < WIDTH/2, syrup in WIDTH/2 < x < WIDTH
G = 9.81


def build(resolution: float = 1.0, threads: int | None = None, **solver) -> mlsrk.Simulation:
    """resolution 1: spacing 8 mm; `solver`: further Simulation options (time_integration=...)."""
    dx = 0.008 / resolution
    c = 10.0 * np.sqrt(2.0 * G * HEIGHT)          # sound speed ~10x the surge speed
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c, viscosity=0.01)
    syrup = mlsrk.Fluid(density=1500.0, bulk_modulus=1500.0 * c * c, viscosity=2.0)
    mix = mlsrk.Mixture((water, syrup), rule="geometric")
    pf = mlsrk.PhaseField(kappa=1e-9, mobility=1e-3, barrier=1.0, free_energy="quadratic",
                          mobility_model="constant")
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=TANK, walls="separate", threads=threads,
                           phase_field=pf, **solver)
    sim.add(mlsrk.Box((0.0, 0.0), (WIDTH, HEIGHT)), mix,
            concentration=lambda x: np.where(x[:, :1] < 0.5 * WIDTH, [1.0, 0.0], [0.0, 1.0]))
    return sim


def mixing(c: np.ndarray, w: np.ndarray) -> float:
    """Weighted variance of c_syrup."""
    m = np.average(c, weights=w)
    return float(np.average((c - m) ** 2, weights=w))


def main(argv=None) -> int:
    args = parser(__doc__, until=0.8, name=NAME,
                  resolution_help="particle-count scale: spacing 8 mm / resolution").parse_args(argv)
    sim = build(args.resolution, args.threads)
    print(f"{NAME}: {sim.num_particles} particles, D = {sim.phase_field.mobility * sim.phase_field.barrier:g} m²/s")
    t0 = sim.phase_field_totals()
    print(f"{NAME}: phase totals at start  water {t0[0]:.6e}  syrup {t0[1]:.6e} m²")
    rc = finish(sim, args, NAME, color="concentration")
    t1 = sim.phase_field_totals()
    print(f"{NAME}: phase totals at end    water {t1[0]:.6e}  syrup {t1[1]:.6e} m²"
          f"  (relative change {np.abs(t1 - t0).max() / t0.sum():.1e})")

    print(f"{NAME}: {'t (s)':>6} {'var c_syrup':>11} {'front x':>8} {'syrup x̄':>8} {'water x̄':>8}")
    for t, f in sampled_frames(args, NAME, count=6):
        c, x, V = f["concentration"][:, 1], f["positions"], f["volume"]
        print(f"{NAME}: {t:>6.2f} {mixing(c, V):>11.4f} {x[:, 0].max():>8.3f}"
              f" {np.average(x[:, 0], weights=V * c):>8.3f} {np.average(x[:, 0], weights=V * (1 - c)):>8.3f}")
    print(f"{NAME}: {sim.timings}")
    return rc


if __name__ == "__main__":
    sys.exit(main())
