"""Repose angle of a 2D sand heap against the Drucker–Prager friction angle (issue 4).

Protocol: a triangular heap of slope β0 = φ + 10° (half-width 0.2 m) is released on a
sticky floor and settles; the repose angle is the mean slope of the two flanks, fitted
to the free surface between 20% and 80% of the final peak height. A heap started at
φ − 10° must stay put (the cone holds it). For a Mohr–Coulomb material in plane strain
(our 2D cone is Mohr–Coulomb exactly) the infinite-slope analysis gives a repose angle of
φ; the measured angle is lower because the heap slumps dynamically (inertia carries the
flowing layer past the static limit) and starts unloaded (gravity load overshoots).

Writes benchmarks/out/sand_repose.json and sand_repose.png. Quick version:
tests/test_plasticity.py::test_sand_heap_repose_angle."""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

import mlsrk

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import OUT, commit, write_json  # noqa: E402


def heap(phi: float, start: float, *, dx: float = 0.01, half_width: float = 0.2,
         until: float = 1.0, threads: int = 1):
    """Settles a heap of slope `start` (deg) of sand with friction angle `phi` (deg).
    Returns (flank angles (deg), final positions, simulation)."""
    W = 1.4
    H = 0.9  # tall enough that the ceiling is far from every heap
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (W, H)), walls="sticky",
                           threads=threads)
    sand = mlsrk.Sand(friction_angle=phi)
    xs = np.arange(dx / 2, W, dx)
    ys = np.arange(dx / 2, H, dx)
    X, Y = (a.ravel() for a in np.meshgrid(xs, ys))
    xc = W / 2
    keep = Y < np.tan(np.radians(start)) * (half_width - np.abs(X - xc))
    sim.add_particles(np.c_[X[keep], Y[keep]], dx * dx, sand)
    sim.advance(until)
    return flank_angles(sim.positions, xc, dx), sim


def flank_angles(x, xc, dx):
    bins = np.arange(x[:, 0].min(), x[:, 0].max() + 2 * dx, 2 * dx)
    idx = np.digitize(x[:, 0], bins)
    cx = 0.5 * (bins[1:] + bins[:-1])
    h = np.array([x[idx == i, 1].max() + dx / 2 if np.any(idx == i) else 0.0
                  for i in range(1, len(bins))])
    hmax = h.max()
    angles = []
    for side in (cx < xc, cx > xc):
        sel = side & (h > 0.2 * hmax) & (h < 0.8 * hmax)
        if np.count_nonzero(sel) < 2:
            angles.append(float("nan"))
            continue
        angles.append(float(np.degrees(np.arctan(abs(np.polyfit(cx[sel], h[sel], 1)[0])))))
    return angles


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--angles", type=float, nargs="+", default=[20.0, 30.0, 40.0])
    ap.add_argument("--spacing", type=float, default=0.01)
    ap.add_argument("--until", type=float, default=1.0)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args(argv)
    records, finals = [], []
    for phi in args.angles:
        for label, start in (("slump", phi + 10.0), ("hold", phi - 10.0)):
            t0 = time.perf_counter()
            angles, sim = heap(phi, start, dx=args.spacing, until=args.until, threads=args.threads)
            wall = time.perf_counter() - t0
            rec = {"case": f"sand_repose_{label}", "dim": 2, "particles": sim.num_particles,
                   "steps": sim.steps, "threads": args.threads, "wall_seconds": wall,
                   "friction_angle": phi, "start_angle": start, "flank_angles": angles,
                   "error_metric": "repose_angle_minus_friction_angle_deg",
                   "error": float(np.mean(angles) - phi), "commit": commit()}
            print(rec, flush=True)
            records.append(rec)
            if label == "slump":
                finals.append((phi, sim.positions.copy()))
    path = write_json("sand_repose.json", records)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(finals) + 1, figsize=(3.6 * (len(finals) + 1), 3.0))
    for ax, (phi, x) in zip(axes, finals):
        ax.scatter(x[:, 0], x[:, 1], s=1.5, c="goldenrod", linewidths=0)
        xc = 0.7
        r = [rr for rr in records if rr["friction_angle"] == phi and rr["case"].endswith("slump")][0]
        for sgn in (-1, 1):
            xx = np.linspace(0, 0.5, 2)
            ax.plot(xc + sgn * xx, x[:, 1].max() - xx * np.tan(np.radians(phi)), "k--", lw=0.8)
        ax.set_title(f"φ = {phi:.0f}°: flanks {np.mean(r['flank_angles']):.1f}°", fontsize=9)
        ax.set_aspect("equal")
        ax.set_ylim(0, None)
    phis = [r["friction_angle"] for r in records if r["case"].endswith("slump")]
    meas = [np.mean(r["flank_angles"]) for r in records if r["case"].endswith("slump")]
    hold = [np.mean(r["flank_angles"]) for r in records if r["case"].endswith("hold")]
    ax = axes[-1]
    ax.plot(phis, phis, "k--", label="repose = φ")
    ax.plot(phis, meas, "o-", label="from φ + 10° (slump)")
    ax.plot(phis, hold, "s-", label="from φ − 10° (hold)")
    ax.set_xlabel("friction angle φ (°)")
    ax.set_ylabel("final flank angle (°)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    png = os.path.join(OUT, "sand_repose.png")
    fig.savefig(png, dpi=120)
    print(f"wrote {path} and {png}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
