"""Coulomb wall friction: an elastic block (E = 1 MPa, ν = 0.3, ρ = 1000) starts sliding
on the floor at 2 m/s; the deceleration of its mass-averaged velocity, fitted while it
is above 0.3 m/s after 0.05 s, against μg. Reports μ_eff/μ for several block heights,
μ, contact types, resolution and jitter. Writes benchmarks/out/wall_friction.json.

    python benchmarks/wall_friction.py
"""

from __future__ import annotations

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

import mlsrk  # noqa: E402
from _common import commit, write_json  # noqa: E402

G = 9.81


def run(mu, height, walls="separate", dx=0.01, jitter=0.0, dim=2, speed=2.0, until=0.5):
    """A block 0.2 m long (in 3D 0.08 × 0.08 m) and `height` high sliding at `speed`."""
    if dim == 2:
        domain, lo, hi = ((0, 0), (3.0, 0.5)), (0.1, 0.0), (0.3, height)
    else:
        domain, lo, hi = ((0, 0, 0), (1.0, 0.2, 0.3)), (0.1, 0.05, 0.0), (0.18, 0.13, height)
    sim = mlsrk.Simulation(dim, dx, domain, walls=walls, wall_friction=mu, threads=1)
    block = mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e6, poisson_ratio=0.3)
    sim.add(mlsrk.Box(lo, hi), block, velocity=(speed,) + (0.0,) * (dim - 1), jitter=jitter)
    ts, vs = [], []
    t0 = time.perf_counter()
    while sim.time < until:
        sim.advance(sim.time + 0.02)
        ts.append(sim.time)
        vs.append(np.average(sim.velocities[:, 0], weights=sim.masses))
    ts, vs = np.array(ts), np.array(vs)
    sel = (ts > 0.05) & (vs > 0.3)
    decel = -np.polyfit(ts[sel], vs[sel], 1)[0]
    rec = dict(case="wall_friction", dim=dim, particles=sim.num_particles, steps=sim.steps, threads=1,
               wall_seconds=time.perf_counter() - t0, walls=walls, mu=mu, height=height, spacing=dx,
               jitter=jitter, metric="fitted deceleration / (mu g)", ratio=float(decel / (mu * G)),
               commit=commit())
    print(f"{dim}D walls {walls:8s} μ {mu}  height {height}  dx {dx}  jitter {jitter}: "
          f"μ_eff/μ = {rec['ratio']:.3f}", flush=True)
    return rec


def main():
    records = [run(0.3, h) for h in (0.05, 0.1, 0.2)]
    records += [run(0.2, 0.05), run(0.4, 0.05), run(0.3, 0.1, walls="slip"),
                run(0.3, 0.1, dx=0.005), run(0.3, 0.1, jitter=0.3),
                run(0.3, 0.05, dim=3, speed=1.0, until=0.25)]
    print("wrote", write_json("wall_friction.json", records))


if __name__ == "__main__":
    main()
