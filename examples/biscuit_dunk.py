"""Biscuit dunk (2D).

Shows: a biscuit (porous solid: Drucker–Prager sand with cohesion 2 kPa,
friction angle 30°, ρ = 1400 kg/m³) hangs from a holder (kinematic particles at its top)
with its lower 6 cm dunked in a pool of water. Water soaks into the submerged part by a
miscible Cahn–Hilliard phase field (quadratic free energy, constant mobility,
D = mobility·barrier = 3e-3 m²/s); one Mixture((biscuit, water)) material for every
particle mixes stiffness and density linearly and the yield parameters harmonically
(yield_rule="harmonic") once the water fraction passes 0.2 (yield_threshold, over
yield_width 0.2): a soaked grain has no strength left. The dunked end soaks within
~0.3 s, breaks off at about the waterline and falls apart into the pool, while the dry
part keeps hanging (the wet front climbs a little above the water).

Reproduces the talk's "biscuit dunk" demo. Prints the wet fraction of the biscuit
(particles with c_water > 0.5) over time and the lowest point of the biscuit's material.

    python examples/biscuit_dunk.py                 # ~800 particles, 1.5 s
    python examples/biscuit_dunk.py --resolution 2  # 4x the particles
"""

from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _example import finish, parser, sampled_frames  # noqa: E402

import mlsrk  # noqa: E402

NAME = "biscuit_dunk"
TANK = ((0.0, 0.0), (0.4, 0.26))
DEPTH = 0.11                               # water depth (m)
BISCUIT = ((0.18, 0.05), (0.22, 0.19))     # 4 cm x 14 cm, bottom 6 cm under water
HOLDER = 0.02                              # held length at the top (m)
G = 9.81


def build(resolution: float = 1.0, threads: int | None = None):
    """resolution 1: spacing 8 mm. Returns (sim, biscuit group)."""
    dx = 0.008 / resolution
    c = 10.0 * np.sqrt(2.0 * G * DEPTH)
    biscuit = mlsrk.Sand(density=1400.0, youngs_modulus=3e5, friction_angle=30.0, cohesion=2e3)
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c, viscosity=0.05)
    mix = mlsrk.Mixture((biscuit, water), rule="linear", yield_rule="harmonic",
                        yield_threshold=0.2, yield_width=0.2)
    pf = mlsrk.PhaseField(kappa=1e-9, mobility=3e-3, barrier=1.0, free_energy="quadratic",
                          mobility_model="constant")
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=TANK, walls="slip", threads=threads,
                           phase_field=pf)
    (x0, z0), (x1, z1) = BISCUIT
    body = sim.add(mlsrk.Box((x0, z0), (x1, z1)), mix, concentration=[1.0, 0.0])
    sim.add(mlsrk.Box((x0, z1), (x1, z1 + HOLDER)), mix, kinematic=True, concentration=[1.0, 0.0])
    sim.add(mlsrk.Box(TANK[0], (x0, DEPTH)), mix, concentration=[0.0, 1.0])
    sim.add(mlsrk.Box((x1, 0.0), (TANK[1][0], DEPTH)), mix, concentration=[0.0, 1.0])
    sim.add(mlsrk.Box((x0, 0.0), (x1, z0)), mix, concentration=[0.0, 1.0])
    return sim, body


def main(argv=None) -> int:
    args = parser(__doc__, until=1.5, name=NAME,
                  resolution_help="particle-count scale: spacing 8 mm / resolution").parse_args(argv)
    sim, body = build(args.resolution, args.threads)
    print(f"{NAME}: {sim.num_particles} particles ({len(body.ids)} biscuit)")
    rc = finish(sim, args, NAME, color="concentration")

    ids = np.asarray(body.ids)
    print(f"{NAME}: {'t (s)':>6} {'wet fraction':>12} {'mean c_w':>8} {'lowest biscuit z':>16} {'biscuit bottom z':>16}")
    for t, f in sampled_frames(args, NAME):
        c, x = f["concentration"], f["positions"]
        cw = c[ids, 1]
        dry = x[c[:, 0] > 0.5, 1]
        print(f"{NAME}: {t:>6.2f} {np.mean(cw > 0.5):>12.1%} {cw.mean():>8.3f}"
              f" {x[ids, 1].min():>16.3f} {(dry.min() if dry.size else float('nan')):>16.3f}")
    return rc


if __name__ == "__main__":
    sys.exit(main())
