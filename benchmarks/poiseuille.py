"""Start-up of plane Poiseuille flow (Morris, Fox & Zhu 1997) against the series solution:
the error at t = 5 s (steady to 0.7 %) over 10, 20 and 40 rows across the gap at the
defaults, and what the walls' contact distance, the blending and the pair filter do to it.
Writes benchmarks/out/poiseuille.json and poiseuille.png.

    python benchmarks/poiseuille.py            # ~3 min on one thread
    python benchmarks/poiseuille.py --quick    # 10 and 20 rows only
"""

from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _common import OUT, write_json  # noqa: E402
from _git import revision  # noqa: E402
from mlsrk.validation.poiseuille import poiseuille  # noqa: E402


def runs(quick: bool):
    """(series, label, rows, options)."""
    sizes = [10, 20] if quick else [10, 20, 40]
    variants = [("defaults", {}), ("contact_distance 0.3", {"contact_distance": 0.3}),
                ("blending 1", {"blending": 1.0}), ("blending 1, filter 0", {"blending": 1.0, "filter": 0.0}),
                ("filter 0", {"filter": 0.0})]
    return [(name, f"{rows} rows", rows, opts) for name, opts in variants for rows in sizes]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--t-end", type=float, default=5.0)
    args = ap.parse_args(argv)
    records, rev = [], revision()
    print(f"{'series':<24} {'rows':>4} {'steps':>6} {'wall s':>6} {'L2':>7} {'Linf':>7} "
          f"{'centre':>7} {'zigzag':>7} {'row 1':>7}   (errors in units of u_max; centre, row 1: "
          f"speed / exact)")
    for series, label, rows, opts in runs(args.quick):
        r = poiseuille(rows, t_end=args.t_end, threads=args.threads, **opts)
        r.update(code="mlsrk", method="MLSRK", commit=rev, series=series, label=label)
        records.append(r)
        print(f"{series:<24} {rows:>4} {r['steps']:>6} {r['wall_seconds']:>6.1f} {r['l2']:>7.4f} "
              f"{r['linf']:>7.4f} {r['centre']:>7.4f} {r['zigzag']:>7.4f} {r['first_row']:>7.3f}", flush=True)
    path = write_json("poiseuille.json", records)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.8))
    for series in dict.fromkeys(r["series"] for r in records):
        rs = [r for r in records if r["series"] == series]
        ax1.loglog([r["rows"] for r in rs], [r["l2"] for r in rs], "o-", label=series)
    ax1.set_xlabel("rows across the gap")
    ax1.set_ylabel("L2 error of u_x / u_max at t_end")
    ax1.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=7)
    for r in records:
        if r["series"] == "defaults":
            ax2.plot(r["profile"]["u"], r["profile"]["y"], "o", ms=3, label=f"{r['rows']} rows")
    exact = max((r for r in records if r["series"] == "defaults"), key=lambda r: r["rows"])["profile"]
    ax2.plot(exact["exact"], exact["y"], "k-", label="series solution")
    ax2.set_xlabel("u_x (m/s), row means")
    ax2.set_ylabel("y (m)")
    ax2.legend(fontsize=7)
    fig.suptitle(f"Poiseuille start-up, Re = 1.25, t = {args.t_end:g} s (commit {rev})", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "poiseuille.png"), dpi=110)
    print("wrote", path)


if __name__ == "__main__":
    main()
