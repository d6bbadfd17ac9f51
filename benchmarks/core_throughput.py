"""Throughput of the two core passes of every time step (docs/design.md §9, passes 1–3):
neighbor build (cell grid + CSR neighbor lists) and the MLSRK correction (b and ∂b per
particle), in particles per second, against the particle count N.

Particles form a jittered lattice (spacing Δx, jitter ±0.25 Δx), kernel scale
a = --a-ratio · Δx (support side 4a: about (4a/Δx + 1)^d neighbors). Each pass is timed
in C++ by mlsrk._core.time_core_passes_{2d,3d} (best of several repeats) for 1 and 2
OpenMP threads, interleaved over --rounds rounds so that load from other processes
affects both thread counts alike. Writes benchmarks/out/core_throughput.json (one record per run) and
benchmarks/out/core_throughput.png (time per pass vs N, log-log, with an O(N) line).

    python benchmarks/core_throughput.py            # N = 1e3 .. 1e6, 2D and 3D
    python benchmarks/core_throughput.py --quick    # N up to 1e5
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import time
from pathlib import Path

import numpy as np

from mlsrk import _core

HERE = Path(__file__).resolve().parent
SIZES = [1e3, 3e3, 1e4, 3e4, 1e5, 3e5, 1e6]
PASSES = [("neighbor", "neighbor build (grid + lists)"), ("correction", "correction (b, ∂b)")]


def git_commit() -> tuple[str, bool]:
    """HEAD of the repository holding this script, and whether the work tree is dirty."""
    def run(*args):
        return subprocess.run(["git", *args], cwd=HERE, capture_output=True, text=True,
                              check=True).stdout.strip()
    try:
        return run("rev-parse", "HEAD"), bool(run("status", "--porcelain", "--untracked-files=no"))
    except (OSError, subprocess.CalledProcessError):
        return "unknown", False


def jittered_lattice(d: int, target: float, dx: float, seed: int = 0) -> np.ndarray:
    m = max(2, int(round(target ** (1.0 / d))))
    rng = np.random.default_rng(seed)
    axes = [np.arange(m, dtype=np.float64)] * d
    g = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, d)
    return dx * (g + rng.uniform(-0.25, 0.25, g.shape))


def repeats_for(n: int) -> int:
    """Enough repeats that the best-of time is stable, few for the big sets."""
    return int(np.clip(round(3e5 / n), 2, 20))


def time_passes(d: int, x: np.ndarray, a: float, eps: float, threads: int) -> dict:
    """Best-of-repeats time of each pass with `threads` OpenMP threads."""
    _core.set_num_threads(threads)
    fn = _core.time_core_passes_2d if d == 2 else _core.time_core_passes_3d
    return fn(x, np.ones(len(x)), a, eps, repeats_for(len(x)))  # Δx = 1: V = 1


def run_size(d: int, x: np.ndarray, a: float, eps: float, thread_counts: list[int],
             rounds: int) -> dict[int, dict]:
    """Times for every thread count, interleaved over `rounds` rounds (best per pass), so
    that load from other processes hits all thread counts alike and the ratios hold."""
    best: dict[int, dict] = {}
    loads = []
    t0 = time.perf_counter()
    for _ in range(rounds):
        for t in thread_counts:
            if hasattr(os, "getloadavg"):
                loads.append(os.getloadavg()[0])
            r = time_passes(d, x, a, eps, t)
            if t not in best:
                best[t] = dict(r)
            else:
                for key in ("grid_seconds", "list_seconds", "correction_seconds"):
                    best[t][key] = min(best[t][key], r[key])
    wall = time.perf_counter() - t0
    for r in best.values():
        r["wall_seconds"] = wall
        r["load_average_1min_max"] = max(loads) if loads else None
    return best


def make_record(d: int, n: int, threads: int, r: dict, eps: float, a_ratio: float,
                rounds: int, commit: str, dirty: bool) -> dict:
    neighbor = r["grid_seconds"] + r["list_seconds"]
    return {
        "case": f"jittered_lattice_{d}d",
        "dim": d,
        "particles": n,
        "threads": threads,
        "a_ratio": a_ratio,
        "regularization": eps,
        "repeats": repeats_for(n) * rounds,
        "grid_seconds": r["grid_seconds"],
        "list_seconds": r["list_seconds"],
        "neighbor_seconds": neighbor,
        "correction_seconds": r["correction_seconds"],
        "particles_per_second": {
            "grid": n / r["grid_seconds"],
            "list": n / r["list_seconds"],
            "neighbor": n / neighbor,
            "correction": n / r["correction_seconds"],
        },
        "nnz": int(r["nnz"]),
        "neighbors_per_particle": r["nnz"] / n,
        "wall_seconds": r["wall_seconds"],  # all thread counts and rounds of this size
        # Other processes distort multi-thread timings: keep the machine's load with them.
        "load_average_1min_max": r["load_average_1min_max"],
        "commit": commit,
        "dirty": dirty,
    }


def print_table(records: list[dict]) -> None:
    head = (f"{'dim':>3} {'N':>9} {'thr':>3} {'nbrs':>6} {'grid s':>9} {'list s':>9} "
            f"{'corr s':>9} {'nbr Mp/s':>9} {'corr Mp/s':>9} {'x2thr nbr':>9} {'x2thr corr':>10}")
    print(head)
    print("-" * len(head))
    by_key = {(r["dim"], r["particles"], r["threads"]): r for r in records}
    for r in records:
        one = by_key.get((r["dim"], r["particles"], 1))
        speed = ""
        if r["threads"] != 1 and one is not None:
            speed = (f"{one['neighbor_seconds'] / r['neighbor_seconds']:>9.2f} "
                     f"{one['correction_seconds'] / r['correction_seconds']:>10.2f}")
        pps = r["particles_per_second"]
        print(f"{r['dim']:>3} {r['particles']:>9} {r['threads']:>3} {r['neighbors_per_particle']:>6.1f} "
              f"{r['grid_seconds']:>9.2e} {r['list_seconds']:>9.2e} {r['correction_seconds']:>9.2e} "
              f"{pps['neighbor'] / 1e6:>9.2f} {pps['correction'] / 1e6:>9.2f} {speed}")


def plot(records: list[dict], path: Path, a_ratio: float, commit: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True)
    colors = {2: "tab:blue", 3: "tab:red"}
    styles = {1: ("-", "o"), 2: ("--", "s")}
    for ax, (key, title) in zip(axes, PASSES):
        for d in sorted({r["dim"] for r in records}):
            for t in sorted({r["threads"] for r in records}):
                rs = sorted((r for r in records if r["dim"] == d and r["threads"] == t),
                            key=lambda r: r["particles"])
                if not rs:
                    continue
                n = np.array([r["particles"] for r in rs])
                s = np.array([r[f"{key}_seconds"] for r in rs])
                ls, mk = styles.get(t, (":", "^"))
                ax.loglog(n, s, ls, marker=mk, color=colors.get(d, "k"), label=f"{d}D, {t} thread{'s' * (t > 1)}")
        # O(N) reference through the geometric middle of the data of this pass.
        n_all = np.array([r["particles"] for r in records], dtype=float)
        s_all = np.array([r[f"{key}_seconds"] for r in records])
        n_ref = np.array([n_all.min(), n_all.max()])
        c = np.exp(np.median(np.log(s_all / n_all)))
        ax.loglog(n_ref, c * n_ref, color="0.4", lw=1, ls=":", label="O(N) reference")
        ax.set_title(title)
        ax.set_xlabel("particles N")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("time per pass [s] (best of repeats)")
    axes[0].legend(fontsize=8, loc="upper left")
    fig.suptitle(f"mlsrk core throughput, jittered lattice, a = {a_ratio:g} Δx "
                 f"(commit {commit[:10]})", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="N up to 1e5 only")
    p.add_argument("--a-ratio", type=float, default=1.0, help="kernel scale a / Δx (default 1.0)")
    p.add_argument("--regularization", type=float, default=1e-3, help="ε of the moment matrix")
    p.add_argument("--dims", type=int, nargs="+", default=[2, 3], choices=[2, 3])
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    p.add_argument("--rounds", type=int, default=3,
                   help="interleaved rounds over the thread counts (best time is kept)")
    p.add_argument("--out", type=Path, default=HERE / "out", help="output folder")
    args = p.parse_args(argv)
    if not args.a_ratio > 0:
        p.error(f"--a-ratio must be > 0, got {args.a_ratio}")
    if args.rounds < 1:
        p.error(f"--rounds must be >= 1, got {args.rounds}")
    if min(args.threads) < 1:
        p.error(f"--threads must be >= 1, got {args.threads}")

    sizes = [n for n in SIZES if n <= (1e5 if args.quick else 1e6)]
    commit, dirty = git_commit()
    args.out.mkdir(parents=True, exist_ok=True)
    print(f"mlsrk core throughput: commit {commit}{' (dirty)' if dirty else ''}, "
          f"a = {args.a_ratio:g} dx, eps = {args.regularization:g}, OpenMP {_core.has_openmp}, "
          f"{os.cpu_count()} CPUs, {platform.processor() or platform.machine()}")
    records = []
    for d in args.dims:
        for target in sizes:
            x = jittered_lattice(d, target, 1.0)
            best = run_size(d, x, args.a_ratio * 1.0, args.regularization, args.threads, args.rounds)
            for t in args.threads:
                records.append(make_record(d, len(x), t, best[t], args.regularization,
                                           args.a_ratio, args.rounds, commit, dirty))
            del x
    print_table(records)

    json_path = args.out / "core_throughput.json"
    png_path = args.out / "core_throughput.png"
    json_path.write_text(json.dumps(records, indent=1) + "\n")
    plot(records, png_path, args.a_ratio, commit)
    print(f"wrote {json_path} and {png_path}")


if __name__ == "__main__":
    main()
