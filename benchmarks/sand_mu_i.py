"""μ(I) sand against Bagnold's steady flow down a slope (GDR MiDi 2004).

A 2D layer of sand with rate-dependent friction μ(I) = tan φ + (tan φ_2 − tan φ) I/(I + I0)
(mlsrk.Sand(dynamic_friction_angle=φ_2, grain_diameter=d)) flows down a rough (sticky)
slope of angle θ, periodic along it, from rest. Between φ and φ_2 a steady state exists
with the same inertial number I_θ = I0 (tan θ − tan φ)/(tan φ_2 − tan θ) at every depth, so
the shear rate is γ̇ = I_θ √(p/ρ)/d with p = ρ g cos θ (h − z), which integrates to

    u(z) = (2/3) (I_θ / d) √(g cos θ) (h^{3/2} − (h − z)^{3/2}),   ū = (3/5) u(h).

Case: φ = 20°, φ_2 = 33°, I0 = 0.279, θ = 26°, h = 0.08 m, d = 0.01 m (u(h) = 0.957 m/s,
ū = 0.574 m/s), from rest. The error is ū/ū_Bagnold − 1 at t = 3 s (--compare-at; the
mean still creeps up by ~1 % per 0.25 s there), and the profile's largest deviation over
the upper three quarters of the layer. Then the same run continues to 6 s (--until) to
see whether the flow stays steady: breakdown_time is the first time the layer's depth is
3 % off h. Run for blending = 1 (no PIC smoothing) and the default 0.98, each with the
default pair filter 0.3 and without it (--filters). Measured (benchmarks/RESULTS.md,
"μ(I) flow against Bagnold"): at the defaults the layer is steady from 5 s, 7.7 % below
Bagnold at dx = 0.01 and on it at dx = 0.005 at 6 s; without the filter it keeps
accelerating past Bagnold at 0.98 (+12.7 / +8.0 % at 6 s) and breaks down at 4.25 s at
blending 1 (the particles pair up, the layer compacts and its speed runs away, the same
pairing as in sand_repose.py's piles). Without
μ(I) (rate-independent φ) the same layer accelerates without bound at
g (sin θ − tan φ cos θ) = 1.09 m/s², reported as the control.

Writes benchmarks/out/sand_mu_i.json and sand_mu_i.png. Quick version:
tests/materials/test_plasticity.py::test_mu_i_layer_reaches_bagnold_flow.

    python benchmarks/sand_mu_i.py [--spacings 0.01 0.005] [--until 6] [--threads 1]
        [--grain-contacts 1 0] [--name sand_mu_i]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

import mlsrk

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import OUT, commit, write_json  # noqa: E402

G = 9.81
CASE = dict(phi=20.0, phi2=33.0, i0=0.279, theta=26.0, h=0.08, d=0.01, length=0.2)


def bagnold(z, h, case=CASE):
    """Bagnold's steady velocity (m/s) at height z above the bed of a layer of depth h."""
    th = np.radians(case["theta"])
    i_theta = case["i0"] * (np.tan(th) - np.tan(np.radians(case["phi"]))) / (
        np.tan(np.radians(case["phi2"])) - np.tan(th))
    return 2.0 / 3.0 * i_theta / case["d"] * np.sqrt(G * np.cos(th)) * (
        h ** 1.5 - np.clip(h - np.asarray(z), 0.0, None) ** 1.5)


def inclined_layer(dx, *, until=3.0, blending=1.0, mu_i=True, threads=1, case=CASE, log=None,
                   depths=None, **options):
    """Runs the layer from rest; returns (times, mean velocities, simulation); with
    `depths` set to a list, appends the layer depth (top particle + dx/2) at each time;
    further options go to mlsrk.Simulation."""
    th = np.radians(case["theta"])
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (case["length"], 0.5)),
                           periodic=(True, False), gravity=(G * np.sin(th), -G * np.cos(th)),
                           walls="sticky", blending=blending, threads=threads,
                           **options)
    extra = dict(dynamic_friction_angle=case["phi2"], grain_diameter=case["d"],
                 inertial_number_i0=case["i0"]) if mu_i else {}
    sim.add(mlsrk.Box((0, 0), (case["length"], case["h"])),
            mlsrk.Sand(friction_angle=case["phi"], **extra))
    ts, means = [], []
    for t in np.arange(0.25, until + 1e-9, 0.25):
        sim.advance(t)
        ts.append(float(t))
        means.append(float(np.average(sim.velocities[:, 0], weights=sim.masses)))
        if depths is not None:
            depths.append(float(sim.positions[:, 1].max() + dx / 2))
        if log:
            log(f"  dx = {dx:g}, blending {blending:g}, μ(I) {mu_i}: t = {t:.2f} s, "
                f"mean {means[-1]:.3f} m/s")
    return np.array(ts), np.array(means), sim


def profile(sim, dx):
    """Layer depth h (top particle + dx/2) and (z, mean u) over rows of 2 dx."""
    y, u = sim.positions[:, 1], sim.velocities[:, 0]
    h = float(y.max() + dx / 2)
    z = np.arange(dx / 2, h, 2 * dx)
    return h, z, np.array([u[np.abs(y - zz) < dx].mean() for zz in z])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacings", type=float, nargs="+", default=[0.01, 0.005])
    ap.add_argument("--until", type=float, default=6.0)
    ap.add_argument("--compare-at", type=float, default=3.0,
                    help="time of the comparison with Bagnold (s)")
    ap.add_argument("--blendings", type=float, nargs="+", default=[1.0, 0.98])
    ap.add_argument("--filters", type=float, nargs="+", default=[0.3, 0.0],
                    help="pair velocity filter rates (0.3: the default)")
    ap.add_argument("--grain-contacts", type=float, nargs="+", default=[1.0],
                    help="grain_contact values (1: the default, 0: off)")
    ap.add_argument("--name", default="sand_mu_i", help="base name of the JSON and PNG in benchmarks/out")
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args(argv)
    base = {"dim": 2, "threads": args.threads, "commit": commit(), "case_parameters": CASE}
    records, curves = [], {}
    for dx in args.spacings:
        for blending, rate, kappa in [(b, f, k) for k in args.grain_contacts for f in args.filters
                                      for b in args.blendings]:
            t0 = time.perf_counter()
            _, _, sim = inclined_layer(dx, until=args.compare_at, blending=blending,
                                       threads=args.threads, log=print, filter=rate, grain_contact=kappa)
            h, z, u = profile(sim, dx)
            ub = bagnold(z, h)
            upper = z > 0.25 * h
            mean_ref = 0.6 * float(bagnold(h, h))
            mean_at = float(np.average(sim.velocities[:, 0], weights=sim.masses))
            # The same run continued (a fresh one: advance() is deterministic) to `until`,
            # watching the layer's depth: it stays put in steady flow.
            depths = []
            ts, means, _ = inclined_layer(dx, until=args.until, blending=blending,
                                          threads=args.threads, depths=depths, filter=rate,
                                          grain_contact=kappa)
            depths = np.array(depths)
            broken = np.flatnonzero(np.abs(depths / CASE["h"] - 1.0) > 0.03)
            rec = dict(base, case="sand_mu_i_bagnold", particles=sim.num_particles,
                       steps=sim.steps, wall_seconds=time.perf_counter() - t0, spacing=dx,
                       blending=blending, filter=rate, grain_contact=kappa,
                       compare_at=args.compare_at, times=ts.tolist(),
                       mean_velocity=means.tolist(), depth_series=depths.tolist(),
                       bagnold_mean=mean_ref, depth=h, z=z.tolist(), u=u.tolist(),
                       u_bagnold=ub.tolist(), mean_at_compare=mean_at,
                       profile_error_upper=float(np.max(np.abs(u[upper] / ub[upper] - 1.0))),
                       breakdown_time=float(ts[broken[0]]) if len(broken) else None,
                       error_metric="mean_velocity_over_bagnold_minus_1_at_compare_time",
                       error=float(mean_at / mean_ref - 1.0))
            print({k: v for k, v in rec.items() if k not in ("times", "mean_velocity", "z", "u", "u_bagnold", "depth_series")},
                  flush=True)
            records.append(rec)
            curves[(dx, blending, rate, kappa)] = (ts, means, z, u, h)
    dx = args.spacings[0]
    t0 = time.perf_counter()
    ts, means, sim = inclined_layer(dx, until=args.compare_at, mu_i=False, threads=args.threads)
    accel = float(np.polyfit(ts, means, 1)[0])
    th = np.radians(CASE["theta"])
    rec = dict(base, case="sand_rate_independent_control", particles=sim.num_particles,
               steps=sim.steps, wall_seconds=time.perf_counter() - t0, spacing=dx,
               times=ts.tolist(), mean_velocity=means.tolist(), acceleration=accel,
               expected_acceleration=float(G * (np.sin(th) - np.tan(np.radians(CASE["phi"])) * np.cos(th))),
               error_metric="none", error=None)
    print({k: v for k, v in rec.items() if k not in ("times", "mean_velocity")}, flush=True)
    records.append(rec)
    path = write_json(args.name + ".json", records)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9.5, 3.6))
    for (dx, bl, rate, kappa), (ts, means, z, u, h) in curves.items():
        style = {1.0: "-", 0.98: "--"}.get(bl, ":")
        label = f"dx = {dx:g}, blending {bl:g}, filter {rate:g}, grain contact {kappa:g}"
        ax1.plot(ts, means, style, label=label)
        ax2.plot(u, z, "o" + style, ms=3, label=label)
    mean_ref = 0.6 * float(bagnold(CASE["h"], CASE["h"]))
    ax1.axhline(mean_ref, color="k", lw=0.8, label="Bagnold ū")
    ax1.set_xlabel("t (s)")
    ax1.set_ylabel("mean velocity (m/s)")
    ax1.legend(fontsize=7)
    zz = np.linspace(0, CASE["h"], 50)
    ax2.plot(bagnold(zz, CASE["h"]), zz, "k", lw=1.2, label="Bagnold")
    ax2.set_xlabel(f"u (m/s) at t = {args.compare_at:g} s")
    ax2.set_ylabel("z (m)")
    ax2.legend(fontsize=7)
    fig.suptitle("μ(I) sand on a 26° slope (φ = 20°, φ₂ = 33°, d = 1 cm)", fontsize=9)
    fig.tight_layout()
    png = os.path.join(OUT, args.name + ".png")
    fig.savefig(png, dpi=110)
    print(f"wrote {path} and {png}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
