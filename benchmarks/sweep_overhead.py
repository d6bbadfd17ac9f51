"""What a Dask sweep costs on top of its runs (issue 18 item 4): N runs of one scene,
first one after another in this process (Scene.build + Simulation.run writing results,
as each sweep task does), then as mlsrk.sweep on a LocalCluster of --workers processes
with 1 OpenMP thread each. Reports the cluster start, the wall time of the tasks, the
per-task overhead ((wall − start) × workers − Σ task seconds) / N, i.e. the time a worker
slot spends outside a task per task (scheduling, results back, idling at the end while
the other worker finishes, the first task's import of mlsrk), split into the median gap
between two tasks on one worker and the delay of each worker's first task,
the in-task overhead (task seconds − build − run: parsing, scene.toml, summary.json,
reading the frame count back) and the speed-up over the serial loop. Writes
benchmarks/out/sweep_overhead.json.

    python benchmarks/sweep_overhead.py                       # tiny scene, 16 runs
    python benchmarks/sweep_overhead.py --scene sand_column_collapse --until 0.2 --runs 8
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))

from _common import commit, write_json  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default="tiny", help="built-in scene, .toml, or 'tiny' (the "
                                                    "33-particle scene of the tests)")
    ap.add_argument("--until", type=float, default=0.1)
    ap.add_argument("--runs", type=int, default=16)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()

    import numpy as np

    import mlsrk
    from mlsrk import sweeps
    from mlsrk.scene_file import parse_scene

    if args.scene == "tiny":
        from _scene_util import TINY
        try:
            import tomllib
        except ModuleNotFoundError:  # Python 3.10
            import tomli as tomllib
        scene = tomllib.loads(TINY)
    else:
        scene = args.scene
    cfls = [float(c) for c in np.linspace(0.2, 0.5, args.runs)]
    _, _, tasks = sweeps._plan(scene, {"solver.cfl": cfls})
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        steps = 0
        for t in tasks:
            s = parse_scene(t["text"], t["file"])
            sim = s.build(threads=1)
            steps += sim.run(args.until, fps=s.output.get("fps", 30.0), progress=False,
                             output=os.path.join(tmp, f"{t['index']}.vtkhdf")).steps
        serial = time.perf_counter() - t0
        table = mlsrk.sweep(scene, {"solver.cfl": cfls}, output=os.path.join(tmp, "sweep"),
                            until=args.until, workers=args.workers)
    wall, start = table.attrs["wall_seconds"], table.attrs["setup_seconds"]
    task = float(table["task_seconds"].sum())
    inner = float((table["task_seconds"] - table["build_seconds"] - table["wall_seconds"]).sum())
    gaps, first = [], []
    for _, g in table.sort_values("started").groupby("worker"):
        end = g["started"] + g["task_seconds"]
        gaps += list(g["started"].values[1:] - end.values[:-1])
        first.append(g["started"].iloc[0] - table.attrs["ready_at"])
    rec = {
        "case": f"sweep_overhead/{args.scene}", "dim": int(parse_scene(tasks[0]["text"]).dim),
        "particles": int(table["particles"].iloc[0]), "runs": args.runs,
        "steps": int(table["steps"].sum()), "threads": 1, "workers": args.workers,
        "serial_seconds": serial, "sweep_seconds": wall, "cluster_start_seconds": start,
        "task_seconds_sum": task,
        "per_task_overhead_seconds": ((wall - start) * args.workers - task) / args.runs,
        "in_task_overhead_seconds": inner / args.runs,
        "gap_between_tasks_seconds": float(np.median(gaps)) if gaps else float("nan"),
        "first_task_start_seconds": float(np.max(first)),
        "speedup_vs_serial": serial / wall, "failed": int((table["status"] != "ok").sum()),
        "commit": commit(),
    }
    assert steps == rec["steps"], (steps, rec["steps"])  # the same runs
    for k, v in rec.items():
        print(f"{k:28s} {v:.4g}" if isinstance(v, float) else f"{k:28s} {v}")
    name = "sweep_overhead" + ("" if args.scene == "tiny" else f"_{os.path.basename(args.scene)}")
    print(f"-> {write_json(name + '.json', [rec])}")


if __name__ == "__main__":
    main()
