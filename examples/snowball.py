"""Rolling snowball (2D).

Shows: a ball of Stomakhin et al. 2013 snow rolls down a snow-covered
slope of the same continuum, the talk's snow demo in two dimensions. Snow that is
compressed hardens (exp(ξ(1 − J_p))), torn snow crumbles."""

import sys

import numpy as np

import mlsrk
from _example import finish, parser


def main(argv=None) -> int:
    args = parser(__doc__, until=1.0).parse_args(argv)
    dx = 0.01 / args.resolution
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (2.0, 0.8)), walls="sticky",
                           threads=args.threads)
    snow = mlsrk.Snow()
    # A wedge of packed snow, 15° slope, and a ball rolling onto it.
    slope = np.tan(np.radians(15.0))
    xs = np.arange(dx / 2, 2.0, dx)
    ys = np.arange(dx / 2, 0.8, dx)
    X, Y = (a.ravel() for a in np.meshgrid(xs, ys))
    ground = Y < 0.05 + slope * (2.0 - X) * 0.5
    sim.add_particles(np.c_[X[ground], Y[ground]], dx * dx, snow)
    r, cx = 0.1, 0.3
    cy = 0.05 + slope * (2.0 - cx) * 0.5 + r + dx
    sim.add(mlsrk.Sphere((cx, cy), r), snow,
            velocity=lambda x: np.c_[2.0 - 20.0 * (x[:, 1] - cy), 20.0 * (x[:, 0] - cx)])
    return finish(sim, args, "snowball")


if __name__ == "__main__":
    sys.exit(main())
