"""Dam break in 3D: a water column a wide, a deep and 2a high collapses along a channel
of depth a and length 4a.

Shows: the 3D solver on a free-surface liquid (weakly compressible MLSRK fluid) released
from hydrostatic rest; the surge front runs along the floor, hits the end wall and runs
up it. Setup of Martin & Moyce (1952), "An experimental study of the collapse of liquid
columns on a rigid horizontal plane" (n² = 2), as in the validation of the MLSRK paper
(Chen et al., SIGGRAPH Asia 2020) and mlsrk.validation.dam_break(dim=3); the side walls
are walls of the domain, so the flow is the channel flow of the 2D case with a resolved
depth. Prints the surge front next to Martin & Moyce's data; the preview is the side
view (x, z).

    python examples/dam_break_3d.py                  # 1024 particles, ~20 s on 1 core
    python examples/dam_break_3d.py --resolution 1.5   # 3456 particles, ~2 min
    python examples/dam_break_3d.py --resolution 2   # 8x the particles
"""

from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _example  # noqa: E402  (shared command line of the examples)

import mlsrk
from mlsrk.preview import preview_png

NAME = "dam_break_3d"
A = 0.1  # column width a (m); depth a, height 2a
G = 9.81


def build(resolution: float = 1.0, threads: int | None = None) -> mlsrk.Simulation:
    """The channel [0, 4a] x [0, a] x [0, 3a], the column [0, a] x [0, a] x [0, 2a] in
    hydrostatic equilibrium. resolution 1: 8 particles across the column (1024 in all; a 3D step costs
    ~5x a 2D one per particle, so the default stays small to run in ~20 s on one core)."""
    cells = max(4, int(round(8 * resolution)))
    dx = A / cells
    # Sound speed 10x the largest free-fall speed √(2g·2a): density varies by ~1 %.
    c = 10.0 * np.sqrt(2.0 * G * 2.0 * A)
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c)
    sim = mlsrk.Simulation(dim=3, spacing=dx, domain=((0.0, 0.0, 0.0), (4.0 * A, A, 3.0 * A)),
                           walls="separate", threads=threads)
    sim.add(mlsrk.Box((0.0, 0.0, 0.0), (A, A, 2.0 * A)), water)
    sim.set_hydrostatic()
    return sim


def main(argv=None) -> int:
    parser = _example.parser(__doc__, until=0.25, name=NAME,
                             resolution_help="particle-count scale: 8*resolution particles across the column")
    args = parser.parse_args(argv)

    sim = build(args.resolution, args.threads)
    os.makedirs(args.out, exist_ok=True)
    results = os.path.join(args.out, f"{NAME}.vtkhdf")
    print(f"{NAME}: {sim.num_particles} particles, {sim.threads} threads, until t = {args.until} s")
    summary = sim.run(until=args.until, fps=args.fps, output=results, progress=not args.quiet)
    print(summary)

    _example.print_surge_front(NAME, results, sim.spacing, A, G)
    png = preview_png(results, os.path.join(args.out, f"{NAME}.png"))
    print(f"{NAME}: results {results}, preview {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
