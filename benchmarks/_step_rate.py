"""Child of benchmarks/speed_ratio.py: particle-steps per second of the dam-break column of
solver_throughput.py for one (dim, particles, threads), printed as one JSON line. Runs
under whichever mlsrk build the parent put first on the path.

    python benchmarks/_step_rate.py DIM PARTICLES THREADS SECONDS [KEY=VALUE ...]

KEY=VALUE pairs are Simulation options (JSON values), e.g. reorder_interval=1.
"""

from __future__ import annotations

import json
import os
import resource
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from solver_throughput import dam_break_scene  # noqa: E402


def main() -> None:
    dim, n, threads, seconds = int(sys.argv[1]), int(float(sys.argv[2])), int(sys.argv[3]), float(sys.argv[4])
    options = {k: json.loads(v) for k, v in (a.split("=", 1) for a in sys.argv[5:])}
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    sim = dam_break_scene(dim, n, threads, **options)
    sim.step()  # first neighbor build, allocations
    sim.reset_timings()
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds or steps < 3:
        sim.step()
        steps += 1
    wall = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    print(json.dumps({
        "dim": dim, "particles": sim.num_particles, "threads": sim.threads, "steps": steps,
        "wall_seconds": wall, "particle_steps_per_second": steps * sim.num_particles / wall,
        "seconds_per_particle_step": wall / (steps * sim.num_particles),
        "peak_rss_bytes_per_particle": (rss - rss0) / sim.num_particles,
        "timings": {k: v / steps for k, v in sim.timings.items() if v > 0},  # s per step
    }))


if __name__ == "__main__":
    main()
