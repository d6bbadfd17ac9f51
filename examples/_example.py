"""Shared command line of the examples: --resolution --until --fps --out --threads --quiet."""

from __future__ import annotations

import argparse
import os


def parser(doc: str, until: float) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=doc.strip().splitlines()[0])
    ap.add_argument("--resolution", type=float, default=1.0, help="scales particles per length")
    ap.add_argument("--until", type=float, default=until, help="end time (s)")
    ap.add_argument("--fps", type=float, default=30.0)
    ap.add_argument("--out", default="out", help="output directory")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--quiet", action="store_true")
    return ap


def finish(sim, args, name: str) -> int:
    import mlsrk.preview
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, f"{name}.vtkhdf")
    summary = sim.run(args.until, fps=args.fps, output=path, progress=not args.quiet)
    png = mlsrk.preview.preview_png(path, os.path.join(args.out, f"{name}.png"))
    if not args.quiet:
        print(summary)
        print(f"wrote {path} and {png}")
    return 0
