"""The memory model that refuses too-large scenes before allocating
(Simulation._bytes_per_particle) against what a run really takes: the peak RSS growth per
particle of a fresh process that builds a block and steps it. The model must not
underestimate (a scene it admits could then be killed by the kernel), and must not be so
high that it refuses scenes that fit (within 1.6× of the measurement)."""

import json
import os
import subprocess
import sys

import pytest

CODE = r"""
import json, sys
import mlsrk

def status(key):  # this process's own memory (ru_maxrss would carry the parent's peak over exec)
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) * 1024 for line in f if line.startswith(key + ":"))

dim, n = int(sys.argv[1]), int(sys.argv[2])
side = round(n ** (1.0 / dim))
dx = 1.0 / side
rss0 = status("VmRSS")
lo, hi = (0.0,) * dim, (1.0,) * (dim - 1) + (1.5,)
sim = mlsrk.Simulation(dim=dim, spacing=dx, domain=(lo, hi), threads=1)
sim.add(mlsrk.Box(lo, (1.0,) * dim), mlsrk.Fluid(density=1000.0, bulk_modulus=1e5))
for _ in range(3):
    sim.step()
rss = status("VmHWM")
print(json.dumps({"measured": (rss - rss0) / sim.num_particles,
                  "model": sim._bytes_per_particle() - mlsrk.simulation._STATE_BYTES[dim]}))
"""


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="needs Linux's /proc")
@pytest.mark.parametrize("dim,n", [(2, 200_000), (3, 125_000)])
def test_memory_model_bounds_a_run(dim, n):
    out = subprocess.run([sys.executable, "-c", CODE, str(dim), str(n)], capture_output=True,
                         text=True, check=True, env={"OMP_NUM_THREADS": "1", "PATH": ""}).stdout
    r = json.loads(out.strip().splitlines()[-1])
    print(dim, n, r)
    assert r["measured"] <= r["model"] <= 1.6 * r["measured"]
