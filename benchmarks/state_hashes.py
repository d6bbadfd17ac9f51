"""Bit-identity check for refactors: a hash of every built-in scene's positions and
velocities after a fixed number of steps (2D scenes at resolution 0.5 for 120 steps, the
two smallest 3D scenes at 0.35 for 40), and of six scenes with time_integration =
"implicit" (30 steps). Run it under two builds and diff the output; equal lines mean the
same bits. 1 thread, about 3 minutes.

    python benchmarks/state_hashes.py > before.txt   # on the old build
    python benchmarks/state_hashes.py > after.txt    # on the new one
    diff before.txt after.txt
"""
import hashlib

import numpy as np

from mlsrk import scenes

THREE_D = ("elastic_into_fluid_3d", "snowball_3d")
IMPLICIT = ("default", "snowball", "elastic_block_drop", "mixture_dam_break", "clay_impact",
            "sand_column_collapse")


def state_hash(sim) -> str:
    h = hashlib.sha1()
    for a in (sim.positions, sim.velocities):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:16]


def run(name: str, steps: int, resolution: float, **solver) -> str:
    scene = scenes.load(name)
    scene.solver.update(solver)
    sim = scene.build(resolution=resolution, threads=1)
    for _ in range(steps):
        sim.step()
    return state_hash(sim)


def main() -> None:
    for name in scenes.names():
        if name.endswith("_3d") and name not in THREE_D:
            continue
        three_d = name.endswith("_3d")
        print(name, run(name, 40 if three_d else 120, 0.35 if three_d else 0.5), flush=True)
    for name in IMPLICIT:
        print(name, "implicit", run(name, 30, 0.5, time_integration="implicit"), flush=True)


if __name__ == "__main__":
    main()
