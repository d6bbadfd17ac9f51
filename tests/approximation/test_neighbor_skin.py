"""Neighbor lists with a skin (neighbor_skin.hpp, issue 13): the lists filtered from the
skin's candidates are a fresh build's, so a run gives the same bits with any skin as without
one, in 2D and 3D, with walls (their images renumbered every step), a moving collider, an
elastic body on sticky walls, sand and an implicit step; the candidates are reused (fewer
builds than steps) and rebuilt when particles move beyond half the skin; a skin is the
same bits with 1 and 2 threads; out-of-range skins are refused."""

import os

import numpy as np
import pytest

import mlsrk
from mlsrk import _core


def scene(kind, dim, skin, threads=None):
    dx = 0.02 if dim == 3 else 0.01
    W, H = (0.12, 0.12) if dim == 3 else (0.2, 0.2)
    lo, hi = (0,) * dim, (3 * W,) * (dim - 1) + (2 * H,)
    extra = {"time_integration": "implicit"} if kind == "implicit" else {}
    walls = "sticky" if kind == "elastic" else "separate"
    sim = mlsrk.Simulation(dim=dim, spacing=dx, domain=(lo, hi), walls=walls, neighbor_skin=skin,
                           threads=threads, **extra)
    block = mlsrk.Box(lo, (W,) * (dim - 1) + (H,))
    if kind == "elastic":
        sim.add(block, mlsrk.NeoHookean(density=1000.0, youngs_modulus=2e5, poisson_ratio=0.3))
    elif kind == "sand":
        sim.add(block, mlsrk.Sand(density=1500.0, youngs_modulus=1e6, poisson_ratio=0.3, friction_angle=30.0))
    else:
        c = 10 * np.sqrt(2 * 9.81 * H)
        sim.add(block, mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c))
        sim.set_hydrostatic()
    if kind == "collider":
        center = (W + 0.3 * H + 2 * dx,) + (0.5 * W,) * (dim - 2) + (0.5 * H,)
        sim.add_collider(mlsrk.Sphere(center, 0.3 * H), contact="slip", velocity=(-0.5,) + (0.0,) * (dim - 1))
    return sim


def state(sim):
    order = np.argsort(sim.ids)
    return sim.positions[order].copy(), sim.velocities[order].copy()


CASES = [("fluid", 2), ("collider", 2), ("elastic", 2), ("sand", 2), ("implicit", 2),
         ("fluid", 3), ("collider", 3)]


@pytest.mark.parametrize("kind,dim", CASES)
def test_skin_gives_the_same_bits_as_fresh_lists(kind, dim):
    steps = 60  # past a reordering (reorder_interval 50)
    runs = {}
    for skin in (0.0, 0.2, 0.6):
        sim = scene(kind, dim, skin)
        for _ in range(steps):
            sim.step()
        runs[skin] = (state(sim), sim._solver.neighbor_builds, sim._solver.neighbor_reuses, sim.num_particles,
                      sim._solver.ghost_count)
    (x0, u0), builds0, reuses0, n, ghosts = runs[0.0]
    print(f"{kind} {dim}D: {n} particles, {ghosts} wall images; builds/reuses "
          + ", ".join(f"skin {s}: {b}/{r}" for s, (_, b, r, _, _) in runs.items()))
    assert ghosts > 0
    assert builds0 == steps and reuses0 == 0
    for skin in (0.2, 0.6):
        (x, u), builds, reuses, _, _ = runs[skin]
        assert np.array_equal(x, x0), f"{kind} {dim}D skin {skin}: positions differ from no skin"
        assert np.array_equal(u, u0), f"{kind} {dim}D skin {skin}: velocities differ from no skin"
        assert builds + reuses == steps
        assert reuses > 0, f"{kind} {dim}D skin {skin}: the candidates were never reused"
        assert builds >= 2, f"{kind} {dim}D skin {skin}: never rebuilt (the reordering at step 50 must)"
    # A larger skin is reused longer.
    assert runs[0.6][1] <= runs[0.2][1]


def test_moving_beyond_half_the_skin_rebuilds():
    sim = scene("fluid", 2, 0.2)
    sim.step()
    s = sim._solver
    builds = s.neighbor_builds
    sim.step()
    assert s.neighbor_builds == builds and s.neighbor_reuses == 1  # nothing moved far: reused
    half = 0.5 * 0.2 * 2 * sim.spacing  # half the skin of the support 2a (a = Δx)
    x = sim.positions  # a view of the state
    i = int(np.argmin(np.abs(x[:, 0] - 0.1) + np.abs(x[:, 1] - 0.1)))  # inside, away from walls
    x[i, 0] += 1.5 * half
    sim.step()
    assert s.neighbor_builds == builds + 1, "a move of 1.5 half skins did not rebuild"


@pytest.mark.skipif(not _core.has_openmp or (os.cpu_count() or 1) < 2, reason="needs OpenMP and 2 cores")
@pytest.mark.parametrize("dim", [2, 3])
def test_skin_same_bits_for_thread_counts(dim):
    saved = _core.get_parallel_thresholds()
    out = []
    try:
        _core.set_parallel_thresholds(0, 0)  # every loop forks, also the skin's filter
        for threads in (1, 2):
            sim = scene("collider", dim, 0.2, threads=threads)
            for _ in range(30):
                sim.step()
            out.append(state(sim))
    finally:
        _core.set_parallel_thresholds(*saved)
        mlsrk.set_num_threads(os.cpu_count() or 1)
    assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])


@pytest.mark.parametrize("skin", [-0.1, 1.5, float("nan")])
def test_skin_out_of_range_is_refused(skin):
    with pytest.raises(ValueError, match="neighbor_skin"):
        mlsrk.Simulation(dim=2, spacing=0.01, neighbor_skin=skin)
