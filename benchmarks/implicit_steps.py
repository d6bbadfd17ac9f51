"""Implicit against explicit time integration (issue 16): steps, wall time and error.

Dam break (2D, 3D): the front error against the consensus of the peer codes' finest runs
(benchmarks/out/dam_break_{2,3}d_peers.json, the metric of benchmarks/compare.py), with
the peers' steps and wall times from the same files. plate: the oscillating plate
(E = 2e6 Pa, 5 cells through the thickness) at 10 and 30 times the elastic CFL step,
period and energy against the explicit run. syrup: a 2D syrup column collapse (ρ = 1500,
μ = 2 Pa·s, Δx = 5 mm). sand: the 2:1 sand column collapse (φ = 30°). mixture: the water/syrup mixture dam break
(examples/mixture_dam_break.py, phase field). Writes
benchmarks/out/implicit_steps.json.

    python benchmarks/implicit_steps.py                 # every case
    python benchmarks/implicit_steps.py --quick         # 2D cells 10, 20
    python benchmarks/implicit_steps.py --cases dam_break_2d --cells 20 --cfl 0.2 0.4

A run replaces the records of what it ran in benchmarks/out/implicit_steps.json and keeps
the rest.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

from _common import OUT, commit, write_json  # noqa: E402
from compare import default_series  # noqa: E402
from mlsrk.validation import dam_break  # noqa: E402


def peer_fronts(dim: int):
    """The finest front of each peer code, and every peer record (for steps and wall)."""
    path = os.path.join(OUT, f"dam_break_{dim}d_peers.json")
    with open(path) as f:
        records = [r for r in json.load(f)["records"] if r.get("status") == "ok" and "Z" in r]
    series = default_series(records)
    finest = {c: rs[-1] for c, rs in series.items() if c != "mlsrk"}
    return finest, [r for r in records if r["code"] != "mlsrk" and not r.get("options")]


def consensus_error(r: dict, finest: dict) -> float:
    T = np.asarray(r["T"])
    Zc = np.median([np.interp(T, f["T"], f["Z"]) for f in finest.values()], axis=0)
    sel = T > 0
    return float(np.sqrt(np.mean((np.asarray(r["Z"])[sel] - Zc[sel]) ** 2)))


def plate_case(rev, threads):
    import importlib
    op = importlib.import_module("mlsrk.validation.oscillating_plate")  # the package exports the function under the same name
    n = 5
    limit = 0.4 * (op.H_PLATE / n) / op.bulk_sound_speed()  # the explicit CFL step at rest
    out = []
    for scheme, factor in (("explicit", None), ("implicit", 10.0), ("implicit", 30.0)):
        kw = {} if factor is None else {"time_integration": "implicit", "dt_max": factor * limit}
        r = op.oscillating_plate(n, threads=threads, **kw)
        r.update(case="plate", scheme=scheme, dt_over_cfl=factor or 1.0, commit=rev, status="ok")
        r.pop("t", None), r.pop("tip_y", None)
        out.append(r)
        print(f"{'plate':>13} {scheme:>9} dt/CFL {factor or 1:>4g} steps {r['steps']:>6} wall "
              f"{r['wall_seconds']:>7.2f} period {r['period']:.5f} s (thin plate {r['period_thin_plate']:.5f}) "
              f"E_end/E0 {r['energy_ratio']:.3f}", flush=True)
    ref = out[0]["period"]
    for r in out[1:]:
        r["period_vs_explicit"] = r["period"] / ref - 1.0
        print(f"{'':>13} implicit at {r['dt_over_cfl']:g}x: period {100 * r['period_vs_explicit']:+.2f} % "
              f"of explicit, {out[0]['steps'] / r['steps']:.1f}x fewer steps, "
              f"{out[0]['wall_seconds'] / r['wall_seconds']:.2f}x faster")
    return out


def syrup_case(rev, threads):
    import time
    import numpy as np
    from mlsrk import Box, Fluid, Simulation
    a, g, dx = 0.1, 9.81, 0.005
    c = 10.0 * np.sqrt(2.0 * g * 2.0 * a)
    syrup = Fluid(density=1500.0, bulk_modulus=1500.0 * c * c, viscosity=2.0)
    out = []
    # implicit at cfl 0.1 too: does the column height converge to the explicit one?
    for scheme, cfl in (("explicit", 0.4), ("implicit", 0.4), ("implicit", 0.1)):
        sim = Simulation(dim=2, spacing=dx, domain=((0, 0), (5 * a, 2.5 * a)), walls="separate",
                         threads=threads, time_integration=scheme, cfl=cfl)
        sim.add(Box((0, 0), (a, 2 * a)), syrup)
        sim.set_hydrostatic()
        t0 = time.perf_counter()
        sim.advance(0.3)
        x = sim.positions
        r = {"case": "syrup", "scheme": scheme, "cfl": cfl, "steps": sim.steps, "wall_seconds": time.perf_counter() - t0,
             "front": float(x[:, 0].max() + 0.5 * dx), "height": float(x[:, 1].max() + 0.5 * dx),
             "max_speed": float(np.linalg.norm(sim.velocities, axis=1).max()),
             "particles": sim.num_particles, "commit": rev, "status": "ok",
             "cg_per_step": sim.implicit_stats["total_iterations"] / max(sim.implicit_stats["solves"], 1)}
        out.append(r)
        print(f"{'syrup':>13} {scheme:>9} cfl {cfl:g} steps {r['steps']:>6} wall {r['wall_seconds']:>7.2f} front "
              f"{r['front']:.4f} m height {r['height']:.4f} m (t = 0.3 s)", flush=True)
    return out


def sand_case(rev, threads):
    from mlsrk.validation.column_collapse import column_collapse
    out = []
    for scheme in ("explicit", "implicit"):
        r = column_collapse(2.0, 0.01, threads=threads, time_integration=scheme)
        r.pop("simulation")
        r.update(case="sand", scheme=scheme, commit=rev, status="ok")
        out.append(r)
        print(f"{'sand':>13} {scheme:>9} steps {r['steps']:>6} wall {r['wall_seconds']:>7.2f} runout "
              f"{r['runout']:.3f} (Lube {r['runout_lube']:.3f}) height {r['height']:.3f} "
              f"(Lube {r['height_lube']:.3f}) area {r['area']:.3f} rest {r['rest']:.3g}", flush=True)
    return out


def mixture_case(rev, threads):
    """The water/syrup mixture dam break of examples/mixture_dam_break.py to t = 0.5 s:
    steps, wall, the surge front, the mixing (variance of c_syrup) and the phase totals."""
    import importlib.util
    import time
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "mixture_dam_break.py")
    spec = importlib.util.spec_from_file_location("mixture_dam_break", path)
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    out = []
    for scheme in ("explicit", "implicit"):
        sim = ex.build(1.0, threads, time_integration=scheme)
        totals0 = sim.phase_field_totals()
        t0 = time.perf_counter()
        sim.advance(0.5)
        wall = time.perf_counter() - t0
        totals = sim.phase_field_totals()
        r = {"case": "mixture", "scheme": scheme, "steps": sim.steps, "wall_seconds": wall,
             "front": float(sim.positions[:, 0].max() + 0.5 * sim.spacing),
             "mixing": ex.mixing(sim.concentrations[:, 1], sim.rest_volumes * sim.J),
             "totals_change": float(np.abs(totals - totals0).max() / totals0.sum()),
             "particles": sim.num_particles, "commit": rev, "status": "ok"}
        out.append(r)
        print(f"{'mixture':>13} {scheme:>9} steps {r['steps']:>6} wall {wall:>7.2f} front {r['front']:.4f} m "
              f"mixing {r['mixing']:.4f} totals {r['totals_change']:.1e} (t = 0.5 s)", flush=True)
    return out


OTHER_CASES = {"plate": plate_case, "syrup": syrup_case, "sand": sand_case, "mixture": mixture_case}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--cases", nargs="+", default=["dam_break_2d", "dam_break_3d", "plate", "syrup", "sand", "mixture"])
    ap.add_argument("--cells", type=int, nargs="+")
    ap.add_argument("--cfl", type=float, nargs="+", default=[0.4])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--no-explicit", action="store_true")
    args = ap.parse_args(argv)
    rev = commit()
    records = []
    print(f"{'case':>13} {'scheme':>9} {'cfl':>4} {'cells':>5} {'steps':>6} {'wall s':>8} "
          f"{'err cons':>8} {'CG/step':>7}")
    for case in args.cases:
        if case in OTHER_CASES:
            records += OTHER_CASES[case](rev, args.threads)
            continue
        dim = 2 if case.endswith("2d") else 3
        finest, peers = peer_fronts(dim)
        cells = args.cells or ([10, 20] if args.quick else ([10, 20, 40] if dim == 2 else [8]))
        for p in sorted(peers, key=lambda r: (r["code"], r["resolution"])):
            if p["code"] == "splishsplash_dfsph":
                print(f"{case:>13} {'dfsph':>9} {'':>4} {p['resolution']:>5} {p['steps']:>6} "
                      f"{p['wall_seconds']:>8.2f} {consensus_error(p, {k: v for k, v in finest.items() if k != p['code']}):>8.3f}")
        for n in cells:
            runs = [("explicit", c) for c in ([] if args.no_explicit else [0.4])]
            runs += [("implicit", c) for c in args.cfl]
            for scheme, cfl in runs:
                try:
                    r = dam_break(dim, n, threads=args.threads, time_integration=scheme, cfl=cfl,
                                  return_sim=True)
                except RuntimeError as e:
                    print(f"{case:>13} {scheme:>9} {cfl:>4} {n:>5} failed: {e}")
                    records.append({"case": case, "scheme": scheme, "cfl": cfl, "cells": n,
                                    "status": "failed", "error": str(e)})
                    continue
                sim = r.pop("sim")
                stats = sim.implicit_stats
                r.update(case=case, scheme=scheme, cfl=cfl, commit=rev, status="ok",
                         error_consensus=consensus_error(r, finest),
                         cg_per_step=stats["total_iterations"] / max(stats["solves"], 1),
                         max_residual=stats["max_residual"])
                records.append(r)
                print(f"{case:>13} {scheme:>9} {cfl:>4} {n:>5} {r['steps']:>6} {r['wall_seconds']:>8.2f} "
                      f"{r['error_consensus']:>8.3f} {r['cg_per_step']:>7.1f}", flush=True)
    print("wrote", write_json("implicit_steps.json", merged(records)))


def _key(r: dict) -> tuple:
    return (r.get("case"), r.get("scheme"), r.get("cells"), r.get("cfl"), r.get("dt_over_cfl"))


def merged(records: list) -> list:
    """This run's records with those of earlier runs it did not repeat (same case, scheme,
    cells, cfl and step factor), so that a run of some cases keeps the others' figures."""
    path = os.path.join(OUT, "implicit_steps.json")
    old = []
    if os.path.exists(path):
        with open(path) as f:
            old = json.load(f).get("records", [])
    new = {_key(r) for r in records}
    return [r for r in old if _key(r) not in new] + records


if __name__ == "__main__":
    main()
