"""Large deformation without artificial fracture (issue 12 item 6, the talk's second limit).

Cases (Neo-Hookean rubber, E = 1e5 Pa, ν = 0.3, ρ = 1000 kg/m³, no gravity, no walls):
  strip  2D strip L × H = 0.1 × 0.02 m, clamped at both ends by kinematic particles of the
         same material (3 rows each), the right clamp pulled at v = 0.2 m/s until the
         strip is 3× its length. Measured at global stretch 1.5, 2, 2.5, 3: particles whose
         current neighbourhood (support 2a) holds fewer than d + 1 others ("lonely"),
         connected pieces of the neighbour graph, the largest gap between consecutive
         cross-sections over their mean (1: smooth; a crack opens one), and in the middle
         third of the strip the
         local stretch λ (slope of x against the reference X), the lateral stretch, and
         the stress σ_xx (mean, and its spread std/mean as the smoothness measure)
         against uniaxial plane-strain Neo-Hookean tension at that λ.
  bar    3D bar L × b × b = 0.1 × 0.02 × 0.02 m clamped at x = 0, the other end's clamp
         turned about the bar's axis by one full turn (θ(t) = 2π smoothstep(t/T)). The
         torque in the middle half, T = Σ V (y σ_xz − z σ_xy)/ℓ, against Saint-Venant
         T = G J θ/L (J = 0.1406 b⁴) at small twist, the same from the forces on the
         turning clamp (Σ (y f_z − z f_y) of its particles: every internal force, the
         hourglass control's too), and lonely particles / pieces / gap / bond stretch up
         to the full turn.

Both run once per formulation ("updated": the default current-configuration scheme;
"updated-wide": the same with kernel_scale 2, a proxy for a larger or variable kernel
radius; "lagrangian": sim.add(..., formulation="lagrangian"), docs/design.md §12).

Writes benchmarks/out/large_deformation.json, large_deformation.png (stress against stretch,
torque against twist) and large_deformation_shapes.png (the strip at 3× and the bar at a full
turn, coloured by stress).

    python benchmarks/large_deformation.py [--quick] [--formulations updated,lagrangian]
        [--cases strip,bar] [--hourglass α] [--out NAME]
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

E, NU, RHO = 1e5, 0.3, 1000.0
MU = E / (2 * (1 + NU))
LAM = E * NU / ((1 + NU) * (1 - 2 * NU))
TORSION_BETA = 0.1406  # J = β b⁴ for a square section (Timoshenko & Goodier, Theory of Elasticity §109)


# ---- analytic references ------------------------------------------------------------------
def uniaxial_plane_strain(stretch: float) -> tuple[float, float]:
    """Lateral stretch λ2 and Cauchy σ_xx of the 2D (plane-strain) Neo-Hookean model
    σ = (1/J)[μ(F Fᵀ − I) + λ log J I] in uniaxial tension F = diag(λ, λ2), σ_yy = 0:
    μ(λ2² − 1) + λ log(λ λ2) = 0, solved by Newton; σ_xx = μ(λ² − λ2²)/J."""
    l2 = 1.0
    for _ in range(50):
        r = MU * (l2 * l2 - 1.0) + LAM * np.log(stretch * l2)
        l2 -= r / (2 * MU * l2 + LAM / l2)
    return l2, MU * (stretch ** 2 - l2 ** 2) / (stretch * l2)


def torsion_torque(theta: float, b: float, length: float) -> float:
    """Saint-Venant torque of a square bar of side b twisted by θ over `length`: G J θ/L."""
    return MU * TORSION_BETA * b ** 4 * theta / length


# ---- what fractures ---------------------------------------------------------------------
def neighbour_graph(x: np.ndarray, support: float):
    """Neighbour counts (others within `support`) and the number of connected pieces of
    that graph (brute force in blocks; these scenes have a few thousand particles)."""
    n = len(x)
    count = np.zeros(n, dtype=int)
    parent = np.arange(n)

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for lo in range(0, n, 512):
        d2 = ((x[lo:lo + 512, None, :] - x[None, :, :]) ** 2).sum(-1)
        close = d2 < support * support
        count[lo:lo + 512] = close.sum(1) - 1
        for a, b in zip(*np.nonzero(close)):
            ra, rb = find(lo + a), find(b)
            if ra != rb:
                parent[ra] = rb
    pieces = len({find(i) for i in range(n)})
    return count, pieces


def column_gaps(X: np.ndarray, x: np.ndarray, in_body: np.ndarray, dx: float) -> float:
    """The largest gap between consecutive cross-sections of the body along its axis (mean
    current x of each reference column X_x = const) over their mean gap: 1 for a smooth
    stretch, well above 1 where a crack opened across the body."""
    col = np.rint(X[in_body, 0] / dx - 0.5).astype(int)
    cols = np.unique(col)
    mean_x = np.array([x[in_body][col == c, 0].mean() for c in cols])
    gaps = np.diff(mean_x)
    return float(gaps.max() / gaps.mean())


def reference_bonds(X: np.ndarray, support: float) -> np.ndarray:
    """Pairs (i < j) within `support` of each other in the reference configuration X."""
    pairs = []
    for lo in range(0, len(X), 512):
        d2 = ((X[lo:lo + 512, None, :] - X[None, :, :]) ** 2).sum(-1)
        a, b = np.nonzero(d2 < support * support)
        keep = lo + a < b
        pairs.append(np.stack([lo + a[keep], b[keep]], 1))
    return np.concatenate(pairs)


def bond_stretch(bonds: np.ndarray, X: np.ndarray, x: np.ndarray, F: np.ndarray) -> float:
    """The largest |x_j − x_i| / |½(F_i + F_j)(X_j − X_i)| over the reference bonds: ~1 while
    the particles follow the deformation gradient they carry, ≫ 1 across an opened crack."""
    i, j = bonds[:, 0], bonds[:, 1]
    pred = np.einsum("nab,nb->na", 0.5 * (F[i] + F[j]), X[j] - X[i])
    return float((np.linalg.norm(x[j] - x[i], axis=1) / np.linalg.norm(pred, axis=1)).max())


def roughness(bonds: np.ndarray, value: np.ndarray) -> float:
    """Bond-to-bond roughness of a stress component over the reference bonds:
    rms(s_j − s_i) / rms(s). A smooth field changes by its gradient over a spacing (a few
    %); a noisy or cracked one by as much as its size (~1)."""
    i, j = bonds[:, 0], bonds[:, 1]
    return float(np.sqrt(np.mean((value[j] - value[i]) ** 2) / np.mean(value ** 2)))


def _by_id(sim, values):
    """A per-particle array of the storage order, indexed by particle id."""
    out = np.empty_like(values)
    out[sim.ids] = values
    return out


def _simulation(formulation: str, dim: int, dx: float, **options):
    """"updated-wide" is the updated scheme with kernel_scale 2: a proxy for a kernel radius
    that grows with the stretch (twice the support everywhere, 2^d times the neighbours).
    options: further solver parameters (hourglass, ...)."""
    wide = {"kernel_scale": 2.0} if formulation == "updated-wide" else {}
    return mlsrk.Simulation(dim=dim, spacing=dx, gravity=(0.0,) * dim, threads=1, **wide, **options)


def _add(sim, shape, velocity, kinematic, formulation):
    extra = {"formulation": formulation} if formulation == "lagrangian" else {}
    return sim.add(shape, RUBBER, velocity=velocity, kinematic=kinematic, **extra)


RUBBER = mlsrk.NeoHookean(density=RHO, youngs_modulus=E, poisson_ratio=NU)


# ---- the strip ----------------------------------------------------------------------------
def strip(formulation: str, dx: float, speed: float = 0.2, length: float = 0.1,
          height: float = 0.02, stretches=(1.1, 1.2, 1.3, 1.4, 1.5, 2.0, 2.5, 3.0), **options) -> dict:
    sim = _simulation(formulation, 2, dx, **options)
    body = _add(sim, mlsrk.Box((0, 0), (length, height)), None, False, formulation)
    _add(sim, mlsrk.Box((-3 * dx, 0), (0, height)), None, True, formulation)
    puller = _add(sim, mlsrk.Box((length, 0), (length + 3 * dx, height)), (speed, 0.0), True, formulation)
    X = np.empty((sim.num_particles, 2))
    X[sim.ids] = sim.positions
    in_body = np.zeros(sim.num_particles, bool)
    in_body[body.ids] = True
    is_puller = np.zeros(sim.num_particles, bool)
    is_puller[puller.ids] = True
    middle = in_body & (X[:, 0] > length / 3) & (X[:, 0] < 2 * length / 3)
    support = 2.0 * sim.params.kernel_scale * dx
    bonds = reference_bonds(X, support)
    body_bonds = bonds[in_body[bonds[:, 0]] & in_body[bonds[:, 1]]]
    rows, t0, wall0 = [], 0.0, time.perf_counter()
    failure, shape = None, None
    for s in stretches:
        until = (s - 1.0) * length / speed
        try:
            sim.advance(until)
        except mlsrk.DivergenceError as err:
            failure = f"stretch {s}: {str(err).splitlines()[0][:160]}"
            break
        x = np.empty_like(X)
        x[sim.ids] = sim.positions
        sig = np.empty((sim.num_particles, 2, 2))
        sig[sim.ids] = sim.stress
        F = _by_id(sim, np.array(sim.F))
        # the clamp's pull: minus the internal force on its particles (the body's on it)
        pull = -float(_by_id(sim, sim.internal_forces())[is_puller, 0].sum())
        count, pieces = neighbour_graph(x, support)
        # local stretch: least-squares slope of x(X) over the middle third; lateral: of y(Y)
        lam = np.polyfit(X[middle, 0], x[middle, 0], 1)[0]
        lam2 = np.polyfit(X[middle, 1], x[middle, 1], 1)[0]
        l2_ref, s_ref = uniaxial_plane_strain(lam)
        sxx = sig[middle][:, 0, 0]  # the stress view is column-major: [0, 0] is σ_xx either way
        pull_ref = l2_ref * s_ref * height  # P_xx H, P_xx = J σ_xx / λ = λ2 σ_xx
        shape = {"x": x[in_body], "value": sig[in_body][:, 0, 0], "stretch": s}
        rows.append({"stretch": s, "lonely": int((count[in_body] < 3).sum()), "pieces": pieces,
                     "gap": column_gaps(X, x, in_body, dx),
                     "bond": bond_stretch(bonds, X, x, F),
                     "rough": roughness(body_bonds, sig[:, 0, 0]),
                     "pull": pull, "pull_ref": float(pull_ref), "pull_err": float(pull / pull_ref - 1.0),
                     "local_stretch": float(lam), "lateral_stretch": float(lam2),
                     "lateral_ref": float(l2_ref), "sxx_mean": float(sxx.mean()),
                     "sxx_ref": float(s_ref), "sxx_err": float(sxx.mean() / s_ref - 1.0),
                     "sxx_spread": float(sxx.std() / abs(sxx.mean()))})
        t0 = until
    return {"case": "strip", "dim": 2, "formulation": formulation, "particles": sim.num_particles,
            "steps": sim.steps, "threads": 1, "wall_seconds": time.perf_counter() - wall0,
            "spacing": dx, "reached": rows[-1]["stretch"] if rows else 1.0, "failure": failure,
            "metric": "sxx_err at the last stretch", "value": rows[-1]["sxx_err"] if rows else None,
            "rows": rows, "commit": commit(), "_shape": shape}


# ---- the bar -------------------------------------------------------------------------------
def bar(formulation: str, dx: float, turn_time: float = 0.5, length: float = 0.1,
        side: float = 0.02, samples: int = 16, **options) -> dict:
    sim = _simulation(formulation, 3, dx, **options)
    body = _add(sim, mlsrk.Box((0, 0, 0), (length, side, side)), None, False, formulation)
    _add(sim, mlsrk.Box((-3 * dx, 0, 0), (0, side, side)), None, True, formulation)
    driver = _add(sim, mlsrk.Box((length, 0, 0), (length + 3 * dx, side, side)), None, True,
                  formulation)
    n = sim.num_particles
    X = np.empty((n, 3))
    X[sim.ids] = sim.positions
    is_driver = np.zeros(n, bool)
    is_driver[driver.ids] = True
    in_body = np.zeros(n, bool)
    in_body[body.ids] = True
    slab = in_body & (X[:, 0] > length / 4) & (X[:, 0] < 3 * length / 4)
    centre = np.array([0.5 * side, 0.5 * side])
    support = 2.0 * sim.params.kernel_scale * dx
    bonds = reference_bonds(X, support)
    body_bonds = bonds[in_body[bonds[:, 0]] & in_body[bonds[:, 1]]]
    shape = None

    def twist(t):  # θ(t) = 2π smoothstep(t/T): starts and ends at rest
        s = min(t / turn_time, 1.0)
        return 2 * np.pi * s * s * (3 - 2 * s)

    def rotated(ids, theta):
        p = X[ids].copy()
        y, z = p[:, 1] - centre[0], p[:, 2] - centre[1]
        c, s = np.cos(theta), np.sin(theta)
        p[:, 1], p[:, 2] = centre[0] + c * y - s * z, centre[1] + s * y + c * z
        return p

    checkpoints = list(np.linspace(turn_time / samples, turn_time, samples))
    rows, wall0, failure = [], time.perf_counter(), None
    while checkpoints:
        dt = min(0.9 * sim.stable_dt(), checkpoints[0] - sim.time)  # the driver speeds up u_max
        rows_d = np.flatnonzero(is_driver[sim.ids])
        ids_d = sim.ids[rows_d]
        # the driver's velocity is the secant to its next rotated position
        sim.velocities[rows_d] = (rotated(ids_d, twist(sim.time + dt)) - sim.positions[rows_d]) / dt
        try:
            sim.step(dt)
        except mlsrk.DivergenceError as err:
            failure = f"twist {twist(sim.time):.2f} rad: {str(err).splitlines()[0][:160]}"
            break
        if sim.time < checkpoints[0] - 1e-12:
            continue
        checkpoints.pop(0)
        x = np.empty_like(X)
        x[sim.ids] = sim.positions
        sig = np.empty((n, 3, 3))
        sig[sim.ids] = sim.stress
        V = np.empty(n)
        V[sim.ids] = sim.volumes
        count, pieces = neighbour_graph(x, support)
        y, z = x[slab, 1] - centre[0], x[slab, 2] - centre[1]
        ell = x[slab, 0].max() - x[slab, 0].min() + dx
        torque = float((V[slab] * (y * sig[slab][:, 0, 2] - z * sig[slab][:, 0, 1])).sum() / ell)
        # the turning clamp's torque about the axis: minus the internal forces on it
        f = _by_id(sim, sim.internal_forces())[is_driver]
        yd, zd = x[is_driver, 1] - centre[0], x[is_driver, 2] - centre[1]
        clamp_torque = -float((yd * f[:, 2] - zd * f[:, 1]).sum())
        F = _by_id(sim, np.array(sim.F))
        theta = twist(sim.time)
        # σ_xθ on the deformed bar, for the picture
        r_all = x[in_body, 1:] - centre
        rr = np.maximum(np.linalg.norm(r_all, axis=1), 1e-12)
        tau = (r_all[:, 0] * sig[in_body][:, 0, 2] - r_all[:, 1] * sig[in_body][:, 0, 1]) / rr
        shape = {"x": x[in_body], "value": tau, "twist": float(theta)}
        tau_all = np.zeros(n)
        tau_all[in_body] = tau
        rows.append({"twist": float(theta), "torque": torque,
                     "torque_ref": torsion_torque(theta, side, length),
                     "clamp_torque": clamp_torque,
                     "lonely": int((count[in_body] < 4).sum()), "pieces": pieces,
                     "gap": column_gaps(X, x, in_body, dx), "bond": bond_stretch(bonds, X, x, F),
                     "rough": roughness(body_bonds, tau_all),
                     "min_J": float(np.linalg.det(sim.F[np.flatnonzero(in_body[sim.ids])]).min())})
    small = [r for r in rows if r["twist"] <= 0.5]
    ratio = float(np.mean([r["torque"] / r["torque_ref"] for r in small])) if small else None
    clamp = float(np.mean([r["clamp_torque"] / r["torque_ref"] for r in small])) if small else None
    return {"case": "bar", "dim": 3, "formulation": formulation, "particles": n,
            "steps": sim.steps, "threads": 1, "wall_seconds": time.perf_counter() - wall0,
            "spacing": dx, "reached": rows[-1]["twist"] if rows else 0.0, "failure": failure,
            "metric": "torque / (G J θ / L) at twist ≤ 0.5 rad", "value": ratio,
            "clamp_value": clamp, "rows": rows, "commit": commit(), "_shape": shape}


def print_strip(r):
    print(f"\nstrip 2D, {r['formulation']}: {r['particles']} particles, {r['steps']} steps, "
          f"{r['wall_seconds']:.1f} s wall" + (f"; FAILED at {r['failure']}" if r["failure"] else ""))
    print("  stretch  lonely  pieces    gap    bond  rough  local λ  lateral (ref)    σ_xx Pa (ref)        err    spread"
          "  pull N/m (ref)      err")
    for w in r["rows"]:
        print(f"  {w['stretch']:7.2f}  {w['lonely']:6d}  {w['pieces']:6d}  {w['gap']:5.2f}  {w['bond']:6.2f}  "
              f"{w['rough']:5.3f}  "
              f"{w['local_stretch']:7.3f}  "
              f"{w['lateral_stretch']:.3f} ({w['lateral_ref']:.3f})  {w['sxx_mean']:9.0f} "
              f"({w['sxx_ref']:9.0f})  {w['sxx_err']:+.3f}  {w['sxx_spread']:.3f}"
              f"  {w['pull']:7.0f} ({w['pull_ref']:6.0f})  {w['pull_err']:+.3f}")


def print_bar(r):
    print(f"\nbar 3D, {r['formulation']}: {r['particles']} particles, {r['steps']} steps, "
          f"{r['wall_seconds']:.1f} s wall" + (f"; FAILED at {r['failure']}" if r["failure"] else ""))
    print("  twist rad  torque N·m  (G J θ/L)  ratio  clamp ratio  lonely  pieces    gap    bond  rough  min det F")
    for w in r["rows"]:
        print(f"  {w['twist']:9.3f}  {w['torque']:10.4g}  {w['torque_ref']:9.4g}  "
              f"{w['torque'] / w['torque_ref']:5.3f}  {w['clamp_torque'] / w['torque_ref']:11.3f}  "
              f"{w['lonely']:6d}  {w['pieces']:6d}  "
              f"{w['gap']:5.2f}  {w['bond']:6.2f}  {w['rough']:5.3f}  {w['min_J']:.3f}")
    if r["value"] is not None:
        print(f"  small-twist torque ratio (θ ≤ 0.5 rad): {r['value']:.3f} from the stress, "
              f"{r['clamp_value']:.3f} from the clamp's forces")


def plot(records, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    lam = np.linspace(1.0, 3.0, 50)
    ax1.plot(lam, [uniaxial_plane_strain(v)[1] for v in lam], "k-", label="analytic (plane strain)")
    for r in records:
        if r["case"] == "strip" and r["rows"]:
            ax1.plot([w["local_stretch"] for w in r["rows"]], [w["sxx_mean"] for w in r["rows"]],
                     "o--", label=f"{r['formulation']} (reached {r['reached']}×)")
        if r["case"] == "bar" and r["rows"]:
            ax2.plot([w["twist"] for w in r["rows"]], [w["torque"] for w in r["rows"]], "o--",
                     label=f"{r['formulation']}")
    th = np.linspace(0, 2 * np.pi, 20)
    ax2.plot(th, [torsion_torque(t, 0.02, 0.1) for t in th], "k-", label="G J θ / L (small twist)")
    ax1.set(xlabel="local stretch λ", ylabel="σ_xx (Pa)", title="strip stretched to 3×")
    ax2.set(xlabel="twist θ (rad)", ylabel="torque (N·m)", title="bar twisted one turn")
    ax1.legend(fontsize=8)
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_shapes(records, path):
    """The strip at its last stretch (σ_xx) and the bar at its last twist (σ_xθ) for each
    formulation, as particles coloured by stress."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    shown = [r for r in records if r.get("_shape") is not None]
    if not shown:
        return
    strips = [r for r in shown if r["case"] == "strip"]
    bars = [r for r in shown if r["case"] == "bar"]
    rows = max(len(strips), len(bars))
    fig = plt.figure(figsize=(13, 3.0 * rows))
    grid = fig.add_gridspec(rows, 2, width_ratios=(1.6, 1.0))
    for k, r in enumerate(strips):
        sh = r["_shape"]
        x, v = sh["x"], sh["value"] / 1e3
        ax = fig.add_subplot(grid[k, 0])
        pts = ax.scatter(x[:, 0], x[:, 1], c=v, s=5, cmap="viridis")
        ax.set_aspect("equal")
        ax.set_title(f"strip, {r['formulation']}: stretch {sh['stretch']}×"
                     + (f" (then diverged)" if r["failure"] else ""), fontsize=9)
        fig.colorbar(pts, ax=ax, label="σ_xx (kPa)", orientation="horizontal", shrink=0.6, pad=0.25)
    for k, r in enumerate(bars):
        sh = r["_shape"]
        x, v = sh["x"], sh["value"] / 1e3
        ax = fig.add_subplot(grid[k, 1], projection="3d")
        pts = ax.scatter(x[:, 0], x[:, 1], x[:, 2], c=v, s=4, cmap="coolwarm")
        ax.set_box_aspect((5, 1, 1))
        ax.set_title(f"bar, {r['formulation']}: twist {sh['twist']:.2f} rad"
                     + (f" (then diverged)" if r["failure"] else ""), fontsize=9)
        fig.colorbar(pts, ax=ax, label="σ_xθ (kPa)", shrink=0.6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="coarser particles")
    ap.add_argument("--formulations", default="updated,lagrangian")
    ap.add_argument("--cases", default="strip,bar")
    ap.add_argument("--out", default="large_deformation")
    ap.add_argument("--hourglass", type=float, default=None,
                    help="solver parameter hourglass (α) for every run (default: the solver's)")
    args = ap.parse_args(argv)
    options = {} if args.hourglass is None else {"hourglass": args.hourglass}
    forms = args.formulations.split(",")
    cases = args.cases.split(",")
    records = []
    for f in forms:
        if "strip" in cases:
            records.append(strip(f, 0.005 if args.quick else 0.0025, **options))
            print_strip(records[-1])
        if "bar" in cases:
            records.append(bar(f, 0.005 if args.quick else 0.0025, **options))
            print_bar(records[-1])
    path = write_json(f"{args.out}.json", [{k: v for k, v in r.items() if k != "_shape"} for r in records])
    plot(records, os.path.join(OUT, f"{args.out}.png"))
    plot_shapes(records, os.path.join(OUT, f"{args.out}_shapes.png"))
    print(f"\nwrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
