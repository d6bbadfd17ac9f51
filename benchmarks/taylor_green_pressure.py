"""What the fluid pressure choice costs (issue 12; benchmarks/RESULTS.md, "Taylor–Green at
64², t = 2"): the Taylor–Green vortex (mlsrk.validation.taylor_green, 64², to t = 2) with
the number-density pressure and the rate form ("galerkin"), with and without the pair
filter; the rate form's resting column (resting_column.py's 2D H/Δx = 20 case, 3·10⁴ steps)
at filter 0.3 / 1 / 3; implicit steps on the vortex (32², t = 1); and the resting columns'
pressure by row (2D H/Δx = 20 and 3D H/Δx = 10 after 3 000 steps: p over ρg(h_top + Δx/2 − h)
row by row). 1 thread, about 6 minutes.

    python benchmarks/taylor_green_pressure.py
    python benchmarks/taylor_green_pressure.py --background   # only the p0 sweep (~30 s)
Prints one JSON record per run, writes benchmarks/out/taylor_green_pressure.json
(--background: the vortex at 32², t = 2, with a background pressure p0 = 0 / 1 / 5 ρU², both
pressures; benchmarks/out/taylor_green_background.json).
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _common import commit, write_json  # noqa: E402
import resting_column  # noqa: E402
from mlsrk.validation import taylor_green  # noqa: E402

VORTEX = {
    "defaults": {},
    "filter 0": {"filter": 0.0},
    "galerkin": {"fluid_pressure": "galerkin"},
    "galerkin, filter 0": {"fluid_pressure": "galerkin", "filter": 0.0},
    "galerkin, filter 0, conservative off": {"fluid_pressure": "galerkin", "filter": 0.0, "conservative": False},
    "galerkin, filter 1": {"fluid_pressure": "galerkin", "filter": 1.0},
    "galerkin, filter 3": {"fluid_pressure": "galerkin", "filter": 3.0},
}


def vortex(cells, t_end, options):
    r = taylor_green(cells, t_end, threads=1, **options)
    return {"case": "taylor_green", "cells": cells, "t_end": t_end, "options": options,
            "l1_t1": r["l1_t1"], "l1_t2": r.get("l1_t2"),
            "kinetic_energy_ratio_t_end": r["kinetic_energy_ratio_t_end"], "steps": r["steps"]}


def rows_profile(dim, cells, steps):
    sim, _ = resting_column.column(dim, cells)
    for _ in range(steps):
        sim.step()
    h, p, dx = sim.positions[:, -1], sim.pressure, sim.spacing
    ref = 1000.0 * resting_column.G * (h.max() + 0.5 * dx - h)
    row = np.round((h - h.min()) / dx).astype(int)
    ratio = [float(p[row == k].mean() / ref[row == k].mean()) for k in range(row.max() + 1)]
    return {"case": f"resting_column_rows_{dim}d_H/dx={cells}", "steps": steps,
            "pressure_over_reference_by_row": ratio,
            "pressure_L2_error": resting_column.pressure_error(sim)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--background", action="store_true", help="only the background-pressure sweep")
    args = ap.parse_args(argv)
    records = []

    def emit(rec):
        rec["commit"] = commit()
        print(json.dumps(rec), flush=True)
        records.append(rec)

    if args.background:
        # The pair forces' error on a stretched arrangement scales with the pressure level
        # (benchmarks/RESULTS.md, "Two more pressure candidates"): U = ρ = 1, so p0 is in ρU².
        for pressure in ("number_density", "galerkin"):
            for p0 in (0.0, 1.0, 5.0):
                emit(vortex(32, 2.0, {"fluid_pressure": pressure, "background_pressure": p0}))
        print("wrote", write_json("taylor_green_background.json", records))
        return

    for name, options in VORTEX.items():
        emit(dict(vortex(64, 2.0, options), name=name))
    for options in ({"time_integration": "implicit"},
                    {"time_integration": "implicit", "fluid_pressure": "galerkin"}):
        emit(vortex(32, 1.0, options))
    for f in (0.3, 1.0, 3.0):
        resting_column.SCHEMES[f"galerkin_filter_{f}"] = {"fluid_pressure": "galerkin", "filter": f}
        emit(resting_column.run(2, 20, 30000, f"galerkin_filter_{f}"))
    emit(rows_profile(2, 20, 3000))
    emit(rows_profile(3, 10, 3000))
    print("wrote", write_json("taylor_green_pressure.json", records))


if __name__ == "__main__":
    main()
