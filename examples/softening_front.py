"""Softening where a concentration front passes (2D).

Shows: a tall block of a two-phase
von Mises mixture (phase 0 strong, σ_y = 20 kPa; phase 1 weak, σ_y = 0.3 kPa and half
the stiffness) stands under gravity. A prescribed wetting front moves up the block
(c_1 = 1 below it, smooth over 2 cm, prescribed every 5 ms); the mixture keeps phase 0's strength until c_1 passes
0.3 (yield_threshold), so the wetted base yields and the block slumps from the bottom up."""

import os
import sys

import numpy as np

import mlsrk
import mlsrk.preview
from mlsrk.output import FrameWriter
from _example import parser


def main(argv=None) -> int:
    args = parser(__doc__, until=1.0).parse_args(argv)
    dx = 0.01 / args.resolution
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (1.2, 0.5)), walls="sticky",
                           threads=args.threads)
    strong = mlsrk.VonMises(density=1500.0, youngs_modulus=4e5, yield_stress=2e4)
    weak = mlsrk.VonMises(density=1500.0, youngs_modulus=2e5, yield_stress=3e2, viscosity=1.0)
    mix = mlsrk.Mixture(phases=[strong, weak], rule="geometric", yield_threshold=0.3,
                        yield_width=0.2)
    sim.add(mlsrk.Box((0.5, 0.0), (0.7, 0.3)), mix, concentration=[1.0, 0.0])
    speed, width = 0.4, 0.02  # front speed (m/s) and thickness (m)

    def front(x, t):
        wet = 1.0 / (1.0 + np.exp((x[:, 1] - speed * t) / width))
        return np.c_[1.0 - wet, wet]

    # c is prescribed every 5 ms, which sim.run() cannot do between its frames: this
    # example writes its frames itself (same file format).
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "softening_front.vtkhdf")
    writer = FrameWriter(path, 2, attributes=sim.describe())
    frames = max(1, int(args.until * args.fps))
    writer.write_frame(sim.time, sim.positions[np.argsort(sim.ids)], sim.frame_fields())
    for k in range(frames):
        t_end = (k + 1) * args.until / frames
        while sim.time < t_end - 1e-12:
            sim.set_concentrations(lambda x: front(x, sim.time))
            sim.advance(min(t_end, sim.time + 0.005))
        writer.write_frame(sim.time, sim.positions[np.argsort(sim.ids)], sim.frame_fields())
    writer.close()
    png = mlsrk.preview.preview_png(path, os.path.join(args.out, "softening_front.png"))
    if not args.quiet:
        print(f"wrote {path} and {png}; timings {sim.timings}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
