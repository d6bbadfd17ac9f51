"""Repose angle of 2D sand against the Drucker–Prager friction angle φ (issue 4).

Five measurements per φ, all on a sticky (rough) floor:
- slide: a layer 0.08 m thick on a slope θ = φ − 10° (periodic along the slope, gravity
  tilted) starts as a plug at 0.6 m/s; its mean velocity falls at g (cos θ μ − sin θ),
  which gives the sliding friction μ of the sheared sand; a repose angle φ needs μ = tan φ.
- repose (static): the steepest triangular heap (half-width 0.2 m) that stands. A heap
  started at angle β is settled for 1 s; it stands when its flanks' mean stays within
  1.5° of β (the fit scatters by about ±1° at dx = 0.005).
  Bisection on β between φ − 6° and φ + 6° to 0.5°.
- slump (dynamic): a heap started at φ + 10° slumps and settles (2 s); its flank angle is
  the angle of a heap at rest after an avalanche. It is lower than the static one: the
  material is rate-independent (no μ(I) rheology), so the flowing layer keeps the speed
  it gained on the steep part and runs out past the static limit; the heap's core stays
  at ≈ φ under a run-out layer (see the plot).
- poured (lifted gate, the classic quasi-static test): a column of sand 0.15 m wide and
  0.25 m tall stands between two frictionless walls on the sticky floor; the walls lift at
  v = 0.02 m/s (v/√(gH) ≈ 0.013) to 0.2 m, so sand leaves under their lower edges at a rate
  set by the gap and builds a heap on both sides, then settles 0.5 s. A hopper (a bin with
  a floor orifice of Box colliders, the grains falling onto the floor) was tried first: the
  falling stream breaks up into single particles, which bounce off the floor and the heap
  and scatter over the domain (dx = 0.01, orifice 3 dx), so there is no pile to fit; the
  lifted gate feeds the heap without a free fall. Besides the angle this case reports the
  heap's packing: rest volume of its particles over the area under its surface profile
  (1 for a heap as dense as the initial lattice). Run with --cases poured; writes
  sand_repose_poured.json/png. Measured with the grain contact (the default since
  2026-12-25, docs/design.md §7; out/sand_repose_poured_contact.json), dx = 0.01:
  18.6° / 25.8° / 35.7° at φ = 20° / 30° / 40°, packing 1.05–1.07, at rest. The notes
  below are from before it. Measured then (flank mean, dx = 0.01 / 0.005): φ = 20°: 17.0° /
  15.9°; 30°: 24.7° / 25.3°; 40°: 40.4° / 35.4°, i.e. 15–20 % below φ except 40° at
  dx = 0.01, and not converged at 40°. It does NOT match φ within ±10 %, so there is no
  test of it. Not a dynamic overshoot: at φ = 30°, dx = 0.01, other columns (0.1 × 0.3 m
  at v = 0.05 and 0.02, 0.2 × 0.15 m at 0.02 and 0.005 m/s) all gave 23–25°, with a
  quasi-static lift (KE ~1e-4 J) as low as a fast one. The heaps end 1.4–1.7 times denser
  than the initial lattice (packing above) while det F stays ≈ 1 and the particle volumes
  even grow: particles that have flowed crowd together without the stress seeing it, so
  the flowing flanks end lower than the material's friction would hold them (a heap
  compacted vertically by 1.7 has tan θ / 1.7). The slump above loses area the same way
  (−19 % by 1.5 s at dx = 0.005).
  Looked into since (2D, φ = 30°, dx = 0.01; measured with temporary diagnostics at c74c3da):
  the compaction is particle pairing where the sand flowed, a zero-energy mode of the nodal MLS gradient
  (a velocity alternating from particle to particle moves neighbors together: for the cubic
  B-spline at a = Δx, u^h(x_i) = ±u/3 while ∇u^h(x_i) = 0, so F does not see it). In a
  collapsing 0.2 × 0.2 m column, particles with full neighborhoods that moved > 3 dx end
  with a configuration volume (V0_i / Σ_j V0_j W_ij) 0.59 of det F_e J_p (= 1.02), those
  that did not 0.98; 31 % of the particles end within 0.5 dx of another (none at 0.1 s);
  the packing grows 0.98 → 1.31 during the flow (0.1–0.3 s) and then stays. Not the floor
  contact (floor layer 0.70), not J_p (det F_e J_p = exp ∫ tr L: the apex branch gives back
  what it stored), hardly the blending (α = 1: packing 1.47; 0.9: 1.35). It does NOT set
  the angle: across variants the column's packing ran from 0.69 to 1.47 with its flanks at
  15–19° (kernel_scale 1.5: packing 1.02, 17°; poured 1.32, 21.3°). Relaxing det F_e J_p to
  the configuration estimate in full neighborhoods, as the fluids' volume correction does,
  removes the compaction and the strength with it: the estimate's noise on disordered
  particles (a few %) exceeds the elastic strain (ρgh/K ~ 0.5 %), and a particle it
  expands returns to the apex, stress-free (flanks 5–10°; compaction-only: the piles
  loosen to packing 0.56–0.69, poured 8.6°). Disordered sand has the right friction: 4 rows
  sliding over a bed of jittered, paired or rotated particles, μ = 0.96–1.01 tan φ; a
  jittered heap at 30° stands. The poured pile forms in a collapse, not quasi-statically
  (KE 0.25 J at t = 4 s, the gap at 0.08 m); its flanks drop from ~32° while that flow
  stops (t = 4–5.5 s), then stay; and a single run at dx = 0.01 scatters by ±3°: advancing
  in 0.5 s instead of 1 s chunks gives 28.9° instead of 24.7° at φ = 30°, 16.8° vs 17.0° at
  20°. Found on the way and fixed (cpp/include/mlsrk/boundaries/wall_ghosts.hpp): the sticky
  floor's images mirrored the shear stress, so the floor gripped only particles within the
  contact distance (layers on rotated lattices slid with 0.84 / 0.34 tan φ, now 0.98); after
  it, poured (1 s / 0.5 s chunks) 18.3° / 20.0° at 20°, 24.5° / 29.2° at 30°, slump (dx =
  0.01, 2 s) 24.0° (23.8° before), poured at dx = 0.005, φ = 20°: 16.8° (15.9° before), the
  aligned slide unchanged (0.963 tan φ). The piles stay 5–20 % below φ, by more than the
  scatter at dx = 0.005; what sets that is not found (the collapse's run-out in a
  rate-independent material is the candidate left).
- quasi-static (the repose angle the tests check; --cases quasi-static): the poured case
  with velocity damping (Simulation(damping=c), c = 20 /s, 3√(g/H)), which takes out the
  kinetic energy the collapsing column would carry past the static limit, so the heap
  builds up quasi-statically as in a slow funnel pour. Writes
  sand_repose_quasistatic.json/png (dx = 0.005, c = 20) and, with --name
  sand_repose_quasistatic_coarse, the damping sweep at dx = 0.01. Measured (flank mean):
  dx = 0.005: 18.9° / 29.1° / 37.6° at φ = 20° / 30° / 40° (−5.3 / −2.9 / −5.9 %);
  dx = 0.01, c = 10 / 20 / 40: 17.0 / 19.8 / 21.4° (φ = 20°), 33.0 / 28.7 / 27.5°
  (30°), 39.4 / 36.0 / 36.3° (40°): within ±15 % at this resolution, where single
  runs scatter by ±2–3° (lattice jittered by 1e-4 m at φ = 30°: 29.3°, 31.4°). The same
  undamped piles end 5–20 % below φ (above): the difference is the run-out of a
  rate-independent material, not its strength. Undamped, re-run at 65de643 / 1aad70a:
  16.8° / 25.7° / 34.2° (dx = 0.005), 18.3° / 24.5° / 37.4° (dx = 0.01); with μ(I)
  (--mu-i 10 0.005: φ_2 = φ + 10°, d = 5 mm) 18.0° / 28.8° / 36.6° at dx = 0.01, within
  the scatter. The packing stays 1.5–1.65 (particles
  pair where sand flowed, ~55 % within dx/2 of another, column paired_fraction).
Flank angles are fitted to the free surface between 20% and 80% of the final peak height.
With the cone matched to Mohr–Coulomb in plane strain (α = sin φ/√2, before this
benchmark's commit) the sliding friction was sin φ, not tan φ (0.500 at φ = 30°), because
the return is non-dilatant; return_mapping.hpp explains the present constant.

Writes benchmarks/out/sand_repose.json and sand_repose.png. Quick version:
tests/materials/test_plasticity.py::test_sand_repose_angle."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

import mlsrk
from mlsrk.validation.repose import flank_angles, lifted_gate_pile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import OUT, commit, write_json  # noqa: E402

G = 9.81


def heap(phi: float, start: float, *, dx: float = 0.01, half_width: float = 0.2,
         until: float = 1.0, threads: int = 1, blending: float = 0.98):
    """Settles a heap of slope `start` (deg) of sand with friction angle `phi` (deg) on a
    sticky floor. Returns (flank angles (deg), simulation)."""
    W = 1.4
    H = 0.9  # tall enough that the ceiling is far from every heap
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (W, H)), walls="sticky",
                           blending=blending, threads=threads)
    sand = mlsrk.Sand(friction_angle=phi)
    xs = np.arange(dx / 2, W, dx)
    ys = np.arange(dx / 2, H, dx)
    X, Y = (a.ravel() for a in np.meshgrid(xs, ys))
    xc = W / 2
    keep = Y < np.tan(np.radians(start)) * (half_width - np.abs(X - xc))
    sim.add_particles(np.c_[X[keep], Y[keep]], dx * dx, sand)
    sim.advance(until)
    return flank_angles(sim.positions, xc, dx), sim


def poured(phi: float, *, dx: float = 0.005, half_width: float = 0.075, height: float = 0.25,
           lift_speed: float = 0.02, lift: float = 0.2, settle: float = 0.5, W: float = 1.2,
           damping: float = 0.0, mu_i=None, threads: int = 1, log=None, solver=None):
    """Lifted-gate pile (mlsrk.validation.repose.lifted_gate_pile). damping: the
    Simulation's velocity damping rate (1/s; > 0 makes the pour quasi-static). mu_i:
    None (rate independent) or (dynamic friction angle φ_2 − φ in degrees, grain diameter
    in m) for μ(I) sand. solver: further mlsrk.Simulation options. Returns (flank angles
    (deg), packing (rest volume / area under the surface profile), simulation)."""
    extra = {} if mu_i is None else dict(dynamic_friction_angle=phi + mu_i[0], grain_diameter=mu_i[1])
    return lifted_gate_pile(phi, dx, damping=damping, half_width=half_width, height=height,
                            lift_speed=lift_speed, lift=lift, settle=settle, width=W,
                            sand=mlsrk.Sand(friction_angle=phi, **extra), threads=threads,
                            log=log, solver=solver)


def slide(phi: float, theta: float, *, dx: float = 0.005, thickness: float = 0.08,
          u0: float = 0.6, threads: int = 1):
    """Sliding friction μ of a sand layer on a slope θ (deg) from the deceleration of its
    mean velocity: du/dt = g (sin θ − μ cos θ). Returns (μ, simulation)."""
    th = np.radians(theta)
    L = 0.2
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (L, 0.5)), periodic=(True, False),
                           gravity=(G * np.sin(th), -G * np.cos(th)), walls="sticky",
                           threads=threads)
    sim.add(mlsrk.Box((0, 0), (L, thickness)), mlsrk.Sand(friction_angle=phi), velocity=(u0, 0))
    ts, us = [], []
    for t in np.arange(0.02, 0.3 + 1e-9, 0.02):
        sim.advance(t)
        ts.append(t)
        us.append(np.average(sim.velocities[:, 0], weights=sim.masses))
    ts, us = np.array(ts), np.array(us)
    # From 0.04 s (the sticky floor's first shock is over) while the plug still slides.
    sel = (ts >= 0.04) & (us > 0.15 * u0)
    decel = -np.polyfit(ts[sel], us[sel], 1)[0]
    return float((decel / G + np.sin(th)) / np.cos(th)), sim


def static_repose(phi: float, *, dx: float = 0.005, width: float = 6.0, tol: float = 0.5,
                  threads: int = 1, log=print):
    """Steepest heap angle (deg) that stands (mean flank within 1.5° of its start after 1 s),
    by bisection on [φ − width, φ + width]. Returns (angle, [(start, flanks, stands)])."""
    lo, hi = phi - width, phi + width
    trials = []

    def stands(beta):
        angles, _ = heap(phi, beta, dx=dx, until=1.0, threads=threads)
        ok = bool(np.mean(angles) >= beta - 1.5)
        trials.append((beta, angles, ok))
        log(f"  φ = {phi:g}°: heap at {beta:.2f}° -> flanks {np.round(angles, 1)}, "
            f"{'stands' if ok else 'fails'}")
        return ok

    if not stands(lo):
        return lo, trials
    if stands(hi):
        return hi, trials
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if stands(mid):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi), trials


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--angles", type=float, nargs="+", default=[20.0, 30.0, 40.0])
    ap.add_argument("--spacing", type=float, default=0.005)
    ap.add_argument("--until", type=float, default=2.0, help="settling time of the slump (s)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--cases", choices=["slide-static-slump", "poured", "quasi-static"],
                    default="slide-static-slump")
    ap.add_argument("--lift-speed", type=float, default=0.02, help="poured: gate speed (m/s)")
    ap.add_argument("--spacings", type=float, nargs="+", default=[0.01, 0.005],
                    help="poured: resolutions")
    ap.add_argument("--dampings", type=float, nargs="+", default=[20.0],
                    help="quasi-static: velocity damping rates (1/s)")
    ap.add_argument("--mu-i", type=float, nargs=2, default=None, metavar=("DPHI", "D"),
                    help="poured/quasi-static: μ(I) sand, φ_2 = φ + DPHI (deg), grain diameter D (m)")
    ap.add_argument("--name", default=None,
                    help="poured/quasi-static: base name of the JSON and PNG in benchmarks/out")
    ap.add_argument("--solver", default="{}",
                    help='poured/quasi-static: mlsrk.Simulation options, as JSON (e.g. \'{"grain_contact": 0}\')')
    args = ap.parse_args(argv)
    if args.cases in ("poured", "quasi-static"):
        return main_poured(args)
    records, finals = [], []
    base = {"dim": 2, "threads": args.threads, "commit": commit()}
    for phi in args.angles:
        t0 = time.perf_counter()
        mu, sim = slide(phi, phi - 10.0, dx=args.spacing, threads=args.threads)
        rec = dict(base, case="sand_slide", particles=sim.num_particles, steps=sim.steps,
                   wall_seconds=time.perf_counter() - t0, friction_angle=phi,
                   slope_angle=phi - 10.0, sliding_friction=mu,
                   sliding_friction_angle=float(np.degrees(np.arctan(mu))),
                   error_metric="sliding_friction_over_tan_phi_minus_1",
                   error=float(mu / np.tan(np.radians(phi)) - 1.0))
        print(rec, flush=True)
        records.append(rec)

        t0 = time.perf_counter()
        angle, trials = static_repose(phi, dx=args.spacing, threads=args.threads)
        rec = dict(base, case="sand_repose_static", particles=None, steps=None,
                   wall_seconds=time.perf_counter() - t0, friction_angle=phi,
                   repose_angle=angle, trials=trials,
                   error_metric="repose_angle_over_friction_angle_minus_1",
                   error=float(angle / phi - 1.0))
        print(rec, flush=True)
        records.append(rec)

        t0 = time.perf_counter()
        angles, sim = heap(phi, phi + 10.0, dx=args.spacing, until=args.until,
                           threads=args.threads)
        rec = dict(base, case="sand_repose_slump", particles=sim.num_particles, steps=sim.steps,
                   wall_seconds=time.perf_counter() - t0, friction_angle=phi,
                   start_angle=phi + 10.0, flank_angles=angles,
                   kinetic_energy=sim.kinetic_energy(),
                   error_metric="repose_angle_over_friction_angle_minus_1",
                   error=float(np.mean(angles) / phi - 1.0))
        print(rec, flush=True)
        records.append(rec)
        finals.append((phi, sim.positions.copy(), np.mean(angles), angle))
    path = write_json("sand_repose.json", records)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(finals) + 1, figsize=(3.6 * (len(finals) + 1), 3.0))
    for ax, (phi, x, slump, static) in zip(axes, finals):
        ax.scatter(x[:, 0], x[:, 1], s=1.0, c="goldenrod", linewidths=0)
        xc = 0.7
        for sgn in (-1, 1):
            xx = np.linspace(0, 0.3, 2)
            ax.plot(xc + sgn * xx, x[:, 1].max() - xx * np.tan(np.radians(phi)), "k--", lw=0.8)
        ax.set_title(f"φ = {phi:.0f}°: slump {slump:.1f}°, static {static:.1f}°", fontsize=8)
        ax.set_aspect("equal")
        ax.set_xlim(0.25, 1.15)
        ax.set_ylim(0, None)
    phis = [f[0] for f in finals]
    ax = axes[-1]
    ax.plot(phis, phis, "k--", label="= φ")
    ax.plot(phis, [np.degrees(np.arctan(r["sliding_friction"])) for r in records
                   if r["case"] == "sand_slide"], "^-", label="sliding friction tan⁻¹ μ")
    ax.plot(phis, [f[3] for f in finals], "s-", label="steepest standing heap")
    ax.plot(phis, [f[2] for f in finals], "o-", label="after a slump from φ + 10°")
    ax.set_xlabel("friction angle φ (°)")
    ax.set_ylabel("angle (°)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    png = os.path.join(OUT, "sand_repose.png")
    fig.savefig(png, dpi=120)
    print(f"wrote {path} and {png}")
    return 0


def paired_fraction(x, dx):
    """Fraction of particles whose nearest neighbor is closer than dx / 2."""
    near = np.full(len(x), np.inf)
    for k in range(0, len(x), 512):
        d = np.linalg.norm(x[k:k + 512, None, :] - x[None, :, :], axis=-1)
        d[np.arange(d.shape[0]), np.arange(k, k + d.shape[0])] = np.inf
        near[k:k + 512] = d.min(axis=1)
    return float(np.mean(near < 0.5 * dx))


def main_poured(args) -> int:
    records, finals = [], {}
    base = {"dim": 2, "threads": args.threads, "commit": commit()}
    quasi = args.cases == "quasi-static"
    runs = [(dx, phi, c) for dx in args.spacings for phi in args.angles
            for c in (args.dampings if quasi else [0.0])]
    for dx, phi, c in runs:
        t0 = time.perf_counter()
        angles, packing, sim = poured(phi, dx=dx, lift_speed=args.lift_speed, damping=c,
                                      mu_i=args.mu_i, threads=args.threads, log=print,
                                      solver=json.loads(args.solver))
        rec = dict(base, case="sand_repose_quasistatic" if quasi else "sand_repose_poured",
                   particles=sim.num_particles,
                   steps=sim.steps, wall_seconds=time.perf_counter() - t0, spacing=dx,
                   friction_angle=phi, lift_speed=args.lift_speed, damping=c, mu_i=args.mu_i,
                   solver=json.loads(args.solver),
                   flank_angles=angles, repose_angle=float(np.mean(angles)), packing=packing,
                   paired_fraction=paired_fraction(sim.positions, dx),
                   heap_height=float(sim.positions[:, 1].max()),
                   kinetic_energy=sim.kinetic_energy(),
                   error_metric="repose_angle_over_friction_angle_minus_1",
                   error=float(np.mean(angles) / phi - 1.0))
        print(rec, flush=True)
        records.append(rec)
        finals[(dx, phi, c)] = (sim.positions.copy(), float(np.mean(angles)), packing)
    name = args.name or ("sand_repose_quasistatic" if quasi else "sand_repose_poured")
    path = write_json(name + ".json", records)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    phis = args.angles
    rows = sorted({(dx, c) for dx, _, c in runs})
    fig, axes = plt.subplots(len(rows) + 1, len(phis), squeeze=False,
                             figsize=(3.6 * len(phis), 2.2 * (len(rows) + 1)))
    for i, (dx, c) in enumerate(rows):
        for j, phi in enumerate(phis):
            ax = axes[i, j]
            x, ang, pk = finals[(dx, phi, c)]
            ax.scatter(x[:, 0], x[:, 1], s=0.5 if dx < 0.01 else 2.0, c="goldenrod", linewidths=0)
            xx = np.linspace(0, 0.45, 2)
            for sgn in (-1, 1):
                ax.plot(0.6 + sgn * xx, x[:, 1].max() - xx * np.tan(np.radians(phi)), "k--", lw=0.8)
            damp = f", c = {c:g}/s" if quasi else ""
            ax.set_title(f"φ = {phi:.0f}°, dx = {dx:g}{damp}: {ang:.1f}°, packing {pk:.2f}",
                         fontsize=8)
            ax.set_aspect("equal")
            ax.set_xlim(0.1, 1.1)
            ax.set_ylim(0, 0.22)
    gs = axes[-1, 0].get_gridspec()
    for ax in axes[-1]:
        ax.remove()
    ax = fig.add_subplot(gs[-1, :])
    ax.plot(phis, phis, "k--", label="= φ")
    ax.fill_between(phis, [0.9 * p for p in phis], [1.1 * p for p in phis], color="0.9",
                    label="φ ± 10 %")
    for dx, c in rows:
        label = f"lifted-gate pile, dx = {dx:g}" + (f", damping {c:g}/s" if quasi else "")
        ax.plot(phis, [finals[(dx, p, c)][1] for p in phis], "o-", label=label)
    ax.set_xlabel("friction angle φ (°)")
    ax.set_ylabel("repose angle (°)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    png = os.path.join(OUT, name + ".png")
    fig.savefig(png, dpi=110)
    print(f"wrote {path} and {png}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
