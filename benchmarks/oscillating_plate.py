"""Oscillating cantilever plate (Gray et al. 2001 setup) against thin-plate theory (0.2541 s),
the SPH codes (0.284 s) and a plane-strain FE modal analysis (0.2550 s): period error
against wall time over 3, 5, 7, 9 particles through the thickness at V_f = 0.05 (3, 5, 7 at 0.01),
without blending, and kernel scale, blending, ε, cfl at 5; and the lowest eigen-period of
mlsrk's linearized operator for 3..11 (the spatial discretization alone). Writes benchmarks/out/oscillating_plate.json
and oscillating_plate.png.

    python benchmarks/oscillating_plate.py            # ~11 min on one thread
    python benchmarks/oscillating_plate.py --quick    # 3 and 5 through the thickness
    python benchmarks/oscillating_plate.py --fe       # also recompute the FE period (~30 s)
"""

from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

from _common import OUT, write_json  # noqa: E402
from _git import revision  # noqa: E402
from mlsrk.validation import oscillating_plate  # noqa: E402
from mlsrk.validation.oscillating_plate import FE_PERIOD, plate_fe_period, thin_plate_period  # noqa: E402


def runs(quick: bool):
    cells = [3, 5] if quick else [3, 5, 7, 9]
    out = [("resolution, V_f=0.05", f"n={n}", n, {"v_f": 0.05}) for n in cells]
    out += [("resolution, V_f=0.01", f"n={n}", n, {"v_f": 0.01}) for n in cells[:3]]
    out += [("resolution, alpha_b=1", f"n={n}", n, {"blending": 1.0}) for n in cells]
    out.append(("blending", "alpha_b=0.98", 5, {"blending": 0.98}))
    out.append(("kernel scale", "a/dx=1.5", 5, {"kernel_scale": 1.5}))
    out.append(("regularization", "eps=0", 5, {"regularization": 0.0}))
    out.append(("cfl", "cfl=0.2", 5, {"cfl": 0.2}))
    return out


def discrete_period(n: int, **sim_options) -> float:
    """Lowest eigen-period of mlsrk's own linearized operator for the plate at rest: the
    stiffness K column by column from the internal forces after a step of 1e-7 s with a unit
    velocity on one degree of freedom (F = I + Δt L), the lumped (floored) mass of the
    solver, eig(M^-½ K M^-½). Separates the spatial discretization's period from time
    stepping, blending and amplitude. 2·(particles) simulations: ~20 s at n = 11."""
    from mlsrk import Box, NeoHookean, Simulation, sample
    L, H = 0.2, 0.02
    dx = H / n
    xp, Vp = sample(Box((0, -H / 2), (L, H / 2)), dx, origin=(0, -H / 2))
    xc, Vc = sample(Box((-4 * dx, -H / 2), (0, H / 2)), dx, origin=(0, -H / 2))
    keep = xc[:, 0] < 0
    mat = NeoHookean(density=1000.0, youngs_modulus=2e6, poisson_ratio=0.3975)
    m = len(xp)
    K = np.zeros((2 * m, 2 * m))
    dt = 1e-7
    for d in range(2 * m):
        u = np.zeros((m, 2))
        u.flat[d] = 1.0
        sim = Simulation(dim=2, spacing=dx, gravity=(0, 0), walls=None, blending=1.0,
                         reorder_interval=0, threads=1, **sim_options)
        sim.add_particles(xp, Vp, mat, velocity=u)
        sim.add_particles(xc[keep], Vc[keep], mat, kinematic=True)
        sim.step(dt)
        K[:, d] = -sim.internal_forces()[:m].ravel() / dt
        if d == 0:
            mass = np.repeat(np.maximum(np.array(sim._solver.lumped_mass)[:m],
                                        sim.params.mass_floor * sim.masses[:m]), 2)
    s = 1.0 / np.sqrt(mass)
    lam = np.linalg.eigvalsh(s[:, None] * (0.5 * (K + K.T)) * s[None, :])[0]
    return 2.0 * np.pi / np.sqrt(lam)


def extrapolate(ns, Ts):
    """Observed order p and limit T_inf from the last three (n, T): T = T_inf + C n^-p."""
    (h1, T1), (h2, T2), (h3, T3) = [(1.0 / n, T) for n, T in zip(ns[-3:], Ts[-3:])]
    target = (T1 - T2) / (T2 - T3)
    lo, hi = 0.05, 8.0
    for _ in range(200):  # (h1^p − h2^p)/(h2^p − h3^p) grows with p
        p = 0.5 * (lo + hi)
        if (h1 ** p - h2 ** p) / (h2 ** p - h3 ** p) < target:
            lo = p
        else:
            hi = p
    C = (T2 - T3) / (h2 ** p - h3 ** p)
    return p, T3 - C * h3 ** p


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--fe", action="store_true", help="recompute the FE reference period")
    ap.add_argument("--no-eigen", action="store_true", help="skip the discrete eigen-analysis")
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args(argv)
    rev = revision()
    T_thin = thin_plate_period()
    print(f"references: thin-plate theory {T_thin:.4f} s, SPH (CTVF) 0.284 s, plane-strain FE {FE_PERIOD:.4f} s")
    fe = {}
    if args.fe:
        for nx, ny in [(20, 2), (40, 4), (60, 6)]:
            fe[f"{nx}x{ny}"] = plate_fe_period(nx, ny)
            print(f"  FE {nx}x{ny} Q2 elements: T = {fe[f'{nx}x{ny}']:.5f} s", flush=True)
        fe["plane stress 40x4"] = plate_fe_period(40, 4, plane="stress")
        print(f"  FE plane stress 40x4: T = {fe['plane stress 40x4']:.5f} s")
    print(f"{'series':<22} {'setting':<13} {'n':>2} {'particles':>9} {'steps':>6} {'wall s':>7} "
          f"{'T (s)':>7} {'vs thin':>8} {'vs SPH':>8} {'vs FE':>8} {'periods':>7} {'E1/E0':>6} {'peak1':>7} {'peak_last':>9}")
    records = []
    for series, label, n, opts in runs(args.quick):
        r = oscillating_plate(n, threads=args.threads, **opts)
        r.update(code="mlsrk", method="MLSRK", commit=rev, series=series, label=label, fe_check=fe)
        records.append(r)
        pk = r["peak_amplitudes"]
        print(f"{series:<22} {label:<13} {n:>2} {r['particles']:>9} {r['steps']:>6} {r['wall_seconds']:>7.1f} "
              f"{r['period']:>7.4f} {(r['period'] - T_thin) / T_thin:>+8.2%} {r['error_vs_sph']:>+8.2%} "
              f"{r['error_vs_fe']:>+8.2%} {r['periods_measured']:>7.2f} {r['energy_ratio']:>6.3f} "
              f"{pk[0]:>7.4f} {pk[-1]:>9.4f}", flush=True)
    eigen = {}
    if not args.no_eigen:
        ns = [3, 5] if args.quick else [3, 5, 7, 9, 11]
        for n in ns:
            eigen[n] = discrete_period(n)
        line = ", ".join(f"n={n}: {T:.4f}" for n, T in eigen.items())
        print(f"lowest eigen-period of mlsrk's linearized operator (s): {line}")
        if len(ns) >= 3:
            p, T_inf = extrapolate(ns, [eigen[n] for n in ns])
            print(f"  observed order p = {p:.2f} (n = {ns[-3]}, {ns[-2]}, {ns[-1]}); extrapolated T = {T_inf:.4f} s "
                  f"({(T_inf - T_thin) / T_thin:+.2%} vs thin plate, {(T_inf - FE_PERIOD) / FE_PERIOD:+.2%} vs FE, "
                  f"{(T_inf - 0.284) / 0.284:+.2%} vs SPH)")
            eigen["observed_order"], eigen["extrapolated"] = p, T_inf
    for r in records:
        r["discrete_eigen_periods"] = {str(k): v for k, v in eigen.items()}
    path = write_json("oscillating_plate.json", records)
    res = [r for r in records if r["series"] == "resolution, V_f=0.05"]

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker  # noqa: F401
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.8))
    for series in dict.fromkeys(r["series"] for r in records):
        rs = [r for r in records if r["series"] == series]
        style = "o-" if series.startswith("resolution") else "s"
        ax1.loglog([r["wall_seconds"] for r in rs], [r["error"] for r in rs], style, label=series)
        for r in rs:
            ax1.annotate(r["label"], (r["wall_seconds"], r["error"]), fontsize=6, xytext=(3, 3),
                         textcoords="offset points")
    ax1.axhline(abs(FE_PERIOD - T_thin) / T_thin, color="gray", ls=":", label="plane-strain FE vs thin plate")
    ax1.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax1.set_xlabel("wall time (s, 1 thread)")
    ax1.set_ylabel("|T − T_thin| / T_thin")
    ax1.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=7)
    for r in res:
        ax2.plot(r["t"], r["tip_y"], lw=1, label=f"n={r['cells_through_thickness']}, T={r['period']:.4f} s")
    t = np.linspace(0, res[0]["t"][-1] if res else 0.65, 400)
    amp = res[-1]["peak_amplitudes"][0] if res else 0.1
    ax2.plot(t, amp * np.sin(2 * np.pi * t / T_thin), "k--", lw=0.8, label=f"thin plate, T={T_thin:.4f} s")
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("tip y displacement (m), V_f = 0.05")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=7)
    fig.suptitle(f"Oscillating plate L=0.2, H=0.02 (commit {rev}); defaults a=Δx, α_b=0.995, cfl=0.4", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "oscillating_plate.png"), dpi=110)
    print("wrote", path)


if __name__ == "__main__":
    main()
