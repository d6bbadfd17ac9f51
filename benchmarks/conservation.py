"""Conservation and holding still (issue 12): figures for docs/design.md §4–5.

1. A jittered rubber body tumbling in zero gravity (spin 5 rad/s plus a drift): relative
   change of Σ m u and Σ x × m u over the run, talk's scheme against conservative=True.
2. A perfect fluid lattice in a periodic box compressed to J = 0.98: the step at which
   round-off has grown past 1e-6 c, and the pressure left at the end (the compressive
   instability of docs/design.md §5).
3. A resting 10 × 20 water column (H = 0.4 m): max speed / √(gH) every 1000 steps.

    python benchmarks/conservation.py [--steps-column 12000] [--out benchmarks/out]
Prints one JSON record per case and writes benchmarks/out/conservation.json.
"""
import argparse, json, os, subprocess, time

import numpy as np

import mlsrk

G = 9.81


def commit():
    try:
        return subprocess.check_output(["git", "rev-parse", "--short", "HEAD"], text=True).strip()
    except Exception:
        return "unknown"


def tumbling_body(dim, steps, formulation="updated", material=None, **kw):
    """Returns (|ΔΣmu| / Σm|u|, |ΔL| / |L0|, sim); formulation as in Simulation.add;
    material: rubber (NeoHookean) unless given (the pair filter acts on flowing ones)."""
    rubber = material or mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3)
    sim = mlsrk.Simulation(dim=dim, spacing=0.01, gravity=[0.0] * dim, walls=None, threads=1, **kw)
    sim.add(mlsrk.Box((0.0,) * dim, (0.1,) + (0.06,) * (dim - 1)), rubber, jitter=0.2, seed=3,
            formulation=formulation)
    r = sim.positions - sim.positions.mean(axis=0)
    if dim == 2:
        v = np.stack([-5.0 * r[:, 1] + 0.3, 5.0 * r[:, 0] + 0.1], axis=1)
    else:
        v = np.cross(np.array([1.0, 2.0, 5.0]), r) + np.array([0.3, 0.1, 0.0])
    sim.velocities[:] = v
    P0, L0 = sim.momentum(), np.atleast_1d(sim.angular_momentum(origin=np.zeros(dim)))
    scale = float((sim.masses[:, None] * np.abs(sim.velocities)).sum())
    for _ in range(steps):
        sim.step()
    dP = float(np.abs(sim.momentum() - P0).max() / scale)
    dL = float(np.abs(np.atleast_1d(sim.angular_momentum(origin=np.zeros(dim))) - L0).max() / np.abs(L0).max())
    return dP, dL, sim


def periodic_lattice(steps=8000, n=16, J=0.98, **kw):
    dx, c = 0.01, 20.0
    L = n * dx
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c)
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (L, L)), periodic=[True, True],
                           walls=None, gravity=[0.0, 0.0], threads=1, **kw)
    sim.add(mlsrk.Box((0, 0), (L, L)), water)
    sim.F[:] = np.sqrt(J) * np.eye(2)
    p0 = float(np.mean(sim.pressure)) if sim.steps else None
    onset = None
    for _ in range(steps // 100):
        for _ in range(100):
            sim.step()
        if onset is None and np.abs(sim.velocities).max() > 1e-6 * c:
            onset = sim.steps
    return onset, float(np.mean(sim.pressure)), float(np.linalg.norm(sim.velocities, axis=1).max() / c)


def resting_column(steps, cells=20, **kw):
    H = 0.4
    W, dx = H / 2, H / cells
    c = 10 * np.sqrt(2 * G * H)
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c)
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (W, 1.5 * H)), threads=1, **kw)
    sim.add(mlsrk.Box((0, 0), (W, H)), water)
    sim.set_hydrostatic()
    speeds = []
    for _ in range(steps // 1000):
        for _ in range(1000):
            sim.step()
        speeds.append(float(np.linalg.norm(sim.velocities, axis=1).max() / np.sqrt(G * H)))
    onset = next((1000 * (k + 1) for k, s in enumerate(speeds) if s > 1e-3), None)
    return speeds, onset


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps-column", type=int, default=12000)
    ap.add_argument("--out", default="benchmarks/out")
    args = ap.parse_args()
    schemes = {"talk": {"conservative": False, "fluid_pressure": "galerkin"}, "conservative": {"conservative": True}}
    records = []

    def emit(rec):
        rec["commit"] = commit()
        print(json.dumps(rec), flush=True)
        records.append(rec)

    # the total-Lagrangian formulation of solids (docs/design.md §12) with the default scheme
    bodies = {**schemes, "lagrangian": {"formulation": "lagrangian"}}
    for name, kw in bodies.items():
        for dim, steps in ((2, 1000), (3, 300)):
            t0 = time.perf_counter()
            dP, dL, sim = tumbling_body(dim, steps, **kw)
            emit({"case": "tumbling_body", "scheme": name, "dim": dim, "particles": sim.num_particles,
                  "steps": steps, "threads": 1, "wall_seconds": time.perf_counter() - t0,
                  "error_metric": "|dP|/sum m|u|", "error": dP, "angular_momentum_drift": dL})
    for name, kw in schemes.items():
        t0 = time.perf_counter()
        onset, p, umax = periodic_lattice(**kw)
        emit({"case": "periodic_lattice_J0.98", "scheme": name, "dim": 2, "particles": 256, "steps": 8000,
              "threads": 1, "wall_seconds": time.perf_counter() - t0, "error_metric": "final mean pressure (Pa), start 8680",
              "error": p, "onset_step_speed_above_1e-6c": onset, "final_max_speed_over_c": umax})
    for name, kw in schemes.items():
        t0 = time.perf_counter()
        speeds, onset = resting_column(args.steps_column, **kw)
        emit({"case": "resting_column_10x20", "scheme": name, "dim": 2, "particles": 200,
              "steps": args.steps_column, "threads": 1, "wall_seconds": time.perf_counter() - t0,
              "error_metric": "max speed / sqrt(gH) at the end", "error": speeds[-1],
              "onset_step_speed_above_1e-3": onset, "speeds_every_1000": speeds})
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "conservation.json"), "w") as f:
        json.dump(records, f, indent=1)


if __name__ == "__main__":
    main()
