"""Wall time per simulated second against Taichi's MLS-MPM at ~10⁵ particles (issue 13).

The dam break of benchmarks/peers (column a × 2a, sound speed 10 √(2g·2a), 1 thread), run by
each code for the same stretch of simulated time T ≤ t_end_T (T = t √(2g/a)), interleaved
round by round so that both see the same machine. Each code picks its own time step: mlsrk
its CFL step on the particle spacing (cfl 0.4), MLS-MPM Δt = 0.4 h/(c + v_ff) on its grid
of h = 2Δx. Reported per run: steps, wall seconds of the time stepping, particle-steps per
second and wall seconds per simulated second; the ratio mlsrk / Taichi of the best round.

    python benchmarks/taichi_ratio.py [--dims 2,3] [--rounds 2] [--t-end 0.1,0.5]

Writes benchmarks/out/taichi_ratio.json.
"""
from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _common import commit, run_peer, write_json  # noqa: E402

# Particles across the column width a for ~10⁵ particles: 2N² in 2D, 2N³ in 3D (MLS-MPM
# needs an even N in 3D).
RESOLUTION = {2: 224, 3: 36}
A, G = 0.1, 9.81


def run(driver: str, dim: int, res: int, options: dict) -> dict:
    rec = run_peer(f"dam_break_{dim}d", driver, res, options=options)
    t_sim = float(options.get("t_end_T", options.get("t_end"))) * (A / (2.0 * G)) ** 0.5
    return {"code": rec["code"], "precision": options.get("precision", "f64"), "dim": dim,
            "resolution": res, "particles": rec["particles"], "steps": rec["steps"],
            "wall_seconds": rec["wall_seconds"], "simulated_seconds": t_sim,
            "wall_per_simulated_second": rec["wall_seconds"] / t_sim,
            "particle_steps_per_second": rec["particles"] * rec["steps"] / rec["wall_seconds"]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dims", default="2,3")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--t-end", default="0.1,0.5", help="T to run, per dimension (2D,3D)")
    args = ap.parse_args(argv)
    dims = [int(d) for d in args.dims.split(",")]
    t_end = dict(zip((2, 3), (float(v) for v in args.t_end.split(","))))
    rev, records = commit(), []
    print(f"{'dim':>3} {'code':>10} {'prec':>4} {'particles':>9} {'steps':>6} {'wall s':>7} "
          f"{'Mps/s':>6} {'wall/sim s':>10}")
    for r in range(args.rounds):
        for dim in dims:
            T = t_end[dim]
            runs = [("mlsrk_self.py", {"t_end": T}),
                    ("taichi_mpm.py", {"t_end_T": T, "precision": "f32"}),
                    ("taichi_mpm.py", {"t_end_T": T, "precision": "f64"})]
            for driver, options in runs:
                rec = run(driver, dim, RESOLUTION[dim], options)
                rec.update(round=r, commit=rev, load_average=os.getloadavg()[0])
                records.append(rec)
                print(f"{dim:>3} {rec['code']:>10} {rec['precision']:>4} {rec['particles']:>9} "
                      f"{rec['steps']:>6} {rec['wall_seconds']:>7.2f} "
                      f"{rec['particle_steps_per_second'] / 1e6:>6.2f} "
                      f"{rec['wall_per_simulated_second']:>10.1f}", flush=True)
    print("\nratio mlsrk / taichi, wall per simulated second (best round of each):")
    summary = []
    for dim in dims:
        best = {}
        for rec in records:
            if rec["dim"] == dim:
                k = (rec["code"], rec["precision"])
                best[k] = min(best.get(k, float("inf")), rec["wall_per_simulated_second"])
        m = best[("mlsrk", "f64")]
        for prec in ("f32", "f64"):
            ratio = m / best[("taichi_mpm", prec)]
            summary.append({"dim": dim, "taichi_precision": prec, "ratio": ratio})
            print(f"  {dim}D vs taichi {prec}: {ratio:.2f}")
    print("wrote", write_json("taichi_ratio.json", records + [{"summary": summary}]))


if __name__ == "__main__":
    main()
