"""Work thresholds (parallel.hpp, issue 13): a loop below its threshold runs serially, and
the result is the same bits as with every loop in parallel and as with one thread, for a
2D and a 3D water column (2D above the row threshold, so both paths really run), and the
wait policy set from Python before the OpenMP runtime starts."""

import os
import subprocess
import sys

import numpy as np
import pytest

import mlsrk
from mlsrk import _core


def column(dim, cells, threads):
    H, W = 0.2, 0.1
    dx = W / cells
    c = 10 * np.sqrt(2 * 9.81 * H)
    lo, hi = (0,) * dim, (W,) * (dim - 1) + (3 * H,)
    sim = mlsrk.Simulation(dim=dim, spacing=dx, domain=(lo, hi), threads=threads)
    sim.add(mlsrk.Box(lo, (W,) * (dim - 1) + (H,)), mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c))
    sim.set_hydrostatic()
    return sim


def run(dim, cells, threads, thresholds, steps):
    saved = _core.get_parallel_thresholds()
    _core.set_parallel_thresholds(*thresholds)
    try:
        sim = column(dim, cells, threads)
        for _ in range(steps):
            sim.step()
        order = np.argsort(sim.ids)
        return sim.positions[order].copy(), sim.velocities[order].copy(), sim.num_particles
    finally:
        _core.set_parallel_thresholds(*saved)
        mlsrk.set_num_threads(os.cpu_count() or 1)


@pytest.mark.skipif(not _core.has_openmp or (os.cpu_count() or 1) < 2, reason="needs OpenMP and 2 cores")
@pytest.mark.parametrize("dim,cells,steps", [(2, 48, 8), (3, 6, 8)])
def test_serial_below_threshold_same_bits_as_parallel(dim, cells, steps):
    default = _core.get_parallel_thresholds()
    one = run(dim, cells, 1, default, steps)
    parallel = run(dim, cells, 2, (0, 0), steps)  # every loop forks
    mixed = run(dim, cells, 2, default, steps)    # small loops serial, gathers parallel in 2D
    n = one[2]
    print(f"dim {dim}: {n} particles, default thresholds {default}")
    for name, r in (("all parallel", parallel), ("default thresholds", mixed)):
        assert np.array_equal(one[0], r[0]), f"dim {dim}, {name}: positions differ from 1 thread"
        assert np.array_equal(one[1], r[1]), f"dim {dim}, {name}: velocities differ from 1 thread"


def test_thresholds_are_validated():
    with pytest.raises(ValueError, match="thresholds"):
        _core.set_parallel_thresholds(-1, 0)


def test_wait_policy_is_set_before_the_runtime_starts():
    code = "import os, mlsrk; print(os.environ.get('GOMP_SPINCOUNT'), os.environ.get('OMP_WAIT_POLICY'))"
    env = {k: v for k, v in os.environ.items() if k not in ("GOMP_SPINCOUNT", "OMP_WAIT_POLICY")}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == [mlsrk._openmp_env.SPIN_COUNT, "None"]
    # A user's own setting is left alone.
    env["OMP_WAIT_POLICY"] = "ACTIVE"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["None", "ACTIVE"]


@pytest.mark.skipif(not _core.has_openmp or (os.cpu_count() or 1) < 2, reason="needs OpenMP and 2 cores")
def test_sand_grain_contact_same_bits_with_threads():
    """The grain contact's loops (spring, dashpot, loose grains; grain_contact.hpp) on a
    jittered sand column whose pairs start within 0.8 Δx: one thread and two with every
    loop forked give the same bits."""
    def sand(threads, thresholds):
        saved = _core.get_parallel_thresholds()
        _core.set_parallel_thresholds(*thresholds)
        try:
            sim = mlsrk.Simulation(dim=2, spacing=0.005, domain=((0, 0), (0.3, 0.2)), walls="sticky",
                                   threads=threads)
            sim.add(mlsrk.Box((0, 0), (0.1, 0.1)), mlsrk.Sand(), jitter=0.2, seed=5)
            for _ in range(30):
                sim.step()
            order = np.argsort(sim.ids)
            return sim.positions[order].copy(), sim.velocities[order].copy()
        finally:
            _core.set_parallel_thresholds(*saved)
            mlsrk.set_num_threads(os.cpu_count() or 1)
    one = sand(1, _core.get_parallel_thresholds())
    two = sand(2, (0, 0))
    assert np.array_equal(one[0], two[0]) and np.array_equal(one[1], two[1])
