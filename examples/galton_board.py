"""Galton board: a block of water falls through a staggered grid of disk pegs (2D) and
collects on the floor, run without and with the fluid volume correction.

Shows: the fluid volume correction of the MLSRK paper (Chen, Li, Cao, Jiang, Hu, "A Moving
Least Square Reproducing Kernel Particle Method for Unified Multiphase Continuum
Simulation", ACM TOG 39(6), SIGGRAPH Asia 2020; the talk's "Galton Board" slide, without
and with volume correction). Splitting and merging the stream at every peg accumulates
error in the deformation gradient, so the volume the particles occupy drifts away from
the volume the material law believes it has; the correction relaxes J toward the volume
estimated from the particle configuration (docs/design.md §9, pass 2).

Printed per run, at the start and at the end:
  Σ V       the solver's particle volumes, V_i = V0_i J_i;
  occupied  the volume the particles actually occupy, Σ V0_i times the mean of
            1 / Σ_j V0_j W_ij over particles with a full neighborhood (computed here
            from the positions, independently of the solver; Σ V0 on the lattice);
  spray     the fraction of particles with fewer than d + 1 neighbors.

    python examples/galton_board.py                          # both runs, 500 particles
    python examples/galton_board.py --volume-correction 0.05 # one run
"""

from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _example  # noqa: E402  (shared command line of the examples)

import mlsrk
from mlsrk.preview import preview_png

NAME = "galton_board"
WIDTH, HEIGHT = 0.36, 0.5      # board (m)
# Pegs are 5 spacings in radius (at resolution 1): a collider's mirror ghosts reflect
# particles up to 2 supports (4a) away across the tangent plane, which is only right
# where the surface is flat on that scale. With pegs of radius 2 spacings the images
# reach past the peg's center, and in our tests the stream blew up at the first rows.
PEG_RADIUS, PITCH = 0.02, 0.066
PEG_ROWS = (0.33, 0.275, 0.22, 0.165)
BLOCK = ((0.13, 0.38), (0.23, 0.46))
G = 9.81
DEFAULT_CORRECTIONS = (0.0, 0.05)


def pegs() -> list[tuple[float, float]]:
    """Disk centers: staggered rows, every other row offset by half a pitch."""
    centers = []
    for row, y in enumerate(PEG_ROWS):
        offset = 0.5 * PITCH * (row % 2)
        for x in np.arange(0.5 * WIDTH - 3 * PITCH + offset, WIDTH, PITCH):
            if PEG_RADIUS + 0.01 < x < WIDTH - PEG_RADIUS - 0.01:
                centers.append((float(x), y))
    return centers


def build(volume_correction: float, resolution: float = 1.0, threads: int | None = None,
          regularization: float = 1e-2) -> mlsrk.Simulation:
    """resolution 1: spacing 4 mm, 25 x 20 particles in the block."""
    dx = 0.004 / resolution
    # Sound speed 10x the free-fall speed from the top of the block to the floor.
    c = 10.0 * np.sqrt(2.0 * G * BLOCK[1][1])
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c,
                        volume_correction=volume_correction)
    # regularization 1e-2 (the solver's default is 1e-3): with 1e-3 and no volume
    # correction, a cluster of 2-3 particles left under the top peg starts a step-to-step
    # oscillation of its velocity gradient that grows ~3x per step (t ≈ 0.28 s), and the
    # run stalls with dt -> 1e-10 s. The stronger regularization of the moment matrix
    # tames the gradients of such thin neighborhoods (at the price of a ~1e-2 error in
    # linear consistency).
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0.0, 0.0), (WIDTH, HEIGHT)),
                           walls="separate", regularization=regularization, threads=threads)
    sim.add(mlsrk.Box(*BLOCK), water)
    for center in pegs():
        sim.add_collider(mlsrk.Cylinder(center, PEG_RADIUS), contact="separate")
    return sim


def configuration(x: np.ndarray, V0: np.ndarray, a: float) -> tuple[float, float]:
    """The volume the particles occupy and the fraction of them that is spray, from the
    positions alone (independently of the solver).

    Occupied volume: Σ V0 times the mean of V_i / V0_i = 1 / Σ_j V0_j W_ij (W: the product
    of cubic B-splines of docs/design.md §1 over a^d) over the particles with a full
    neighborhood: at least 3^d neighbors in the support (a lattice has 3^d) and a
    normalized first moment |Σ W r| / Σ W below 0.1 a (about 0.47 a at a flat surface).
    Spray: particles with fewer than d + 1 neighbors, too few to carry a linear basis."""
    def bspline(q):
        q = np.abs(q)
        return np.where(q < 1, 2 / 3 - q ** 2 + 0.5 * q ** 3, np.where(q < 2, (2 - q) ** 3 / 6, 0.0))

    d = x.shape[1]
    ratios, spray = [], 0
    for start in range(0, len(x), 512):  # chunks bound the pair matrix to 512 x n
        r = (x[None, :, :] - x[start:start + 512, None, :]) / a
        w = np.prod(bspline(r), axis=-1) * V0[None, :] / a ** d
        s = w.sum(axis=1)
        count = np.sum(w > 0, axis=1) - 1
        offset = np.linalg.norm(np.einsum("ij,ijk->ik", w, r), axis=1) / s
        full = (offset < 0.1) & (count >= 3 ** d)
        ratios.append(1.0 / s[full])  # V_i / V0_i
        spray += int(np.sum(count < d + 1))
    ratios = np.concatenate(ratios)
    occupied = float(V0.sum() * ratios.mean()) if len(ratios) else float("nan")
    return occupied, spray / len(x)


def volumes(sim: mlsrk.Simulation) -> tuple[float, float, float]:
    """Σ V (the solver's), the occupied volume and the spray fraction (configuration())."""
    a = sim.params.kernel_scale * sim.spacing
    return (float(sim.volumes.sum()),) + configuration(sim.positions, sim.rest_volumes, a)


def comparison_png(runs: list[tuple[float, str]], png: str, frames: int = 4) -> str:
    """Rows: runs; columns: times; the pegs drawn as discs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(runs), frames, figsize=(2.0 * frames, 2.9 * len(runs)),
                             squeeze=False)
    for row, (vc, path) in zip(axes, runs):
        res = mlsrk.read_results(path)
        picks = np.unique(np.linspace(0, res.num_frames - 1, frames).round().astype(int))
        spacing = float(res.attributes["spacing"])
        for ax, k in zip(row, picks):
            ax.set_xlim(0, WIDTH)
            ax.set_ylim(0, HEIGHT)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            for c in pegs():
                ax.add_patch(plt.Circle(c, PEG_RADIUS, color="0.45", lw=0))
            fig.canvas.draw()
            px = ax.transData.transform([[0, 0], [spacing, 0]])
            size = max(0.5, (px[1, 0] - px[0, 0]) * 72 / fig.dpi) ** 2
            x = res.frame(int(k))["positions"]
            ax.scatter(x[:, 0], x[:, 1], s=size, color="tab:blue", linewidths=0)
            ax.set_title(f"vc = {vc:g}, t = {res.times[k]:.2f} s", fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=150)
    plt.close(fig)
    return png


def main(argv=None) -> int:
    parser = _example.parser(__doc__, until=0.7, name=NAME,
                             resolution_help="particle-count scale: spacing 4 mm / resolution")
    parser.add_argument("--volume-correction", type=float, default=None, metavar="RATE",
                        help="fluid volume correction in [0, 1] (default: run both "
                             f"{' and '.join(map(str, DEFAULT_CORRECTIONS))})")
    parser.add_argument("--regularization", type=float, default=1e-2,
                        help="moment-matrix regularization ε (default 1e-2, see build())")
    args = parser.parse_args(argv)

    corrections = DEFAULT_CORRECTIONS if args.volume_correction is None else (args.volume_correction,)
    os.makedirs(args.out, exist_ok=True)
    runs, table = [], []
    for vc in corrections:
        sim = build(vc, args.resolution, args.threads, args.regularization)
        tag = f"{NAME}_vc{vc:g}"
        results = os.path.join(args.out, f"{tag}.vtkhdf")
        print(f"{NAME}: volume correction {vc:g}, {sim.num_particles} particles, "
              f"{len(pegs())} pegs, {sim.threads} threads, until t = {args.until} s")
        start = volumes(sim)
        summary = sim.run(until=args.until, fps=args.fps, output=results, progress=not args.quiet)
        print(summary)
        end = volumes(sim)
        table.append((vc, start, end))
        preview_png(results, os.path.join(args.out, f"{tag}.png"))
        runs.append((vc, results))

    print(f"{NAME}: fluid volume at t = 0 and t = {args.until} s (m² per unit depth)")
    print(f"{'correction':>10} {'Σ V start':>10} {'Σ V end':>10} {'change':>8}"
          f" {'occupied start':>14} {'occupied end':>12} {'change':>8} {'spray end':>9}")
    for vc, (s0, o0, _), (s1, o1, spray) in table:
        # No full neighborhood left (all spray): the occupied volume is undefined.
        occ = (f"{o1:>12.5g} {100 * (o1 / o0 - 1):>+7.2f}%" if np.isfinite(o1)
               else f"{'none full':>12} {'':>8}")
        print(f"{vc:>10g} {s0:>10.5g} {s1:>10.5g} {100 * (s1 / s0 - 1):>+7.2f}%"
              f" {o0:>14.5g} {occ} {100 * spray:>8.1f}%")
    png = comparison_png(runs, os.path.join(args.out, f"{NAME}.png"))
    print(f"{NAME}: results in {args.out}, comparison {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
