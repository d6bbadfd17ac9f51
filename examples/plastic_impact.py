"""An elastoplastic body shot at a wall (2D).

Shows: a disc of von Mises clay (yield stress
2 kPa) hits a wall at 4 m/s, flattens and stays deformed, next to an elastic Neo-Hookean
disc that bounces back."""

import sys

import mlsrk
from _example import finish, parser


def main(argv=None) -> int:
    args = parser(__doc__, until=0.4).parse_args(argv)
    dx = 0.01 / args.resolution
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (1.0, 0.6)), walls="slip",
                           gravity=(0.0, 0.0), threads=args.threads)
    clay = mlsrk.VonMises(density=1500.0, youngs_modulus=2e5, poisson_ratio=0.3, yield_stress=2e3)
    rubber = mlsrk.NeoHookean(density=1500.0, youngs_modulus=2e5, poisson_ratio=0.3)
    sim.add(mlsrk.Sphere((0.5, 0.4), 0.08), clay, velocity=(4.0, 0.0))
    sim.add(mlsrk.Sphere((0.5, 0.15), 0.08), rubber, velocity=(4.0, 0.0))
    return finish(sim, args, "plastic_impact")


if __name__ == "__main__":
    sys.exit(main())
