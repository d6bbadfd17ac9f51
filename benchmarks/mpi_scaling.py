"""Strong scaling of one simulation over MPI processes (mlsrk.distributed, issue 18) and
the communication volume per step against particles per process.

Case: a 2D dam break (a square water column, hydrostatic, in a tank twice as wide) of N
particles, one thread per process. For each process count P the same steps are timed
inside one advance() call (after one warm-up step), so the figure includes everything a
distributed step costs: migration, the thick-halo copy, loading the rows into each
process's core solver, the global reductions, and the step itself. The one-time scatter
and the per-frame gather are timed apart.

    python benchmarks/mpi_scaling.py                      # 1e6 particles, P = 1, 2
    python benchmarks/mpi_scaling.py --particles 1e5 --steps 20
    python benchmarks/mpi_scaling.py --volume-only        # halo bytes vs particles/process

Prints and writes benchmarks/out/mpi_scaling.json (case, dim, particles, steps, threads,
processes, wall seconds, speedup as a ratio measured in the same run)."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)


def build(n: int, comm):
    import mlsrk

    side = int(round(n ** 0.5))
    dx = 1.0 / side
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0.0, 0.0), (2.0, 1.2)), threads=1,
                           comm=comm)
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=7.85e5, viscosity=1e-3)
    sim.add(mlsrk.Box((0.0, 0.0), (1.0, 1.0)), water)
    sim.set_hydrostatic()
    return sim


def worker(args):
    comm = None
    if args.mpi:
        from mpi4py import MPI
        comm = MPI.COMM_WORLD
    t0 = time.perf_counter()
    sim = build(int(args.particles), comm)
    t_build = time.perf_counter() - t0
    sim.step()  # warm-up: a first step (number-density references, the first scatter)
    dt = sim.last_dt
    sim.reset_timings()  # and the distributed counters
    t0, c0 = time.perf_counter(), time.process_time()
    sim.advance(sim.time + (args.steps - 0.5) * dt)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    steps = sim.steps - 1
    import os as _os
    rec = {"particles": sim.num_particles, "steps": steps, "wall_seconds": wall, "cpu_seconds": cpu,
           "build_seconds": t_build, "load_average": _os.getloadavg()[0]}
    s = getattr(sim._solver, "stats", None)
    rec["timings"] = dict(sim.timings)  # seconds per pass over the run (a process's own passes below)
    if s is not None:
        from mpi4py import MPI
        # per process: the halo rows and bytes one step copies in, and its own rows; the
        # seconds of each core pass on its own piece
        mine = {k: v for k, v in s.items()}
        mine["pass_seconds"] = dict(sim.timings)
        rec["per_process"] = comm.gather(mine, root=0)
        if comm.Get_rank() != 0:
            return
    print(json.dumps(rec), flush=True)


def run(P: int, particles: float, steps: int, mpiexec: str) -> dict:
    cmd = [sys.executable, __file__, "--worker", "--particles", str(particles), "--steps", str(steps)]
    if P > 1:
        cmd = [mpiexec, "-n", str(P), *cmd, "--mpi"]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    out = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(out.stderr[-2000:])
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", type=float, default=1e6)
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("--repeat", type=int, default=2, help="alternate P = 1, 2 this many times")
    ap.add_argument("--volume-only", action="store_true")
    ap.add_argument("--worker", action="store_true")
    ap.add_argument("--mpi", action="store_true")
    args = ap.parse_args()
    if args.worker:
        return worker(args)

    import shutil
    from _common import write_json
    from _git import revision

    mpiexec = shutil.which("mpiexec", path=os.path.dirname(sys.executable) + os.pathsep +
                           os.environ.get("PATH", ""))
    records = []
    # communication volume per step against particles per process (P = 2, a few steps)
    for n in (1e4, 1e5, 1e6) if args.volume_only else (1e4, 1e5):
        r = run(2, n, 3, mpiexec)
        for rank, s in enumerate(r["per_process"]):
            per_step = s["halo_bytes"] / max(s["steps"], 1)
            owned = s["owned_rows"] / max(s["steps"], 1)
            halo = s["halo_rows"] / max(s["steps"], 1)
            rec = {"case": "volume", "dim": 2, "particles": r["particles"], "processes": 2,
                   "rank": rank, "owned_per_process": owned, "halo_rows_per_step": halo,
                   "halo_bytes_per_step": per_step, "halo_fraction": halo / owned,
                   "commit": revision()}
            print(f"volume: N = {r['particles']:.3g}, rank {rank}: {owned:.0f} owned, halo "
                  f"{halo:.0f} rows = {per_step / 1e6:.2f} MB per step ({halo / owned:.3f} of "
                  f"the owned rows)")
            records.append(rec)
    if not args.volume_only:
        walls = {1: [], 2: []}
        for _ in range(args.repeat):
            for P in (1, 2):
                r = run(P, args.particles, args.steps, mpiexec)
                per_step = r["wall_seconds"] / r["steps"]
                extra = ""
                if P > 1:
                    # the steps alone (migration, halo, core step with its reductions), the
                    # slowest process; the advance() call also scatters and gathers once
                    steady = max((s["exchange_seconds"] + s["step_seconds"]) / s["steps"]
                                 for s in r["per_process"])
                    s0 = r["per_process"][0]
                    extra = (f" ({steady:.3f} s/step in the steps: exchange "
                             f"{s0['exchange_seconds'] / s0['steps']:.3f}, core step "
                             f"{s0['step_seconds'] / s0['steps']:.3f} on rank 0; the rest is the "
                             f"advance() call's scatter and gather)")
                    r["steady_seconds_per_step"] = steady
                    # work per process: CPU time of the steps less the CPU time in MPI calls
                    # (MPICH polls while it waits), the slowest process
                    work = max((s["cpu_seconds"] - s["mpi_cpu_seconds"]) / s["steps"]
                               for s in r["per_process"])
                    share = min(s["cpu_seconds"] / max(s["step_seconds"] + s["exchange_seconds"], 1e-12)
                                for s in r["per_process"])
                    r["cpu_share"] = share
                    extra += (f"; CPU work {work:.3f} s/step (slowest process, MPI waits "
                              f"excluded); each process ran {share:.2f} of the wall time")
                else:
                    work = r["cpu_seconds"] / r["steps"]
                    r["cpu_share"] = r["cpu_seconds"] / r["wall_seconds"]
                    extra = f"; CPU {work:.3f} s/step, ran {r['cpu_share']:.2f} of the wall time"
                r["work_seconds_per_step"] = work
                walls[P].append((per_step, r.get("steady_seconds_per_step", per_step), work))
                print(f"scaling: N = {r['particles']:.3g}, P = {P}: {per_step:.3f} s/step over "
                      f"{r['steps']} steps in one advance(){extra}; load average "
                      f"{r['load_average']:.1f}", flush=True)
                records.append({"case": "strong_scaling", "dim": 2, "particles": r["particles"],
                                "steps": r["steps"], "threads": 1, "processes": P,
                                "wall_seconds": r["wall_seconds"], "seconds_per_step":
                                r["wall_seconds"] / r["steps"], "detail": r.get("per_process"),
                                "timings": r.get("timings"),
                                "cpu_share": r.get("cpu_share"), "load_average": r["load_average"],
                                "work_seconds_per_step": r["work_seconds_per_step"],
                                "commit": revision()})
        best = {P: min(v[0] for v in vs) for P, vs in walls.items()}
        steady = {P: min(v[1] for v in vs) for P, vs in walls.items()}
        work = {P: min(v[2] for v in vs) for P, vs in walls.items()}
        speedup, speedup_steps = best[1] / best[2], steady[1] / steady[2]
        speedup_work = work[1] / work[2]
        print(f"strong scaling 1 -> 2 processes at N = {args.particles:.3g}, 1 thread each "
              f"(best of {args.repeat}): wall {speedup:.2f} for the advance() call "
              f"({best[1]:.3f} / {best[2]:.3f} s per step), {speedup_steps:.2f} for the steps "
              f"alone ({steady[1]:.3f} / {steady[2]:.3f}); CPU work {speedup_work:.2f} "
              f"({work[1]:.3f} / {work[2]:.3f})")
        records.append({"case": "speedup", "dim": 2, "particles": args.particles, "threads": 1,
                        "steps": args.steps, "error_metric": "speedup_1_to_2", "value": speedup,
                        "speedup_steps_alone": speedup_steps, "speedup_cpu_work": speedup_work,
                        "commit": revision()})
    path = write_json("mpi_scaling.json" if not args.volume_only else "mpi_volume.json", records)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
