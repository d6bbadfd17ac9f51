"""Sand pile (2D).

Shows: a column of Drucker–Prager sand (φ = 30°) between two gates that lift
slowly; the sand runs out under them and builds a heap. With velocity damping (the
default here, 20 /s) the pile forms quasi-statically and stands at about its friction
angle (29.1° at dx = 0.005, benchmarks/sand_repose.py); --damping 0 shows the undamped
collapse, whose run-out leaves it lower (25.7°). Prints the flank angles at the end."""

import sys

import numpy as np

from _example import finish, parser
from mlsrk.validation.repose import flank_angles, lifted_gate_scene


def main(argv=None) -> int:
    ap = parser(__doc__, until=10.5, name="sand_pile")
    ap.add_argument("--friction-angle", type=float, default=30.0, help="φ (degrees)")
    ap.add_argument("--damping", type=float, default=20.0, help="velocity damping (1/s)")
    args = ap.parse_args(argv)
    dx = 0.01 / args.resolution
    sim, _, xc = lifted_gate_scene(args.friction_angle, dx, damping=args.damping,
                                   threads=args.threads)
    status = finish(sim, args, "sand_pile")
    if not args.quiet:
        angles = flank_angles(sim.positions, xc, dx)
        print(f"flank angles {np.round(angles, 1)} deg, mean {np.mean(angles):.1f} "
              f"(friction angle {args.friction_angle:g})")
    return status


if __name__ == "__main__":
    sys.exit(main())
