"""A resting water column holds still (issue 12, docs/design.md §5).

H = 0.4 m (width H/2, in 3D H/2 × H/2), hydrostatic start, separating walls,
c = 10 √(2gH), defaults otherwise except the scheme under test. Runs --steps steps and
reports, as the issue asks: max speed / √(gH) over the last tenth, max displacement / Δx
from the start, and the pressure's relative L2 error against ρg(h_top − h) of the
column as it stands at the end (h_top: its top particles' height + Δx/2).

    python benchmarks/resting_column.py [--steps 100000] [--schemes talk,default,number_density] [--cases 2d20,2d40,3d10]
Prints one JSON record per run, writes benchmarks/out/resting_column.json.
"""
import argparse, json, os, subprocess, sys, time

import numpy as np

import mlsrk

G = 9.81
SCHEMES = {"talk": {"conservative": False, "fluid_pressure": "galerkin"},
           "default": {},  # the defaults: conservative, number-density pressure, pair filter
           "number_density": {"fluid_pressure": "number_density"},  # conservative: the defaults
           "number_density_no_filter": {"fluid_pressure": "number_density", "filter": 0.0}}


def commit():
    try:
        return subprocess.check_output(["git", "rev-parse", "--short", "HEAD"], text=True,
                                       cwd=os.path.dirname(os.path.abspath(__file__))).strip()
    except Exception:
        return "unknown"


def column(dim, cells, **kw):
    H = 0.4
    dx = H / cells
    c = 10 * np.sqrt(2 * G * H)
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c)
    top = [H / 2] * (dim - 1) + [H]
    dom = [H / 2] * (dim - 1) + [1.5 * H]
    sim = mlsrk.Simulation(dim=dim, spacing=dx, domain=((0.0,) * dim, tuple(dom)), threads=1, **kw)
    sim.add(mlsrk.Box((0.0,) * dim, tuple(top)), water)
    sim.set_hydrostatic()
    return sim, H


def pressure_error(sim):
    h = sim.positions[:, -1]
    ref = 1000.0 * G * (h.max() + 0.5 * sim.spacing - h)
    return float(np.linalg.norm(sim.pressure - ref) / np.linalg.norm(ref))


def run(dim, cells, steps, scheme):
    sim, H = column(dim, cells, **SCHEMES[scheme])
    x0 = sim.positions[np.argsort(sim.ids)].copy()
    p_err0 = None
    speeds, t0 = [], time.perf_counter()
    every = max(1, steps // 100)
    while sim.steps < steps:
        for _ in range(every):
            sim.step()
        if p_err0 is None:
            p_err0 = pressure_error(sim)
        speeds.append(float(np.linalg.norm(sim.velocities, axis=1).max() / np.sqrt(G * H)))
    disp = float(np.linalg.norm(sim.positions[np.argsort(sim.ids)] - x0, axis=1).max() / sim.spacing)
    tenth = max(1, len(speeds) // 10)
    return {"case": f"resting_column_{dim}d_H/dx={cells}", "scheme": scheme, "dim": dim,
            "particles": sim.num_particles, "steps": sim.steps, "threads": 1,
            "wall_seconds": time.perf_counter() - t0, "simulated_seconds": sim.time,
            "error_metric": "max speed / sqrt(gH), last tenth", "error": max(speeds[-tenth:]),
            "max_speed_over_run": max(speeds), "max_displacement_over_dx": disp,
            "pressure_L2_error_end": pressure_error(sim), "pressure_L2_error_start": p_err0,
            "commit": commit()}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=100000)
    ap.add_argument("--schemes", default="talk,number_density")
    ap.add_argument("--cases", default="2d20,2d40,3d10")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "out"))
    args = ap.parse_args()
    records = []
    for case in args.cases.split(","):
        dim, cells = int(case[0]), int(case[2:])
        for scheme in args.schemes.split(","):
            rec = run(dim, cells, args.steps, scheme)
            print(json.dumps(rec), flush=True)
            records.append(rec)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "resting_column.json")
    with open(path, "w") as f:
        json.dump(records, f, indent=1)
    print("wrote", path)


if __name__ == "__main__":
    main()
