"""Command line: `mlsrk run` runs the built-in default scene and writes a results file and
a preview picture."""

from __future__ import annotations

import argparse
import os
import sys


def _run(args) -> int:
    from .preview import preview_png
    from .scenes import SCENES

    if args.scene not in SCENES:
        print(f"mlsrk: unknown scene {args.scene!r}; built-in scenes: {', '.join(SCENES)}",
              file=sys.stderr)
        return 2
    sim, end = SCENES[args.scene](resolution=args.resolution, threads=args.threads)
    until = end if args.until is None else args.until
    os.makedirs(args.out, exist_ok=True)
    results = os.path.join(args.out, f"{args.scene}.h5")
    print(f"mlsrk: scene '{args.scene}', {sim.num_particles} particles, {sim.dim}D, "
          f"{sim.threads} threads, until t = {until} s")
    summary = sim.run(until=until, fps=args.fps, output=results, progress=not args.quiet)
    print(summary)
    png = preview_png(results, os.path.join(args.out, f"{args.scene}.png"))
    print(f"mlsrk: results {os.path.abspath(results)} (VTKHDF, opens in ParaView)")
    print(f"mlsrk: preview {os.path.abspath(png)}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="mlsrk", description="MLSRK multiphase particle simulator")
    sub = parser.add_subparsers(dest="command")
    run = sub.add_parser("run", help="run a built-in scene (default: 'default')")
    run.add_argument("scene", nargs="?", default="default")
    run.add_argument("--resolution", type=float, default=1.0, help="particle-count scale (default 1)")
    run.add_argument("--until", type=float, default=None, help="end time in s")
    run.add_argument("--fps", type=float, default=30.0, help="frames per simulated second")
    run.add_argument("--out", default="mlsrk_out", help="output folder (default mlsrk_out)")
    run.add_argument("--threads", type=int, default=None)
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    if args.command is None:
        args = parser.parse_args(["run"] + (argv or []))
    if args.command == "run":
        return _run(args)
    parser.print_help()
    return 2


if __name__ == "__main__":
    sys.exit(main())
