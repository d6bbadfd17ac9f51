"""Wet paper tear (2D).

Shows: a thin sheet of paper (von Mises, E = 0.5 MPa, σ_y = 20 kPa) is
clamped at both ends, and the clamps (kinematic particles) move apart at 0.08 m/s each.
A stripe in the middle of the sheet is wet (initial water concentration 0.7, spreading
slowly by the miscible phase field, D = 2e-5 m²/s). One Mixture((paper, water),
rule="linear", yield_threshold=0.2, yield_width=0.4) material for every particle: the
water phase has no shear modulus and no yield strength, so the wet stripe is softer and
yields at a fraction of the dry stress (σ_y 6 kPa at c_water = 0.7). The dry sheet stays
elastic while the stripe yields (t ≈ 0.04 s), necks and tears through its middle by
t ≈ 0.15 s, off the sheet's centre (x = 0.5 m) where the stripe is (x = 0.55 m).

Reproduces the talk's "wet paper tear" demo (the phase field weakening a solid locally).
Prints the sheet's length and thinnest section over time, and where it separates (the
widest gap along the sheet at the end) next to where the stripe was.

    python examples/wet_paper_tear.py                 # 320 particles, 1 s
    python examples/wet_paper_tear.py --resolution 2  # 4x the particles
"""

from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _example import finish, parser, sampled_frames  # noqa: E402

import mlsrk  # noqa: E402

NAME = "wet_paper_tear"
DOMAIN = ((0.1, 0.08), (0.9, 0.22))
SHEET = ((0.3, 0.14), (0.7, 0.16))    # 40 cm x 2 cm (plane strain)
CLAMP = 0.03                          # clamped length at each end (m)
STRIPE, HALF = 0.55, 0.025             # wet stripe centre and half width (m), off-centre
PULL = 0.08                           # clamp speed (m/s), each end


def wet(x):
    s = 0.7 / (1.0 + np.exp((np.abs(x[:, 0] - STRIPE) - HALF) / 0.004))
    return np.c_[1.0 - s, s]


def build(resolution: float = 1.0, threads: int | None = None):
    """resolution 1: spacing 5 mm (the sheet is 4 particles thick)."""
    dx = 0.005 / resolution
    paper = mlsrk.VonMises(density=800.0, youngs_modulus=5e5, poisson_ratio=0.3, yield_stress=2e4,
                           viscosity=1.0)
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=2e5, viscosity=1.0)
    mix = mlsrk.Mixture((paper, water), rule="linear", yield_threshold=0.2, yield_width=0.4)
    pf = mlsrk.PhaseField(kappa=1e-10, mobility=2e-5, barrier=1.0, free_energy="quadratic",
                          mobility_model="constant")
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=DOMAIN, walls="slip", gravity=(0.0, 0.0),
                           threads=threads, phase_field=pf)
    (x0, y0), (x1, y1) = SHEET
    sheet = sim.add(mlsrk.Box((x0 + CLAMP, y0), (x1 - CLAMP, y1)), mix, concentration=wet)
    sim.add(mlsrk.Box((x0, y0), (x0 + CLAMP, y1)), mix, kinematic=True, velocity=(-PULL, 0.0))
    sim.add(mlsrk.Box((x1 - CLAMP, y0), (x1, y1)), mix, kinematic=True, velocity=(PULL, 0.0))
    return sim, sheet


def gaps(x: np.ndarray, dx: float):
    """Sorted x of the sheet's particles -> (position of the widest gap, its width)."""
    xs = np.sort(x)
    d = np.diff(xs)
    k = int(np.argmax(d))
    return 0.5 * (xs[k] + xs[k + 1]), d[k]


def main(argv=None) -> int:
    args = parser(__doc__, until=1.0, name=NAME,
                  resolution_help="particle-count scale: spacing 5 mm / resolution").parse_args(argv)
    sim, sheet = build(args.resolution, args.threads)
    dx = sim.spacing
    print(f"{NAME}: {sim.num_particles} particles, wet stripe at x = {STRIPE} m (sheet centre 0.5 m)")
    rc = finish(sim, args, NAME, color="concentration")

    ids = np.asarray(sheet.ids)
    print(f"{NAME}: {'t (s)':>6} {'length':>7} {'thinnest':>8} {'at x':>6} {'widest gap':>10} {'at x':>6}")
    for t, f in sampled_frames(args, NAME):  # the last one is the final frame
        x = f["positions"]
        xa = x[:, 0]
        # Thickness per 2-spacing bin along the deformed sheet (particles of the bin's column).
        edges = np.arange(xa.min(), xa.max() + 2 * dx, 2 * dx)
        bins = np.digitize(xa, edges)
        thick = np.array([np.ptp(x[bins == b, 1]) + dx if np.any(bins == b) else 0.0
                          for b in range(1, len(edges))])
        inner = slice(3, len(thick) - 3)
        kmin = int(np.argmin(thick[inner])) + 3
        gx, gw = gaps(x[ids, 0], dx)
        print(f"{NAME}: {t:>6.2f} {xa.max() - xa.min():>7.3f} {thick[kmin]:>8.4f}"
              f" {0.5 * (edges[kmin] + edges[kmin + 1]):>6.3f} {gw:>10.4f} {gx:>6.3f}")
    gx, gw = gaps(x[ids, 0], dx)
    torn = gw > 3 * dx
    print(f"{NAME}: {'separated' if torn else 'not separated (widest gap ' + f'{gw:.4f} m)'}"
          f" at x = {gx:.3f} m; the wet stripe started at x = {STRIPE} m")
    return rc


if __name__ == "__main__":
    sys.exit(main())
