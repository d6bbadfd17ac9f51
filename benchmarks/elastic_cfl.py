"""The CFL factor on the elastic cases (issue 13 item 6): the oscillating plate of
mlsrk.validation.oscillating_plate (3 and 5 particles through the thickness) and the
vibrating plate of
tests/time_stepping/test_solver.py::test_elastic_vibration_gains_no_energy at each
cfl: energy ratio, period, tip amplitude, J range, steps, or the DivergenceError. Writes
benchmarks/out/<--name>.

    python benchmarks/elastic_cfl.py --cfl 0.4 0.5 0.6 0.8 1.0
"""

from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

import mlsrk  # noqa: E402
from _common import commit, write_json  # noqa: E402
from mlsrk.validation import oscillating_plate  # noqa: E402


def plate(cfl: float, n: int) -> dict:
    rec = {"case": "oscillating_plate", "cfl": cfl, "cells_through_thickness": n, "threads": 1}
    try:
        r = oscillating_plate(n, threads=1, cfl=cfl)
    except mlsrk.DivergenceError as e:
        rec["diverged"] = str(e)[:200]
        print(f"cfl {cfl} n={n}: DivergenceError: {str(e)[:110]}", flush=True)
        return rec
    pk = r["peak_amplitudes"]
    rec.update({"period": r["period"], "error_vs_fe": r["error_vs_fe"], "energy_ratio": r["energy_ratio"],
                "tip_amplitude_ratio": pk[-1] / pk[0], "J_min": r["J_min"], "J_max": r["J_max"],
                "steps": r["steps"], "wall_seconds": r["wall_seconds"], "particles": r["particles"]})
    print(f"cfl {cfl} n={n}: T={r['period']:.4f} s ({r['error_vs_fe']:+.2%} vs FE) E1/E0={r['energy_ratio']:.4f} "
          f"tip {pk[-1] / pk[0]:.4f} J=[{r['J_min']:.3f},{r['J_max']:.3f}] steps={r['steps']} "
          f"wall={r['wall_seconds']:.1f}s", flush=True)
    return rec


def vibrating_plate(cfl: float) -> dict:
    sim = mlsrk.Simulation(dim=2, spacing=0.02, domain=None, gravity=(0, 0), cfl=cfl, threads=1)
    mat = mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3)
    sim.add(mlsrk.Box((0, 0), (0.4, 0.2)), mat,
            velocity=lambda x: np.c_[0 * x[:, 0], 0.5 * np.sin(np.pi * x[:, 0] / 0.4)])
    E0 = sim.kinetic_energy() + sim.elastic_energy()
    e, failure = [], None
    try:
        for _ in range(40):
            sim.advance(sim.time + 0.0025)
            e.append((sim.kinetic_energy() + sim.elastic_energy()) / E0)
    except mlsrk.DivergenceError as ex:
        failure = str(ex)[:200]
    rec = {"case": "elastic_vibration", "cfl": cfl, "steps": sim.steps, "diverged": failure,
           "max_energy_ratio": float(max(e)) if e and failure is None else None}
    print(f"cfl {cfl} vibrating plate: " + (f"max E/E0 {max(e):.4f}, {sim.steps} steps" if failure is None
                                            else f"DivergenceError: {failure[:100]}"), flush=True)
    return rec


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cfl", type=float, nargs="+", default=[0.4, 0.5, 0.6, 0.8, 1.0])
    ap.add_argument("--name", default="cfl_default/elastic_cfl.json")
    args = ap.parse_args(argv)
    records = []
    for cfl in args.cfl:
        records += [plate(cfl, 3), plate(cfl, 5), vibrating_plate(cfl)]
    for r in records:
        r["commit"] = commit()
    print(write_json(args.name, records))


if __name__ == "__main__":
    main()
