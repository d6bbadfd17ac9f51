"""Starch dissolution (2D).

Shows: a block of granular starch (Drucker–Prager sand, friction
angle 35°, cohesion 400 Pa: enough for the dry 20 cm block to stand) stands in a water
pool. Water diffuses into the grains through a miscible Cahn–Hilliard phase field
(quadratic free energy, constant mobility, D = mobility·barrier = 3e-3 m²/s); one
Mixture((starch, water)) material for every particle mixes stiffness and density
linearly but the yield parameters harmonically (yield_rule="harmonic": a zero-strength
phase takes the strength to 0) once the water fraction passes 0.15 (yield_threshold,
over yield_width 0.15). So a grain keeps its strength while nearly dry and loses it at
about c_water = 0.3: the soaked base gives way, the block slumps into the pool and
dissolves from the outside in.

Reproduces the talk's "starch dissolution" demo (solid → liquid transition driven by the
phase field). Prints, over time, the fraction of the starch particles with
c_water > 0.5 (dissolved), the starch amount still above the water line, and the height
of the block.

    python examples/starch_dissolution.py                 # ~700 particles, 1.5 s
    python examples/starch_dissolution.py --resolution 2  # 4x the particles
"""

from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _example import finish, parser, sampled_frames  # noqa: E402

import mlsrk  # noqa: E402

NAME = "starch_dissolution"
TANK = ((0.0, 0.0), (0.8, 0.25))
DEPTH = 0.10                            # water depth (m)
BLOCK = ((0.36, 0.0), (0.44, 0.20))     # the starch block, standing on the floor
G = 9.81


def build(resolution: float = 1.0, threads: int | None = None):
    """resolution 1: spacing 1 cm. Returns (sim, starch group)."""
    dx = 0.01 / resolution
    c = 10.0 * np.sqrt(2.0 * G * BLOCK[1][1])      # sound speed ~10x the fastest flow
    starch = mlsrk.Sand(density=1500.0, youngs_modulus=3e5, friction_angle=35.0, cohesion=400.0)
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c, viscosity=0.05)
    mix = mlsrk.Mixture((starch, water), rule="linear", yield_rule="harmonic",
                        yield_threshold=0.15, yield_width=0.15)
    pf = mlsrk.PhaseField(kappa=1e-9, mobility=3e-3, barrier=1.0, free_energy="quadratic",
                          mobility_model="constant")
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=TANK, walls="slip", threads=threads,
                           phase_field=pf)
    block = sim.add(mlsrk.Box(*BLOCK), mix, concentration=[1.0, 0.0])
    sim.add(mlsrk.Box(TANK[0], (BLOCK[0][0], DEPTH)), mix, concentration=[0.0, 1.0])
    sim.add(mlsrk.Box((BLOCK[1][0], 0.0), (TANK[1][0], DEPTH)), mix, concentration=[0.0, 1.0])
    return sim, block


def main(argv=None) -> int:
    args = parser(__doc__, until=1.5, name=NAME,
                  resolution_help="particle-count scale: spacing 1 cm / resolution").parse_args(argv)
    sim, block = build(args.resolution, args.threads)
    print(f"{NAME}: {sim.num_particles} particles ({len(block.ids)} starch)")
    t0 = sim.phase_field_totals()
    rc = finish(sim, args, NAME, color="concentration")
    t1 = sim.phase_field_totals()
    print(f"{NAME}: phase totals starch {t0[0]:.5e} -> {t1[0]:.5e}, water {t0[1]:.5e} -> {t1[1]:.5e} m²")

    ids = np.asarray(block.ids)
    print(f"{NAME}: {'t (s)':>6} {'dissolved':>9} {'mean c_w':>8} {'starch above water':>18} {'height':>7}")
    for t, f in sampled_frames(args, NAME):
        c = f["concentration"]
        cw = c[ids, 1]
        starch_z = f["positions"][c[:, 0] > 0.5, 1]
        above = np.sum(c[:, 0] * f["volume"] * (f["positions"][:, 1] > DEPTH))
        print(f"{NAME}: {t:>6.2f} {np.mean(cw > 0.5):>9.1%} {cw.mean():>8.3f}"
              f" {above:>15.2e} m² {(starch_z.max() if starch_z.size else 0.0):>7.3f}")
    return rc


if __name__ == "__main__":
    sys.exit(main())
