"""A floating block (issue 12; README Limitations): Archimedes, approached from both sides.

A NeoHookean block of ρ_s = 500 kg/m³, 0.16 × 0.08 m (E = 1 MPa), in a 2D tank of water
0.2 m deep and 0.6 m wide (separating walls), settles under a velocity damping of 5 /s.
It should float with a draft d = ρ_s/ρ_w × 0.08 = 0.040 m below the far free surface. The
block starts already sunk to `start` (the water around it removed), so that the water is in
contact from the first step (start 0: placed on the surface, as a user would): from 0.02 m it has to sink, from 0.06 m it has to rise, and at
0.04 it starts in balance. A static error shows as the same final draft from both sides; a
draft that depends on the start is a static friction of the scheme (a band of rest states).

The draft is measured from the block's lowest row (minus half a spacing) to the mean top
of the far water (|x − 0.3| > 0.15, plus half a spacing).

    python benchmarks/floating_block.py [--spacings 0.01] [--starts 0 0.02 0.04 0.06]
        [--time 4] [--options '{"fluid_pressure": "galerkin"}']
Prints one line per run and time, writes benchmarks/out/floating_block.json.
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

WIDTH, DEPTH, BLOCK_W, BLOCK_H, RHO_S = 0.6, 0.2, 0.16, 0.08, 500.0
EXPECTED = RHO_S / 1000.0 * BLOCK_H


def build(dx, start, options):
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (WIDTH, 0.4)), walls="separate",
                           damping=options.pop("damping", 5.0), **options)
    x0, x1 = 0.5 * (WIDTH - BLOCK_W), 0.5 * (WIDTH + BLOCK_W)
    pool = mlsrk.Box((0, 0), (WIDTH, DEPTH))
    if start > 0:
        pool = mlsrk.Difference(pool, mlsrk.Box((x0, DEPTH - start), (x1, DEPTH)))
    sim.add(pool, mlsrk.Fluid(density=1000.0, bulk_modulus=1e6, viscosity=1e-3))
    sim.set_hydrostatic()
    sim.add(mlsrk.Box((x0, DEPTH - start), (x1, DEPTH - start + BLOCK_H)),
            mlsrk.NeoHookean(density=RHO_S, youngs_modulus=1e6, poisson_ratio=0.3))
    return sim


def draft(sim, dx):
    x, mid = sim.positions, sim.material_ids
    block, water = x[mid == 1], x[mid == 0]
    bottom = np.sort(block[:, 1])[: int(round(BLOCK_W / dx))].mean() - 0.5 * dx
    far = water[np.abs(water[:, 0] - 0.5 * WIDTH) > 0.15]
    level = np.sort(far[:, 1])[-int(round(0.3 / dx)):].mean() + 0.5 * dx
    return float(level - bottom)


def run(dx, start, options, end):
    sim = build(dx, start, dict(options))
    t0, out = time.perf_counter(), []
    for t in np.arange(1.0, end + 1e-9, 1.0):
        sim.advance(t)
        out.append({"spacing": dx, "start": start, "time": float(t), "draft": draft(sim, dx),
                    "max_speed": float(np.linalg.norm(sim.velocities, axis=1).max()),
                    "steps": sim.steps, "wall_seconds": time.perf_counter() - t0})
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--spacings", type=float, nargs="+", default=[0.01])
    ap.add_argument("--starts", type=float, nargs="+", default=[0.0, 0.02, 0.04, 0.06])
    ap.add_argument("--time", type=float, default=4.0)
    ap.add_argument("--options", default="{}", help="mlsrk.Simulation options, as JSON")
    ap.add_argument("--out", default="floating_block.json")
    args = ap.parse_args(argv)
    options, rev, records = json.loads(args.options), commit(), []
    for dx in args.spacings:
        for start in args.starts:
            for r in run(dx, start, options, args.time):
                r.update(options=options, commit=rev, expected=EXPECTED)
                records.append(r)
            print(f"dx {dx:g}, start {start:.3f} m, {options}: draft at 1..{args.time:g} s "
                  f"{[round(r['draft'], 4) for r in records[-int(args.time):]]} m (expected "
                  f"{EXPECTED:.3f}, final {100 * (records[-1]['draft'] / EXPECTED - 1):+.1f} %), "
                  f"max speed {records[-1]['max_speed']:.1e} m/s, {records[-1]['wall_seconds']:.0f} s", flush=True)
    print("wrote", write_json(args.out, records))


if __name__ == "__main__":
    main()
