"""Implicit against explicit time integration (issue 16): steps, wall time and error.

Dam break (2D, 3D): the front error against the consensus of the peer codes' finest runs
(benchmarks/out/dam_break_{2,3}d_peers.json, the metric of benchmarks/compare.py), with
the peers' steps and wall times from the same files. Writes benchmarks/out/implicit_steps.json.

    python benchmarks/implicit_steps.py                 # 2D cells 10, 20, 40; 3D 8
    python benchmarks/implicit_steps.py --quick         # 2D cells 10, 20
    python benchmarks/implicit_steps.py --cases dam_break_2d --cells 20 --cfl 0.2 0.4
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--cases", nargs="+", default=["dam_break_2d", "dam_break_3d"])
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
    print("wrote", write_json("implicit_steps.json", records))


if __name__ == "__main__":
    main()
