"""Sand column collapse (2D).

Shows: a column of Drucker–Prager sand (Klár et al. 2016, friction
angle 30°) released on a rough floor spreads into a heap, like the granular column
experiments of Lube et al. 2005."""

import sys

import mlsrk
from _example import finish, parser


def main(argv=None) -> int:
    args = parser(__doc__, until=1.0).parse_args(argv)
    dx = 0.01 / args.resolution
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (1.2, 0.5)), walls="sticky",
                           threads=args.threads)
    sim.add(mlsrk.Box((0.5, 0.0), (0.7, 0.3)), mlsrk.Sand(friction_angle=30.0))
    return finish(sim, args, "sand_column_collapse")


if __name__ == "__main__":
    sys.exit(main())
