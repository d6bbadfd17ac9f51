"""Coulomb friction of walls and colliders: an elastic block (E = 1 MPa, ν = 0.3,
ρ = 1000) starts sliding at 2 m/s on the floor of the domain (floor="wall") or on a
plane collider 0.1 m above it (floor="collider", the domain's walls frictionless; with
belt=v the plane moves along itself at v, a conveyor, and the block's speed relative to
it is measured); the deceleration of its mass-averaged velocity, fitted while the
relative speed is above 0.3 m/s after 0.05 s, against μg. Reports μ_eff/μ for several
block heights, μ, contact types, resolution and jitter. Writes
benchmarks/out/wall_friction.json.

    python benchmarks/wall_friction.py [--floor wall|collider|both]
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

G = 9.81


def run(mu, height, walls="separate", dx=0.01, jitter=0.0, dim=2, speed=2.0, until=0.5,
        floor="wall", belt=0.0, threads=1):
    """A block 0.2 m long (in 3D 0.08 × 0.08 m) and `height` high sliding at `speed`
    relative to its floor: the domain's (floor="wall") or a plane collider at y = 0.1
    (floor="collider", moving along x at `belt`)."""
    base = 0.1 if floor == "collider" else 0.0
    if dim == 2:
        domain, lo, hi = ((0, 0), (3.0, 0.5)), (0.1, base), (0.3, base + height)
    else:
        domain, lo, hi = ((0, 0, 0), (1.0, 0.2, 0.3)), (0.1, 0.05, base), (0.18, 0.13, base + height)
    up = (0.0,) * (dim - 1) + (1.0,)
    sim = mlsrk.Simulation(dim, dx, domain, walls=walls, threads=threads,
                           wall_friction=mu if floor == "wall" else 0.0)
    if floor == "collider":
        sim.add_collider(mlsrk.Plane((0.0,) * (dim - 1) + (base,), up), contact=walls, friction=mu,
                         velocity=(belt,) + (0.0,) * (dim - 1))
    block = mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e6, poisson_ratio=0.3)
    sim.add(mlsrk.Box(lo, hi), block, velocity=(belt + speed,) + (0.0,) * (dim - 1), jitter=jitter)
    ts, vs = [], []
    t0 = time.perf_counter()
    while sim.time < until:
        sim.advance(sim.time + 0.02)
        ts.append(sim.time)
        vs.append(np.average(sim.velocities[:, 0], weights=sim.masses) - belt)
    ts, vs = np.array(ts), np.array(vs)
    sel = (ts > 0.05) & (vs > 0.3)
    decel = -np.polyfit(ts[sel], vs[sel], 1)[0]
    rec = dict(case="wall_friction", dim=dim, particles=sim.num_particles, steps=sim.steps, threads=1,
               wall_seconds=time.perf_counter() - t0, floor=floor, belt=belt, walls=walls, mu=mu,
               height=height, spacing=dx,
               jitter=jitter, metric="fitted deceleration / (mu g)", ratio=float(decel / (mu * G)),
               commit=commit())
    print(f"{dim}D {floor:8s} belt {belt} {walls:8s} μ {mu}  height {height}  dx {dx}  jitter {jitter}: "
          f"μ_eff/μ = {rec['ratio']:.3f}", flush=True)
    return rec


def cases(floor):
    """The wall cases; the collider's add the other μ at every height and a moving belt."""
    if floor == "wall":
        return [dict(mu=0.3, height=h) for h in (0.05, 0.1, 0.2)] + [
            dict(mu=0.2, height=0.05), dict(mu=0.4, height=0.05), dict(mu=0.3, height=0.1, walls="slip"),
            dict(mu=0.3, height=0.1, dx=0.005), dict(mu=0.3, height=0.1, jitter=0.3),
            dict(mu=0.3, height=0.05, dim=3, speed=1.0, until=0.25)]
    return [dict(mu=mu, height=h) for mu in (0.2, 0.3, 0.4) for h in (0.05, 0.1, 0.2)] + [
        dict(mu=0.3, height=0.1, walls="slip"), dict(mu=0.3, height=0.1, jitter=0.3),
        dict(mu=0.3, height=0.1, belt=-1.0), dict(mu=0.3, height=0.05, dim=3, speed=1.0, until=0.25)]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--floor", choices=("wall", "collider", "both"), default="both")
    args = ap.parse_args(argv)
    floors = ("wall", "collider") if args.floor == "both" else (args.floor,)
    records = [run(floor=f, **c) for f in floors for c in cases(f)]
    print("wrote", write_json("wall_friction.json", records))


if __name__ == "__main__":
    main()
