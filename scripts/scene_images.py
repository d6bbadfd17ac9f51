"""Regenerates docs/images/NAME.png: one frame of each built-in scene.

    python scripts/scene_images.py [--threads 1] [NAME ...]

Each scene runs to the time below (a moment worth looking at) at resolution 1 and the
last frame is drawn in the scene's colour."""

import argparse
import os
import tempfile

from mlsrk import scenes
from mlsrk.render import render_png
from mlsrk.runner import run_scene

MOMENT = {"default": 0.6, "dam_break_2d": 0.4, "dam_break_3d": 0.4, "elastic_block_drop": 0.3,
          "elastic_into_fluid": 0.3, "galton_board": 0.6, "mixture_dam_break": 0.4,
          "sand_column_collapse": 0.5, "snowball": 0.8, "clay_impact": 0.2,
          "starch_dissolution": 0.8, "sand_ball_into_pool_3d": 0.3,
          "wet_paper_tear": 0.3, "biscuit_dunk": 0.6, "sand_column_collapse_3d": 0.2,
          "elastic_into_fluid_3d": 0.15, "snowball_3d": 0.45, "showcase_3d": 0.35}

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("names", nargs="*")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--keep", default=None, help="keep the runs in this folder (and reuse them)")
    args = ap.parse_args()
    out = os.path.join(os.path.dirname(__file__), "..", "docs", "images")
    os.makedirs(out, exist_ok=True)
    for name in args.names or scenes.names():
        scene = scenes.load(name)
        with tempfile.TemporaryDirectory() as tmp:
            where = args.keep or tmp
            results = os.path.join(where, f"{name}.vtkhdf")
            if not (args.keep and os.path.isfile(results)):
                files = run_scene(scene, until=MOMENT.get(name, scene.end_time), fps=10,
                                  out_dir=where, threads=args.threads, progress=False,
                                  checkpoint_every=0, log=lambda *a: None)
                print(name, files.summary.steps, "steps", f"{files.summary.wall_seconds:.1f} s",
                      flush=True)
            png = render_png(results, os.path.join(out, f"{name}.png"),
                             color=scene.output.get("color", "material"), width=560)
            print("  ->", png, os.path.getsize(png) // 1024, "KB")
