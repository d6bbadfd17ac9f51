"""Cost of the grain contact (docs/design.md §7): seconds per step of a built-in sand scene
with grain_contact = 0 and 1, alternating repetitions in one run (a ratio, as the shared
machine is noisy), and the per-pass timings of the last repetition.

    python benchmarks/grain_contact_cost.py [--scenes sand_column_collapse sand_column_collapse_3d]
        [--steps 300 40] [--repeats 3]
Writes benchmarks/out/grain_contact_cost.json.
"""
import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _common import commit, write_json  # noqa: E402
from mlsrk import scenes  # noqa: E402


def seconds_per_step(name, kappa, steps, warmup=20):
    scene = scenes.load(name)
    scene.solver["grain_contact"] = kappa
    sim = scene.build(resolution=1.0, threads=1)
    for _ in range(warmup):
        sim.step()
    sim.reset_timings()
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step()
    return (time.perf_counter() - t0) / steps, dict(sim.timings), sim.num_particles


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", nargs="+", default=["sand_column_collapse", "sand_column_collapse_3d"])
    ap.add_argument("--steps", nargs="+", type=int, default=[300, 40])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    records = []
    for name, steps in zip(args.scenes, args.steps):
        per = {0.0: [], 1.0: []}
        passes = {}
        for _ in range(args.repeats):
            for kappa in (0.0, 1.0):
                s, passes[kappa], n = seconds_per_step(name, kappa, steps)
                per[kappa].append(s)
        ratio = float(np.median(per[1.0]) / np.median(per[0.0]))
        print(f"{name}: {n} particles, s/step without {np.round(per[0.0], 5)}, with "
              f"{np.round(per[1.0], 5)}: {ratio:.3f}x; momentum {passes[0.0]['momentum']:.4f} -> "
              f"{passes[1.0]['momentum']:.4f} s, filter + dashpot {passes[0.0]['filter']:.4f} -> "
              f"{passes[1.0]['filter']:.4f} s over {steps} steps")
        records.append(dict(case="grain_contact_cost", scene=name, particles=n, steps=steps,
                            seconds_per_step_without=per[0.0], seconds_per_step_with=per[1.0],
                            ratio=ratio, passes_without=passes[0.0], passes_with=passes[1.0],
                            commit=commit()))
    print("wrote", write_json("grain_contact_cost.json", records))


if __name__ == "__main__":
    main()
