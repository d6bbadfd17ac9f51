"""Plane Couette flow (issue 12, steady shear; docs/design.md §5.1, "Steady shear").

A 2D water layer of gap h = 0.05 m (10 rows at Δx = 5 mm), ν = 0.01 m²/s, between a
sticky floor (the domain wall) and a sticky plate above it moving at U = 0.1 m/s (a box
collider), periodic along x, no gravity, from rest. The steady solution is u = U y/h;
after t = h²/ν the start-up transient has decayed to e^{-π²} of U. Reported at
12 and 48 h²/ν: the RMS over rows of (row mean of u − U y/h)/U, the worst row, and the
row errors (alternating signs are the odd–even zigzag). The sound speed c sets how
strongly the number-density pair pressure acts (its fluctuation as rows slide past each
other is ∝ K = ρc²), so the case runs at several c; U/c ≤ 0.01 throughout.

    python benchmarks/couette.py [--sound-speeds 2 10 30] [--options '{"filter": 0.0}']
Prints one line per run and time, writes benchmarks/out/couette.json.
"""
import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _common import commit, write_json  # noqa: E402
import mlsrk  # noqa: E402

DX, GAP, NU, U = 0.005, 0.05, 0.01, 0.1


def row_errors(sim):
    """(row mean of u_x − U y/h)/U for each row of particles, bottom to top."""
    y, u = sim.positions[:, 1], sim.velocities[:, 0]
    rows = np.round(y / DX - 0.5).astype(int)
    return np.array([(u[rows == r].mean() - U * y[rows == r].mean() / GAP) / U
                     for r in np.unique(rows)])


def run(c, options, times=(12.0, 48.0)):
    sim = mlsrk.Simulation(dim=2, spacing=DX, domain=((0, 0), (0.05, 0.1)), periodic=(True, False),
                           gravity=(0, 0), walls="sticky", threads=1, **options)
    sim.add(mlsrk.Box((0, 0), (0.05, GAP)), mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c,
                                                      viscosity=1000.0 * NU))
    sim.add_collider(mlsrk.Box((-10, GAP), (10, 0.1)), contact="sticky", velocity=(U, 0))
    t0, out = time.perf_counter(), []
    for k in times:
        sim.advance(k * GAP ** 2 / NU)
        err = row_errors(sim)
        out.append({"sound_speed": c, "diffusion_times": k, "rms_error": float(np.sqrt(np.mean(err ** 2))),
                    "worst_row_error": float(np.abs(err).max()), "row_errors": err.tolist(),
                    "steps": sim.steps, "wall_seconds": time.perf_counter() - t0})
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sound-speeds", type=float, nargs="+", default=[2.0, 10.0, 30.0])
    ap.add_argument("--options", default="{}", help="mlsrk.Simulation options, as JSON")
    ap.add_argument("--out", default="couette.json")
    args = ap.parse_args(argv)
    options, rev, records = json.loads(args.options), commit(), []
    for c in args.sound_speeds:
        for r in run(c, options):
            r.update(options=options, commit=rev)
            records.append(r)
            print(f"c = {c:g} m/s, {options}: t = {r['diffusion_times']:g} h²/ν: RMS {100 * r['rms_error']:.3f} % "
                  f"of U, worst row {100 * r['worst_row_error']:.3f} %, rows (%) "
                  f"{np.round(100 * np.array(r['row_errors']), 2)}, {r['steps']} steps, "
                  f"{r['wall_seconds']:.0f} s", flush=True)
    print("wrote", write_json(args.out, records))


if __name__ == "__main__":
    main()
