"""Runs a built-in scene for tests/test_mpi.py: on one process, or over the MPI processes it
was started with (`mpiexec -n P python _mpi_case.py ... mpi`). Rank 0 writes the state in id
order to an .npz file.

usage: _mpi_case.py SCENE RESOLUTION UNTIL OUT.npz [mpi] [key=value solver overrides...]"""
import sys

import numpy as np

import mlsrk
from mlsrk import scenes


def main(argv):
    name, resolution, until, out = argv[1], float(argv[2]), float(argv[3]), argv[4]
    rest = argv[5:]
    comm = None
    if rest and rest[0] == "mpi":
        from mpi4py import MPI
        comm = MPI.COMM_WORLD
        rest = rest[1:]
    scene = scenes.load(name)
    for item in rest:
        key, value = item.split("=")
        scene.solver[key] = float(value)
    sim = scene.build(resolution=resolution, threads=1, comm=comm)
    half = 0.5 * until
    sim.advance(half)  # two advance() calls: scatter and gather in between
    sim.advance(until)
    if sim.is_root:
        order = np.argsort(sim.ids, kind="stable")
        np.savez(out, ids=sim.ids[order], positions=sim.positions[order],
                 velocities=sim.velocities[order], pressure=np.asarray(sim.pressure)[order],
                 time=sim.time, steps=sim.steps,
                 stats=str(getattr(sim._solver, "stats", {})))


if __name__ == "__main__":
    main(sys.argv)
