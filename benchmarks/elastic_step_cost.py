"""Cost of an elastic-only step (~1e5 particles, 2D), to check that plasticity and
mixtures add nothing to scenes that use neither (issue 4, item 7).

Run it on two builds (before/after) and compare the per-step wall time as a ratio:
    python benchmarks/elastic_step_cost.py --label before
    python benchmarks/elastic_step_cost.py --label after
Each run appends a record to benchmarks/out/elastic_step_cost.json."""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

import mlsrk

try:
    from _common import OUT, commit, machine
except ImportError:  # run from elsewhere
    import sys
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from _common import OUT, commit, machine


def build(n_side: int, threads: int):
    dx = 1.0 / n_side
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (1.2, 1.2)), threads=threads)
    rubber = mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3)
    sim.add(mlsrk.Box((0.1, 0.0), (1.1, 1.0)), rubber)
    return sim


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--side", type=int, default=316, help="particles per side (316: ~1e5)")
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--label", default="")
    args = ap.parse_args(argv)
    sim = build(args.side, args.threads)
    for _ in range(3):  # warm-up: allocations, first reordering
        sim.step()
    best = np.inf
    timings = None
    for _ in range(args.repeats):
        sim.reset_timings()
        t0 = time.perf_counter()
        for _ in range(args.steps):
            sim.step()
        dt = (time.perf_counter() - t0) / args.steps
        if dt < best:
            best, timings = dt, sim.timings
    rec = {"case": "elastic_step_cost", "label": args.label, "dim": 2,
           "particles": sim.num_particles, "steps": args.steps, "repeats": args.repeats,
           "threads": args.threads, "seconds_per_step": best,
           "pass_seconds": {k: v / args.steps for k, v in timings.items()}, "commit": commit()}
    print(json.dumps(rec))
    os.makedirs(OUT, exist_ok=True)
    path = os.path.join(OUT, "elastic_step_cost.json")
    data = {"machine": machine(), "records": []}
    if os.path.exists(path):
        with open(path) as f:
            data = json.load(f)
    data["records"].append(rec)
    with open(path, "w") as f:
        json.dump(data, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
