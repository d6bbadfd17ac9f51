"""2D Taylor–Green vortex (Re = 100, t ≤ 2) against the analytic solution: velocity error
against wall time over resolutions, and at 32 cells the effect of blending α_b, particle
shifting β, the EOS (γ, volume correction) and the kernel scale. Writes
benchmarks/out/taylor_green.json and taylor_green.png.

    python benchmarks/taylor_green.py            # full sweep, ~8 min on one thread
    python benchmarks/taylor_green.py --quick    # resolutions 16, 32 and the 32-cell sweeps at t = 1
"""

from __future__ import annotations

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _common import OUT, write_json  # noqa: E402
from _git import revision  # noqa: E402
from mlsrk.validation import taylor_green  # noqa: E402


def runs(quick: bool):
    """(series, label, cells, options) of the sweep; the defaults are taylor_green's."""
    out = []
    for cells in ([16, 32] if quick else [16, 32, 48, 64]):
        out.append(("resolution (defaults)", f"{cells} cells", cells, {}))
    if not quick:
        for cells in [16, 32, 48, 64]:
            out.append(("resolution, blending 0.995", f"{cells} cells", cells, {"blending": 0.995}))
    for a in [0.995, 0.99, 0.98, 0.95]:
        out.append(("blending", f"alpha_b={a}", 32, {"blending": a}))
    for b in [0.0, 1.0, 2.0, 4.0, 32.0]:
        out.append(("shifting", f"beta={b:g}", 32, {"shifting": b}))
    for g, vc in [(1.0, 0.0), (1.0, 0.05), (7.0, 0.05), (7.0, 1.0)]:
        out.append(("EOS", f"gamma={g:g}, vc={vc:g}", 32, {"gamma": g, "volume_correction": vc}))
    out.append(("kernel scale", "a/dx=1.5", 32, {"kernel_scale": 1.5}))
    out.append(("background pressure", "p0=1", 32, {"background_pressure": 1.0}))
    out.append(("talk defaults", "alpha_b=0.98, beta=0", 32, {"blending": 0.98, "shifting": 0.0}))
    return out


def fmt(v, spec=".4f", diverged=False):
    """A number, or "div" (the run diverged before) / "-" (not reached) for NaN."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "div" if diverged else "-"
    return format(v, spec)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--t-end", type=float, default=None, help="end time (default 2, quick 1)")
    args = ap.parse_args(argv)
    t_end = args.t_end if args.t_end is not None else (1.0 if args.quick else 2.0)
    records, rev = [], revision()
    head = (f"{'series':<27} {'setting':<22} {'cells':>5} {'steps':>6} {'wall s':>7} "
            f"{'L1 t=1':>7} {'Linf t=1':>8} {'L1 t=2':>7} {'Linf t=2':>8} {'KE/KE_ex':>8} {'rate/ex':>7}")
    print(head)
    for series, label, cells, opts in runs(args.quick):
        r = taylor_green(cells, t_end=t_end, threads=args.threads, **opts)
        r.update(code="mlsrk", method="MLSRK", commit=rev, series=series, label=label)
        records.append(r)
        note = f"  (diverged at t={r['diverged_at']:.3f})" if r["diverged"] else ""
        d = r["diverged"]
        print(f"{series:<27} {label:<22} {cells:>5} {r['steps']:>6} {r['wall_seconds']:>7.1f} "
              f"{fmt(r['l1_t1'], diverged=d):>7} {fmt(r['linf_t1'], diverged=d):>8} "
              f"{fmt(r['l1_t2'], diverged=d):>7} {fmt(r['linf_t2'], diverged=d):>8} "
              f"{fmt(r['kinetic_energy_ratio_t_end'], diverged=d):>8} "
              f"{fmt(r['decay_rate'] / r['decay_rate_exact'], '.3f', diverged=d):>7}{note}", flush=True)
    path = write_json("taylor_green.json", records)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker  # noqa: F401
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.8))
    ok = [r for r in records if not r["diverged"]]
    for series in dict.fromkeys(r["series"] for r in ok):
        rs = [r for r in ok if r["series"] == series]
        style = "o-" if series.startswith("resolution") else "s"
        ax1.loglog([r["wall_seconds"] for r in rs], [r["error"] for r in rs], style, label=series)
        if not series.startswith("resolution"):
            for r in rs:
                ax1.annotate(r["label"], (r["wall_seconds"], r["error"]), fontsize=6,
                             xytext=(3, 3), textcoords="offset points")
    ax1.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax1.set_xlabel("wall time (s, 1 thread)")
    ax1.set_ylabel(f"L1 velocity error / max|u| at t={t_end:g}")
    ax1.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=7)
    res = [r for r in ok if r["series"] == "resolution (defaults)"]
    for r in res:
        ax2.semilogy(r["t"], r["max_speed"], label=f"max speed, {r['cells']} cells")
    if res:
        ax2.semilogy(res[-1]["t"], res[-1]["max_speed_exact"], "k--", label="exp(-8π²t/Re)")
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("max speed (m/s)")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(fontsize=7)
    fig.suptitle(f"Taylor–Green vortex, Re=100 (commit {rev}); unlabeled defaults: "
                 "α_b=1, β=8, γ=7, vc=0, a=Δx", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "taylor_green.png"), dpi=110)
    print("wrote", path)


if __name__ == "__main__":
    main()
