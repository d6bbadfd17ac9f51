"""Holding still (issue 12 item 2, docs/design.md §5): with the default fluid pressure, a
share of which comes from the number density (fluid_pressure="number_density"), a
compressed fluid lattice in a periodic box stays an equilibrium to round-off, where the
talk's rate-form pressure (fluid_pressure="galerkin") grows round-off into a flow that
releases the pressure; a resting water column keeps still (quick version of
benchmarks/resting_column.py, which runs 1e5 steps); a free water drop keeps Σ m u and
Σ x × m u to round-off."""
import importlib.util
import pathlib

import numpy as np
import pytest

import mlsrk

_here = pathlib.Path(__file__).parents[2] / "benchmarks"
_spec = importlib.util.spec_from_file_location("resting_column", _here / "resting_column.py")
resting_column = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(resting_column)

ND = {"fluid_pressure": "number_density"}  # the default, spelled out


def compressed_lattice(steps, dim=2, n=12, squeeze=0.99, **kw):
    """A perfect lattice of n^d particles at spacing squeeze·Δx in a periodic box
    (J ≈ squeeze^d), no gravity; returns (max speed / c, mean pressure start, end)."""
    dx, c = 0.01, 20.0
    L = n * dx * squeeze
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c)
    sim = mlsrk.Simulation(dim=dim, spacing=dx, domain=((0.0,) * dim, (L,) * dim),
                           periodic=[True] * dim, walls=None, gravity=[0.0] * dim, threads=1, **kw)
    g = (np.arange(n) + 0.5) * dx * squeeze
    pos = np.stack([a.ravel() for a in np.meshgrid(*([g] * dim), indexing="ij")], axis=1)
    sim.add_particles(pos, np.full(len(pos), dx ** dim), water)
    sim.F[:] = squeeze * np.eye(dim)  # the state's J: both pressures start from it
    sim.step()
    p0 = float(np.mean(sim.pressure))
    for _ in range(steps):
        sim.step()
    return float(np.linalg.norm(sim.velocities, axis=1).max() / c), p0, float(np.mean(sim.pressure))


def test_compressed_lattice_is_an_equilibrium_with_the_number_density_pressure():
    umax, p0, p1 = compressed_lattice(3000, **ND)
    print("number density:", umax, p0, p1)
    assert p0 > 0.01 * 1000.0 * 20.0 ** 2  # it is compressed: p ~ 2 % of K
    assert umax < 1e-12
    assert p1 == pytest.approx(p0, rel=1e-9)


def test_compressed_lattice_releases_its_pressure_with_the_rate_form():
    """The measured failure the number density cures: it must keep being measurable."""
    umax, p0, p1 = compressed_lattice(6000, n=16, fluid_pressure="galerkin")
    print("rate form:", umax, p0, p1)
    assert umax > 1e-4 and p1 < 0.9 * p0


def test_resting_column_holds_still():
    """10 × 20 particles, H = 0.4 m, 20 000 steps (5.7 s), defaults. Measured: max speed
    1.9e-5 √(gH) over the last tenth (5.5e-6 at 1e5 steps), 4.4e-5 Δx moved, pressure
    within 0.51 % (L2) of ρg(h_top − h). With the talk's rate-form pressure the column
    starts to churn after ~1e4 steps (1.7e-2 √(gH), 18 Δx at 1e5 steps)."""
    r = resting_column.run(2, 20, 20000, "default")
    print(r)
    assert r["error"] < 1e-4
    assert r["max_displacement_over_dx"] < 1e-3
    assert r["pressure_L2_error_end"] < 0.008


def test_free_water_drop_keeps_momentum_and_angular_momentum():
    dx = 0.01
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * 20.0 ** 2)
    sim = mlsrk.Simulation(dim=2, spacing=dx, gravity=[0.0, 0.0], walls=None, threads=1, **ND)
    sim.add(mlsrk.Sphere((0.0, 0.0), 0.08), water, jitter=0.1, seed=2)
    r = sim.positions - sim.positions.mean(axis=0)
    sim.velocities[:] = np.stack([-3.0 * r[:, 1] + 0.2, 3.0 * r[:, 0] - 0.1], axis=1)
    P0, L0 = sim.momentum(), float(sim.angular_momentum(origin=np.zeros(2)))
    scale = float((sim.masses[:, None] * np.abs(sim.velocities)).sum())
    for _ in range(300):
        sim.step()
    dP = float(np.abs(sim.momentum() - P0).max() / scale)
    dL = abs(float(sim.angular_momentum(origin=np.zeros(2))) - L0) / abs(L0)
    print(dP, dL)
    assert dP < 1e-12 and dL < 1e-12
