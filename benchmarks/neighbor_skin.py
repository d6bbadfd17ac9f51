"""Choosing neighbor_skin (issue 13, neighbor_skin.hpp): particle-steps per second and the
neighbor pass's time per step of the dam-break column (solver_throughput.py's scene) for
each skin, interleaved over --rounds rounds in one process (the best round kept), and the
share of steps that rebuild the candidates over a whole, coarse dam-break run (the share
depends on how far particles move per step in spacings, cfl |u| / (c + |u|), not on the
resolution). Writes benchmarks/out/<--name>.json.

    python benchmarks/neighbor_skin.py --dims 2 3 --sizes 1e5 --skins 0 0.1 0.2 0.3 0.5
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import mlsrk  # noqa: E402
from _common import commit, write_json  # noqa: E402
from solver_throughput import dam_break_scene  # noqa: E402


def scene(dim: int, n: float, skin: float):
    return dam_break_scene(dim, int(n), 1, neighbor_skin=skin)


def measure(dim: int, n: float, skin: float, seconds: float) -> dict:
    sim = scene(dim, n, skin)
    sim.step()  # first build, allocations
    sim.reset_timings()
    s = sim._solver
    b0, r0 = s.neighbor_builds, s.neighbor_reuses
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds or steps < 3:
        sim.step()
        steps += 1
    wall = time.perf_counter() - t0
    return {"case": "dam_break_throughput", "dim": dim, "particles": sim.num_particles, "threads": 1,
            "neighbor_skin": skin, "steps": steps, "wall_seconds": wall,
            "particle_steps_per_second": steps * sim.num_particles / wall,
            "neighbors_ms_per_step": 1e3 * sim.timings["neighbors"] / steps,
            "builds": s.neighbor_builds - b0, "reuses": s.neighbor_reuses - r0,
            "timings_ms_per_step": {k: 1e3 * v / steps for k, v in sim.timings.items() if v > 0},
            "commit": commit()}


def rebuild_share(skin: float, until: float) -> dict:
    sim = scene(2, 2e3, skin)
    sim.advance(until)
    s = sim._solver
    return {"case": "dam_break_rebuild_share", "dim": 2, "particles": sim.num_particles,
            "neighbor_skin": skin, "until": until, "steps": s.steps, "builds": s.neighbor_builds,
            "reuses": s.neighbor_reuses, "rebuild_share": s.neighbor_builds / max(1, s.steps),
            "commit": commit()}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dims", type=int, nargs="+", default=[2, 3])
    ap.add_argument("--sizes", type=float, nargs="+", default=[1e5])
    ap.add_argument("--skins", type=float, nargs="+", default=[0.0, 0.1, 0.2, 0.3, 0.5])
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--until", type=float, default=1.0, help="end time of the rebuild-share runs (s)")
    ap.add_argument("--name", default="neighbor_skin.json")
    args = ap.parse_args(argv)
    mlsrk.set_num_threads(1)
    best: dict = {}
    for _ in range(args.rounds):
        for dim in args.dims:
            for n in args.sizes:
                for skin in args.skins:
                    r = measure(dim, n, skin, args.seconds)
                    key = (dim, n, skin)
                    if key not in best or r["particle_steps_per_second"] > best[key]["particle_steps_per_second"]:
                        best[key] = r
    records = list(best.values())
    print(f"{'dim':>3} {'particles':>9} {'skin':>5} {'M p-steps/s':>11} {'ratio':>6} {'neighbors ms':>12} "
          f"{'builds':>6} {'reuses':>6}")
    for (dim, n, skin), r in best.items():
        base = best[(dim, n, args.skins[0])]["particle_steps_per_second"]
        print(f"{dim:>3} {r['particles']:>9} {skin:>5} {r['particle_steps_per_second'] / 1e6:>11.3f} "
              f"{r['particle_steps_per_second'] / base:>6.2f} {r['neighbors_ms_per_step']:>12.2f} "
              f"{r['builds']:>6} {r['reuses']:>6}")
    print(f"\nwhole 2D dam break to t = {args.until} s (2e3 particles): share of steps that rebuild")
    for skin in args.skins:
        r = rebuild_share(skin, args.until)
        records.append(r)
        print(f"  skin {skin:>4}: {r['builds']:>5} builds in {r['steps']:>5} steps ({r['rebuild_share']:.3f})")
    print(write_json(args.name, records))


if __name__ == "__main__":
    main()
