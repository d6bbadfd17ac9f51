"""Solver throughput: particle-steps per second of the 2D and 3D dam break (a water
column of width a, height 2a, depth a in 3D) at 1e4..1e6 particles, 1 and 2 threads,
with the per-pass split. Writes benchmarks/out/solver_throughput.json.

    python benchmarks/solver_throughput.py           # 1e4, 1e5, 1e6 (2D), 1e4, 1e5 (3D)
    python benchmarks/solver_throughput.py --quick   # 1e4 only
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

import mlsrk  # noqa: E402
from _common import commit, write_json  # noqa: E402


def dam_break_scene(dim, n, threads, **solver):
    a = 1.0
    cells = max(2, int(round((n / 2.0) ** (1.0 / dim))))
    dx = a / cells
    c = 10 * np.sqrt(2 * 9.81 * 2 * a)
    hi = (5 * a,) + (a,) * (dim - 2) + (2.5 * a,)
    sim = mlsrk.Simulation(dim=dim, spacing=dx, domain=((0.0,) * dim, hi), threads=threads, **solver)
    sim.add(mlsrk.Box((0.0,) * dim, (a,) + (a,) * (dim - 2) + (2 * a,)),
            mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c))
    sim.set_hydrostatic()
    return sim


def measure(dim, n, threads, seconds=4.0):
    sim = dam_break_scene(dim, n, threads)
    sim.step()  # warm-up: first neighbor build, allocations
    # Let the column start to collapse so that the measure is not of a lattice at rest.
    sim.reset_timings()
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds or steps < 3:
        sim.step()
        steps += 1
    wall = time.perf_counter() - t0
    return {
        "case": "dam_break_throughput", "code": "mlsrk", "dim": dim, "particles": sim.num_particles,
        "ghosts": int(sim._solver.ghost_count), "threads": threads, "steps": steps,
        "wall_seconds": wall, "particle_steps_per_second": steps * sim.num_particles / wall,
        "dt": sim.last_dt, "timings": sim.timings,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--seconds", type=float, default=4.0)
    args = ap.parse_args(argv)
    sizes = {2: [1e4] if args.quick else [1e4, 1e5, 1e6], 3: [1e4] if args.quick else [1e4, 1e5, 1e6]}
    records, rev = [], commit()
    print(f"{'dim':>3} {'particles':>9} {'thr':>3} {'steps':>5} {'M p-steps/s':>11}  passes")
    for dim in (2, 3):
        for n in sizes[dim]:
            for threads in (1, 2):
                r = measure(dim, int(n), threads, args.seconds)
                r["commit"] = rev
                records.append(r)
                tot = sum(r["timings"].values())
                split = " ".join(f"{k}:{100 * v / tot:.0f}%" for k, v in r["timings"].items() if v / tot > 0.02)
                print(f"{dim:>3} {r['particles']:>9} {threads:>3} {r['steps']:>5} "
                      f"{r['particle_steps_per_second'] / 1e6:>11.3f}  {split}", flush=True)
    print("wrote", write_json("solver_throughput.json", records))


if __name__ == "__main__":
    main()
