"""Elastic block drop (2D): a spinning Neo-Hookean block falls onto the floor, squashes and
bounces.

Shows: hyperelasticity with the compressible Neo-Hookean model,
σ = (1/J)[μ(F Fᵀ − I) + λ log(J) I] (the talk's "Hyperelasticity" slide; Chen et al.,
"A Moving Least Square Reproducing Kernel Particle Method for Unified Multiphase Continuum
Simulation", SIGGRAPH Asia 2020), and contact with the domain walls ("separate": no
penetration, free to leave). The block is soft (sound speed ~5x the impact speed) so
that it squashes visibly. Prints the bounce (the block's lowest point, its center of
mass height and its range of J every few frames) and the energy (kinetic + elastic +
gravitational) at the start and at the end.

    python examples/elastic_block_drop.py                 # 400 particles, ~10 s
    python examples/elastic_block_drop.py --resolution 2  # 4x the particles
"""

from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _example  # noqa: E402  (shared command line of the examples)

import mlsrk
from mlsrk.preview import preview_png

NAME = "elastic_block_drop"
SIZE = 0.1                  # block side (m)
DROP = 0.25                 # height of the block's bottom above the floor (m)
DOMAIN = ((0.0, 0.0), (0.6, 0.5))


def build(resolution: float = 1.0, threads: int | None = None) -> mlsrk.Simulation:
    """resolution 1: 20 x 20 particles in the block."""
    dx = SIZE / max(4, int(round(20 * resolution)))
    rubber = mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3)
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=DOMAIN, walls="separate", threads=threads)
    lo = np.array([0.2, DROP])
    center = lo + 0.5 * SIZE
    spin = 4.0  # rad/s, so that it lands on a corner
    drift = np.array([0.4, 0.0])  # m/s

    def velocity(x):
        r = x - center
        return drift + spin * np.stack([-r[:, 1], r[:, 0]], axis=1)

    sim.add(mlsrk.Box(lo, lo + SIZE), rubber, velocity=velocity)
    return sim


def main(argv=None) -> int:
    parser = _example.parser(__doc__, until=1.0, name=NAME,
                             resolution_help="particle-count scale: 20*resolution particles across the block")
    args = parser.parse_args(argv)

    sim = build(args.resolution, args.threads)
    os.makedirs(args.out, exist_ok=True)
    results = os.path.join(args.out, f"{NAME}.vtkhdf")
    print(f"{NAME}: {sim.num_particles} particles, {sim.threads} threads, until t = {args.until} s")
    energy0 = sim.kinetic_energy() + sim.elastic_energy() + sim.gravitational_energy()
    summary = sim.run(until=args.until, fps=args.fps, output=results, progress=not args.quiet)
    print(summary)

    res = mlsrk.read_results(results)
    m = sim.masses[np.argsort(sim.ids)]
    print(f"{NAME}: {'t (s)':>6} {'lowest (m)':>10} {'center (m)':>10} {'min J':>6} {'max J':>6}")
    for k in range(0, res.num_frames, max(1, res.num_frames // 10)):
        f = res.frame(k)
        z = f["positions"][:, 1]
        print(f"{NAME}: {res.times[k]:>6.2f} {z.min():>10.4f} {np.sum(m * z) / m.sum():>10.4f}"
              f" {f['J'].min():>6.3f} {f['J'].max():>6.3f}")
    energy = sim.kinetic_energy() + sim.elastic_energy() + sim.gravitational_energy()
    print(f"{NAME}: energy (kinetic + elastic + gravitational, J per unit depth) "
          f"{energy0:.4g} at the start, {energy:.4g} at the end")
    png = preview_png(results, os.path.join(args.out, f"{NAME}.png"), frames=8)
    print(f"{NAME}: results {results}, preview {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
