"""Elastic body into water (2D): a soft Neo-Hookean ball is thrown into a pool, splashes,
dives and floats back up.

Shows: solid–fluid coupling in one discretization, the point of the MLSRK paper (Chen,
Li, Cao, Jiang, Hu, "A Moving Least Square Reproducing Kernel Particle Method for
Unified Multiphase Continuum Simulation", SIGGRAPH Asia 2020): the ball and the water
are particles of the same MLSRK continuum with different constitutive laws (Neo-Hookean
and weakly compressible fluid), so the interface needs no special treatment. The ball
is lighter than water (600 kg/m³), so buoyancy brings it back up. Prints the ball's
center and its deformation at every few frames.

    python examples/elastic_into_fluid.py                 # ~1000 particles
    python examples/elastic_into_fluid.py --resolution 2  # 4x the particles
"""

from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _example  # noqa: E402  (shared command line of the examples)

import mlsrk
from mlsrk.preview import preview_png

NAME = "elastic_into_fluid"
TANK = ((0.0, 0.0), (0.5, 0.4))
DEPTH = 0.12                # water depth (m)
BALL_CENTER, BALL_RADIUS = (0.15, 0.26), 0.04
THROW = (0.8, -1.0)         # initial ball velocity (m/s)
G = 9.81


def build(resolution: float = 1.0, threads: int | None = None) -> mlsrk.Simulation:
    """resolution 1: spacing 8 mm (the pool is 62 x 15 particles)."""
    dx = 0.008 / resolution
    # Fastest speed: the throw plus the fall to the water surface.
    u_max = np.hypot(THROW[0], np.hypot(THROW[1], np.sqrt(2 * G * (BALL_CENTER[1] - DEPTH))))
    c = 10.0 * u_max
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c, volume_correction=0.05)
    rubber = mlsrk.NeoHookean(density=600.0, youngs_modulus=1e5, poisson_ratio=0.3)
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=TANK, walls="separate", threads=threads)
    pool = sim.add(mlsrk.Box(TANK[0], (TANK[1][0], DEPTH)), water)
    sim.set_hydrostatic(pool)
    sim.add(mlsrk.Sphere(BALL_CENTER, BALL_RADIUS), rubber, velocity=THROW)
    return sim


def main(argv=None) -> int:
    parser = _example.parser(__doc__, until=1.0, name=NAME,
                             resolution_help="particle-count scale: spacing 8 mm / resolution")
    args = parser.parse_args(argv)

    sim = build(args.resolution, args.threads)
    os.makedirs(args.out, exist_ok=True)
    results = os.path.join(args.out, f"{NAME}.vtkhdf")
    print(f"{NAME}: {sim.num_particles} particles, {sim.threads} threads, until t = {args.until} s")
    summary = sim.run(until=args.until, fps=args.fps, output=results, progress=not args.quiet)
    print(summary)

    res = mlsrk.read_results(results)
    ball = 1  # material index: water 0, rubber 1
    print(f"{NAME}: {'t (s)':>6} {'ball x':>7} {'ball z':>7} {'ball min J':>10} {'water top':>9}")
    for k in range(0, res.num_frames, max(1, res.num_frames // 10)):
        f = res.frame(k)
        x, mat = f["positions"], f["material"]
        c = x[mat == ball].mean(axis=0)
        print(f"{NAME}: {res.times[k]:>6.2f} {c[0]:>7.3f} {c[1]:>7.3f} {f['J'][mat == ball].min():>10.3f}"
              f" {np.percentile(x[mat == 0, 1], 99):>9.3f}")
    png = preview_png(results, os.path.join(args.out, f"{NAME}.png"))
    print(f"{NAME}: results {results}, preview {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
