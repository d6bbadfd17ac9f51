"""Cahn–Hilliard phase field (issue 5): three measurements, one JSON each in benchmarks/out/.

profile   A flat double-well interface pair in a periodic strip relaxes to the analytic
          c = ½[tanh((x−¼)/ℓ) − tanh((x−¾)/ℓ)], ℓ = √(2κ/A); max and mean errors against
          resolution, and the observed order.
jittered  The same relaxation (one interface) on particles jittered by ±0.25Δx between
          slip walls, degenerate mobility.
steps     The large-step option (RKL2 super-steps) against the plain explicit update
          (forward Euler substeps at the stability limit) on the same relaxation: error
          relative to a fine explicit reference, right-hand-side evaluations and wall time.
spinodal  Spinodal decomposition of c = ½ + noise on a periodic lattice: characteristic
          domain size L(t) = 2π Σ S(k) / Σ |k| S(k) from the structure factor, the
          free energy E_h(t), conservation and bounds. Late-time coarsening in
          Cahn–Hilliard with constant mobility goes as t^{1/3} (Lifshitz–Slyozov).

    python benchmarks/phase_field.py [profile] [jittered] [steps] [spinodal] [--quick]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

import mlsrk  # noqa: E402
from _common import OUT, commit, write_json  # noqa: E402

WATER = mlsrk.Fluid(density=1000.0, bulk_modulus=1e5)
KAPPA, A, MOB = 1.25e-3, 1.0, 1.0


def profile(x, ell):
    return 0.5 * (np.tanh((x - 0.25) / ell) - np.tanh((x - 0.75) / ell))


def strip(nx, integrator="rkl2"):
    pf = mlsrk.PhaseField(kappa=KAPPA, mobility=MOB, barrier=A, mobility_model="constant",
                          integrator=integrator)
    dx = 1.0 / nx
    sim = mlsrk.Simulation(2, dx, ((0, 0), (1, 8 * dx)), periodic=(True, True), gravity=(0, 0),
                           phase_field=pf, threads=1)
    ell = pf.interface_width
    c0 = lambda x: np.stack([profile(x[:, 0], 2 * ell), 1 - profile(x[:, 0], 2 * ell)], 1)
    sim.add(mlsrk.Box((0, 0), (1, 8 * dx)), mlsrk.Mixture((WATER, WATER)), kinematic=True,
            concentration=c0)
    return sim, ell


def run_strip(sim, dt, until):
    evaluations = steps = 0
    t0 = time.perf_counter()
    while sim.time < until - 1e-12:
        sim.step(min(dt, until - sim.time))
        evaluations += sim._solver.phase_field_evaluations
        steps += 1
    return time.perf_counter() - t0, evaluations, steps


def case_profile(quick):
    records = []
    cells = (32, 64) if quick else (32, 64, 128)
    for nx in cells:
        sim, ell = strip(nx)
        total0 = sim.phase_field_totals()
        wall, ev, steps = run_strip(sim, 4e-3, 0.4)
        c, x = sim.concentrations[:, 0], sim.positions[:, 0]
        err = np.abs(c - profile(x, ell))
        rec = dict(case="phase_field_profile", dim=2, cells=nx, particles=sim.num_particles,
                   spacing=1.0 / nx, width_over_spacing=ell * nx, steps=steps, evaluations=ev,
                   threads=1, wall_seconds=wall, metric="max |c - c_tanh| at t = 0.4",
                   max_error=float(err.max()), mean_error=float(err.mean()),
                   conservation=float(np.abs(sim.phase_field_totals() - total0).max() / total0.sum()),
                   clipped=sim.phase_field_stats()["clipped"], commit=commit())
        records.append(rec)
        print(f"profile  cells {nx:4d}  ℓ/Δx {ell * nx:4.1f}  max err {rec['max_error']:.3e}  "
              f"mean err {rec['mean_error']:.3e}  |Δ total|/total {rec['conservation']:.1e}  "
              f"wall {wall:6.2f} s", flush=True)
    for a, b in zip(records, records[1:]):
        b["order_max"] = float(np.log(a["max_error"] / b["max_error"]) / np.log(2))
        b["order_mean"] = float(np.log(a["mean_error"] / b["mean_error"]) / np.log(2))
        print(f"profile  order {a['cells']}->{b['cells']}: max {b['order_max']:.2f}, mean {b['order_mean']:.2f}")
    print("wrote", write_json("phase_field_profile.json", records))
    return records


def case_jittered(quick):
    """One interface in a strip with slip walls (ghosts fold into their sources), particles
    jittered by up to ±0.25Δx, degenerate mobility, relaxed from a tanh twice too wide."""
    records = []
    for nx in ((32, 64) if quick else (32, 64, 128)):
        pf = mlsrk.PhaseField(kappa=KAPPA, mobility=MOB, barrier=A, mobility_model="degenerate")
        dx = 1.0 / nx
        sim = mlsrk.Simulation(2, dx, ((0, 0), (1, 6 * dx)), periodic=(False, True), gravity=(0, 0),
                               walls="slip", phase_field=pf, threads=1)
        ell = pf.interface_width
        half = lambda x, w: 0.5 * (1 + np.tanh((x - 0.5) / w))
        sim.add(mlsrk.Box((0, 0), (1, 6 * dx)), mlsrk.Mixture((WATER, WATER)), kinematic=True,
                jitter=0.25, concentration=lambda x: np.stack([half(x[:, 0], 2 * ell),
                                                               1 - half(x[:, 0], 2 * ell)], 1))
        total0 = sim.phase_field_totals()
        wall, ev, steps = run_strip(sim, 4e-3, 0.3)
        err = np.abs(sim.concentrations[:, 0] - half(sim.positions[:, 0], ell))
        rec = dict(case="phase_field_profile_jittered", dim=2, cells=nx, particles=sim.num_particles,
                   jitter=0.25, steps=steps, evaluations=ev, threads=1, wall_seconds=wall,
                   metric="max |c - c_tanh| at t = 0.3", max_error=float(err.max()),
                   mean_error=float(err.mean()),
                   conservation=float(np.abs(sim.phase_field_totals() - total0).max() / total0.sum()),
                   commit=commit())
        records.append(rec)
        print(f"jittered cells {nx:4d}  max err {rec['max_error']:.3e}  mean err {rec['mean_error']:.3e}  "
              f"|Δ total|/total {rec['conservation']:.1e}  wall {wall:6.2f} s", flush=True)
    print("wrote", write_json("phase_field_profile_jittered.json", records))
    return records


def case_steps(quick):
    # Compared during the relaxation (t = 0.05 of ~0.2 s), not at equilibrium.
    nx, until = (48, 0.05) if quick else (64, 0.05)
    ref_sim, _ = strip(nx, "euler")
    ref_wall, ref_ev, _ = run_strip(ref_sim, 2.5e-4, until)  # fine explicit reference
    ref = ref_sim.concentrations[np.argsort(ref_sim.ids), 0].copy()
    records = []
    for integrator, dts in (("euler", (1e-3, 4e-3, 1.6e-2)), ("rkl2", (1e-3, 4e-3, 1.6e-2, 6.4e-2))):
        for dt in dts:
            sim, _ = strip(nx, integrator)
            wall, ev, steps = run_strip(sim, dt, until)
            err = float(np.abs(sim.concentrations[np.argsort(sim.ids), 0] - ref).max())
            records.append(dict(case="phase_field_steps", dim=2, cells=nx, particles=sim.num_particles,
                                integrator=integrator, dt=dt, steps=steps, evaluations=ev,
                                threads=1, wall_seconds=wall,
                                metric=f"max |c - c_ref| at t = {until} (c_ref: Euler at dt 2.5e-4)",
                                error=err, euler_dt=sim.phase_field_stats()["euler_dt"], commit=commit()))
            print(f"steps    {integrator:5s} dt {dt:7.1e}  steps {steps:4d}  evaluations {ev:6d}  "
                  f"wall {wall:6.2f} s  error {err:.2e}", flush=True)
    base = next(r for r in records if r["integrator"] == "euler" and r["dt"] == 1e-3)
    for r in records:
        r["speedup_vs_euler_dt1e-3"] = base["wall_seconds"] / r["wall_seconds"]
        r["evaluation_ratio_vs_euler_dt1e-3"] = base["evaluations"] / r["evaluations"]
    print(f"steps    explicit limit on this set: {records[0]['euler_dt']:.2e} s")
    print("wrote", write_json("phase_field_steps.json", records))
    return records


def case_spinodal(quick):
    # Domains must stay well below the box (1 m) for the coarsening law to show.
    nx, until, kappa = (64, 0.05, 8e-4) if quick else (192, 0.5, 1.1e-4)
    dx = 1.0 / nx  # ℓ = √(2κ/A): 0.040 m = 2.6 Δx (quick), 0.015 m = 2.8 Δx
    pf = mlsrk.PhaseField(kappa=kappa, mobility=MOB, barrier=A, mobility_model="constant")
    sim = mlsrk.Simulation(2, dx, ((0, 0), (1, 1)), periodic=(True, True), gravity=(0, 0),
                           phase_field=pf, threads=2)
    rng = np.random.default_rng(7)

    def noise(x):
        c = 0.5 + 0.05 * (rng.random(len(x)) - 0.5)
        return np.stack([c, 1 - c], 1)

    sim.add(mlsrk.Box((0, 0), (1, 1)), mlsrk.Mixture((WATER, WATER)), kinematic=True, concentration=noise)
    total0 = sim.phase_field_totals()
    k = 2 * np.pi * np.fft.fftfreq(nx, d=dx)
    kk = np.hypot(*np.meshgrid(k, k, indexing="ij"))

    def domain_size():
        ij = np.floor(sim.positions / dx).astype(int)
        grid = np.zeros((nx, nx))
        grid[ij[:, 0], ij[:, 1]] = sim.concentrations[:, 0]
        S = np.abs(np.fft.fft2(grid - grid.mean())) ** 2
        S[0, 0] = 0.0
        return 2 * np.pi * S.sum() / (kk * S).sum()

    times = np.unique(np.concatenate([[0.0], np.geomspace(0.005, until, 24)]))
    rows, t0 = [], time.perf_counter()
    energy_prev = np.inf
    monotone = True
    for t in times:
        while sim.time < t - 1e-12:
            # Coarsening slows down: steps grow with t (RKL2 error at 1e-2 s: ~1e-3)
            sim.step(min(float(np.clip(0.1 * sim.time, 1e-3, 1e-2)), t - sim.time))
        e = sim.phase_field_energy()
        monotone &= e <= energy_prev * (1 + 1e-12)
        energy_prev = e
        rows.append(dict(time=float(t), domain_size=float(domain_size()), energy=float(e)))
        print(f"spinodal t {t:7.4f}  L {rows[-1]['domain_size']:.4f}  E {e:.6e}", flush=True)
    wall = time.perf_counter() - t0
    c = sim.concentrations
    late = [r for r in rows if r["time"] >= 0.2 * until]
    slope = float(np.polyfit(np.log([r["time"] for r in late]), np.log([r["domain_size"] for r in late]), 1)[0])
    rec = dict(case="phase_field_spinodal", dim=2, cells=nx, particles=sim.num_particles, steps=sim.steps,
               threads=2, wall_seconds=wall, metric="late-time exponent of L(t) (LS theory 1/3)",
               exponent=slope, energy_monotone=bool(monotone),
               conservation=float(np.abs(sim.phase_field_totals() - total0).max() / total0.sum()),
               c_min=float(c.min()), c_max=float(c.max()), clipped=sim.phase_field_stats()["clipped"],
               series=rows, commit=commit())
    print(f"spinodal exponent (t ≥ {0.2 * until:g}) {slope:.3f}; energy monotone {monotone}; "
          f"|Δ total|/total {rec['conservation']:.1e}; c in [{rec['c_min']:.2e}, {rec['c_max']:.6f}]; "
          f"wall {wall:.1f} s")
    print("wrote", write_json("phase_field_spinodal.json", [rec]))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 3, figsize=(13, 4))
        t = np.array([r["time"] for r in rows[1:]])
        L = np.array([r["domain_size"] for r in rows[1:]])
        ax[0].loglog(t, L, "o-", label="mlsrk")
        ax[0].loglog(t, L[-1] * (t / t[-1]) ** (1 / 3), "k--", label="t^{1/3}")
        ax[0].set_xlabel("t (s)"); ax[0].set_ylabel("domain size L (m)"); ax[0].legend()
        ax[1].semilogx(t, [r["energy"] for r in rows[1:]], "o-")
        ax[1].set_xlabel("t (s)"); ax[1].set_ylabel("free energy E_h")
        sc = ax[2].scatter(sim.positions[:, 0], sim.positions[:, 1], c=c[:, 0], s=4, cmap="coolwarm")
        ax[2].set_aspect("equal"); ax[2].set_title(f"c at t = {until:g} s"); fig.colorbar(sc, ax=ax[2])
        fig.tight_layout()
        png = os.path.join(OUT, "phase_field_spinodal.png")
        fig.savefig(png, dpi=110)
        print("wrote", png)
    except ImportError:
        print("matplotlib missing: no plot")
    return rec


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases", nargs="*", default=["profile", "jittered", "steps", "spinodal"])
    ap.add_argument("--quick", action="store_true", help="small sizes (a minute)")
    args = ap.parse_args(argv)
    for name in args.cases:
        {"profile": case_profile, "jittered": case_jittered, "steps": case_steps,
         "spinodal": case_spinodal}[name](args.quick)
    return 0


if __name__ == "__main__":
    sys.exit(main())
