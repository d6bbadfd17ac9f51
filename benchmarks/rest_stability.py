"""A resting water column and a resting elastic block for 10^4 steps (2D and 3D water,
2D block): drift of positions (in spacings), largest speed, and for the block the
oscillation amplitude, which must not grow. Writes benchmarks/out/rest_stability.json.

    python benchmarks/rest_stability.py [--steps 10000]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

import mlsrk  # noqa: E402
from _common import commit, write_json  # noqa: E402


def water(dim, cells):
    H, W = 0.2, 0.1
    dx = W / cells
    c = 10 * np.sqrt(2 * 9.81 * H)
    lo, hi = (0.0,) * dim, (W,) * (dim - 1) + (3 * H,)
    sim = mlsrk.Simulation(dim=dim, spacing=dx, domain=(lo, hi))
    sim.add(mlsrk.Box(lo, (W,) * (dim - 1) + (H,)), mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c))
    sim.set_hydrostatic()
    return sim, np.sqrt(9.81 * H)


def block():
    sim = mlsrk.Simulation(dim=2, spacing=0.01, domain=((0, 0), (0.4, 0.4)))
    sim.add(mlsrk.Box((0.1, 0.0), (0.3, 0.1)),
            mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e6, poisson_ratio=0.3))
    return sim, 1.0


def run(name, sim, speed_scale, steps):
    order = np.argsort(sim.ids)
    x0 = sim.positions[order].copy()
    first, last = 0.0, 0.0
    t0 = time.perf_counter()
    for k in range(steps):
        sim.step()
        if k % 100 == 0:
            s = np.linalg.norm(sim.velocities, axis=1).max()
            if k < steps // 10:
                first = max(first, s)
            if k >= steps - steps // 10:
                last = max(last, s)
    wall = time.perf_counter() - t0
    drift = np.abs(sim.positions[np.argsort(sim.ids)] - x0).max() / sim.spacing
    rec = {"case": f"rest_{name}", "code": "mlsrk", "dim": sim.dim, "particles": sim.num_particles,
           "steps": steps, "threads": sim.threads, "wall_seconds": wall,
           "error_metric": "max drift (spacings)", "error": float(drift),
           "max_speed_first_tenth": float(first), "max_speed_last_tenth": float(last),
           "speed_scale": speed_scale}
    print(f"{name:>10} dim={sim.dim} n={sim.num_particles:>6} steps={steps} drift={drift:.2e} dx "
          f"speed first/last tenth {first:.2e}/{last:.2e} m/s wall {wall:.1f}s", flush=True)
    return rec


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=10000)
    args = ap.parse_args(argv)
    rev = commit()
    records = []
    for name, (sim, scale) in [("water", water(2, 20)), ("water", water(3, 8)), ("block", block())]:
        r = run(name, sim, scale, args.steps)
        r["commit"] = rev
        records.append(r)
    print("wrote", write_json("rest_stability.json", records))


if __name__ == "__main__":
    main()
