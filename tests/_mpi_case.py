"""Runs a built-in scene for tests/test_mpi.py: on one process, or over the MPI processes it
was started with (`mpiexec -n P python _mpi_case.py ... mpi`). Rank 0 writes the state in id
order to an .npz file.

usage: _mpi_case.py SCENE RESOLUTION UNTIL OUT.npz [mpi] [key=value solver overrides...]
UNTIL = "diverge": steps at 50 times the stable Δt until a DivergenceError, whose message
(and, on one process, the ids of the non-finite particles) is saved instead."""
import sys

import numpy as np

import mlsrk
from mlsrk import scenes


def main(argv):
    name, resolution, until, out = argv[1], float(argv[2]), argv[3], argv[4]
    rest = argv[5:]
    comm = None
    if rest and rest[0] == "mpi":
        from mpi4py import MPI
        comm = MPI.COMM_WORLD
        rest = rest[1:]
    scene = scenes.load(name)
    threads = 1
    for item in rest:  # solver keys, domain.KEY (walls, wall_friction), or threads
        key, value = item.split("=")
        if key == "threads":
            threads = int(value)
        elif key.startswith("domain."):
            key = key[len("domain."):]
            scene.domain[key] = value if key == "walls" else float(value)
        else:
            try:
                scene.solver[key] = float(value)
            except ValueError:  # time_integration=implicit
                scene.solver[key] = value
    sim = scene.build(resolution=resolution, threads=threads, comm=comm)
    if threads > 1:
        mlsrk._core.set_parallel_thresholds(1, 1)  # thread every loop, even at this size
    if until == "diverge":
        dt = 50 * sim.stable_dt()
        try:
            for _ in range(500):
                sim.step(dt=dt)
        except mlsrk.DivergenceError as e:
            bad = ~(np.isfinite(sim.positions).all(axis=1) & np.isfinite(sim.velocities).all(axis=1))
            if sim.is_root:
                np.savez(out, message=str(e), bad_ids=sim.ids[bad], size=sim.num_particles)
        return
    until = float(until)
    half = 0.5 * until
    sim.advance(half)  # two advance() calls: scatter and gather in between
    sim.advance(until)
    if sim.is_root:
        order = np.argsort(sim.ids, kind="stable")
        np.savez(out, ids=sim.ids[order], positions=sim.positions[order],
                 velocities=sim.velocities[order], F=sim.F[order], pressure=np.asarray(sim.pressure)[order],
                 time=sim.time, steps=sim.steps,
                 stats=str(getattr(sim._solver, "stats", {})))


if __name__ == "__main__":
    main(sys.argv)
