"""Same-run speed ratios between builds of mlsrk (issue 13): particle-steps per second of
the dam-break column (solver_throughput.py's scene), each build in its own process,
interleaved over --rounds rounds so that load from other processes hits every build
alike; the best round of each is kept. Builds are made by _builds.py from commits
(HEAD: the committed state of this branch, --portable adds it with MLSRK_NATIVE=OFF).
--load starts one busy process per core for the duration of every run (the "under load"
figures); --threads 1 2 gives the 2-thread speed-up. Writes benchmarks/out/<--name>.json.

    python benchmarks/speed_ratio.py --commits eea68cc ca04292 HEAD --portable   # 1e5, 2D + 3D, 1 thread
    python benchmarks/speed_ratio.py --commits HEAD --threads 1 2 --sizes 1e3 1e4 1e5 1e6 --name threads_idle
    python benchmarks/speed_ratio.py --commits HEAD --threads 1 2 --sizes 1e3 1e4 1e5 1e6 --load --name threads_load
    python benchmarks/speed_ratio.py --commits HEAD --threads 2 --sizes 1e4 1e5 --spin build 300000 passive --load
    python benchmarks/speed_ratio.py --commits d4452d1 HEAD --solver reorder_interval=1   # every step rebuilds
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _builds import build, full_hash, python_command  # noqa: E402
from _common import HERE, commit, write_json  # noqa: E402

CHILD = os.path.join(HERE, "_step_rate.py")


def spinners(count: int) -> list[subprocess.Popen]:
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(count)]


def spin_env(spin: str) -> dict:
    """Environment of a run: 'build' leaves the wait policy to the build (libgomp's default
    before issue 13, mlsrk's GOMP_SPINCOUNT after), 'passive' is OMP_WAIT_POLICY=PASSIVE,
    a number is GOMP_SPINCOUNT (libgomp's own default is 300000)."""
    env = {k: v for k, v in os.environ.items() if k not in ("GOMP_SPINCOUNT", "OMP_WAIT_POLICY")}
    if spin == "passive":
        env["OMP_WAIT_POLICY"] = "PASSIVE"
    elif spin != "build":
        env["GOMP_SPINCOUNT"] = spin
    return env


def run_one(pkg: str, dim: int, n: float, threads: int, seconds: float, load: bool, spin: str = "build",
            options: tuple = ()) -> dict:
    busy = spinners(os.cpu_count() or 1) if load else []
    try:
        out = subprocess.run(python_command(pkg, CHILD) + [str(dim), str(n), str(threads), str(seconds), *options],
                             check=True, capture_output=True, text=True, env=spin_env(spin)).stdout
    finally:
        for p in busy:  # only the processes started here, by their handle
            p.kill()
            p.wait()
    return json.loads(out.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--commits", nargs="+", default=["eea68cc", "HEAD"])
    ap.add_argument("--portable", action="store_true", help="also HEAD built with MLSRK_NATIVE=OFF")
    ap.add_argument("--dims", type=int, nargs="+", default=[2, 3])
    ap.add_argument("--sizes", type=float, nargs="+", default=[1e5])
    ap.add_argument("--threads", type=int, nargs="+", default=[1])
    ap.add_argument("--seconds", type=float, default=3.0, help="timed stepping per run")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--load", action="store_true", help="one busy process per core during each run")
    ap.add_argument("--spin", nargs="+", default=["build"],
                    help="wait policies to compare: build, passive, or GOMP_SPINCOUNT values")
    ap.add_argument("--solver", nargs="*", default=[], metavar="KEY=VALUE",
                    help="Simulation options for every build, e.g. reorder_interval=1 (JSON values)")
    ap.add_argument("--name", default="speed_ratio", help="output benchmarks/out/<name>.json")
    args = ap.parse_args(argv)

    builds = [(full_hash(c), build(c)) for c in args.commits]
    if args.portable:
        builds.append((full_hash("HEAD") + "-portable", build("HEAD", native=False)))
    variants = [(name if spin == "build" else f"{name}/spin={spin}", pkg, spin)
                for name, pkg in builds for spin in args.spin]
    best: dict[tuple, dict] = {}
    for rnd in range(args.rounds):
        for dim in args.dims:
            for n in args.sizes:
                for threads in args.threads:
                    for name, pkg, spin in variants:
                        r = run_one(pkg, dim, n, threads, args.seconds, args.load, spin, tuple(args.solver))
                        key = (name, dim, n, threads)
                        r["rounds_psps"] = best.get(key, {}).get("rounds_psps", []) + [r["particle_steps_per_second"]]
                        if key not in best or r["particle_steps_per_second"] > best[key]["particle_steps_per_second"]:
                            best[key] = r
                        else:
                            best[key]["rounds_psps"] = r["rounds_psps"]
                        print(f"round {rnd} {name:>24} {dim}D {r['particles']:>8} thr {threads}: "
                              f"{r['particle_steps_per_second'] / 1e6:.3f} M p-steps/s", flush=True)
    records = []
    ref_name = variants[0][0]
    print(f"\nbest of {args.rounds} rounds{' under load' if args.load else ''}; ratio against {ref_name} "
          f"(same run, same thread count) and 2-thread speed-up")
    print(f"{'build':>24} {'dim':>3} {'particles':>9} {'thr':>3} {'M p-steps/s':>11} {'us/p-step':>9} "
          f"{'ratio':>6} {'x2thr':>6} {'B/particle':>10}  passes (ms/step)")
    for (name, dim, n, threads), r in best.items():
        ref = best.get((ref_name, dim, n, threads))
        one = best.get((name, dim, n, 1))
        ratio = r["particle_steps_per_second"] / ref["particle_steps_per_second"]
        speedup = r["particle_steps_per_second"] / one["particle_steps_per_second"] if one else float("nan")
        passes = " ".join(f"{k}:{1e3 * v:.2f}" for k, v in r["timings"].items() if v > 0.02 * sum(r["timings"].values()))
        print(f"{name:>24} {dim:>3} {r['particles']:>9} {threads:>3} {r['particle_steps_per_second'] / 1e6:>11.3f} "
              f"{1e6 * r['seconds_per_particle_step']:>9.3f} {ratio:>6.2f} {speedup:>6.2f} "
              f"{r['peak_rss_bytes_per_particle']:>10.0f}  {passes}")
        records.append({"case": "dam_break_throughput", "build": name, "dim": dim, "particles": r["particles"],
                        "threads": threads, "steps": r["steps"], "wall_seconds": r["wall_seconds"],
                        "particle_steps_per_second": r["particle_steps_per_second"],
                        "rounds_particle_steps_per_second": r["rounds_psps"],
                        "ratio_vs": ref_name, "ratio": ratio, "speedup_vs_1_thread": speedup,
                        "load": bool(args.load), "solver": args.solver,
                        "peak_rss_bytes_per_particle": r["peak_rss_bytes_per_particle"],
                        "timings_seconds_per_step": r["timings"], "commit": commit()})
    print("wrote", write_json(f"{args.name}.json", records))


if __name__ == "__main__":
    main()
