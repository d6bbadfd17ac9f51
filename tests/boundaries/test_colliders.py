"""Walls and colliders: Coulomb friction decelerates a sliding block at about μg on the
floor and on a (moving) plane collider, a disc rolls down a slope without slipping or
slides when μ < tanθ/3, obstacles are not penetrated, moving colliders carry their
prescribed velocity."""

import math

import numpy as np
import pytest

import importlib.util
import pathlib

import mlsrk

_spec = importlib.util.spec_from_file_location(
    "wall_friction", pathlib.Path(__file__).parents[2] / "benchmarks" / "wall_friction.py")
wall_friction = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(wall_friction)
_spec = importlib.util.spec_from_file_location(
    "rolling", pathlib.Path(__file__).parents[2] / "benchmarks" / "rolling.py")
rolling = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rolling)


@pytest.mark.parametrize("mu,height", [(0.3, 0.05), (0.3, 0.1), (0.3, 0.2), (0.2, 0.05), (0.4, 0.05)])
def test_sliding_block_decelerates_at_mu_g(mu, height):
    """Coulomb per contact patch: an elastic block of 5, 10 or 20 rows sliding at 2 m/s on
    the floor slows at μg (fitted while faster than 0.3 m/s after 0.05 s). Measured within
    0.2 % (benchmarks/wall_friction.py); per particle and rectified, the friction used to
    give 0.52–2.6 μg depending on the height."""
    rec = wall_friction.run(mu, height)
    assert abs(rec["ratio"] - 1.0) < 0.02


def test_sliding_block_decelerates_at_mu_g_3d():
    """The same in 3D: a 8 × 8 × 5 block sliding at 1 m/s (1.0003 μg measured)."""
    rec = wall_friction.run(0.3, 0.05, dim=3, speed=1.0, until=0.25)
    assert abs(rec["ratio"] - 1.0) < 0.02


@pytest.mark.parametrize("mu,height,belt", [(0.2, 0.05, 0.0), (0.3, 0.1, 0.0), (0.4, 0.2, 0.0),
                                             (0.3, 0.05, -1.0)])
def test_block_on_a_plane_collider_decelerates_at_mu_g(mu, height, belt):
    """The same on a plane collider (one implementation with the walls): μg within
    0.2 % measured, and on a collider moving along itself at `belt` (a conveyor) the
    block's speed relative to it. With J_n summed over the contact particles alone, the
    collider's friction was 0.4 / 0.2 / 0.1 μg for 5 / 10 / 20 rows."""
    rec = wall_friction.run(mu, height, floor="collider", belt=belt)
    print(f"μ {mu} height {height} belt {belt}: μ_eff/μ = {rec['ratio']:.4f}")
    assert abs(rec["ratio"] - 1.0) < 0.02


def test_disc_on_an_incline_slides_at_g_sin_minus_mu_cos():
    """A stiff elastic disc (R = 10 Δx) released on a plane collider at 20° with μ = 0.05
    < tanθ/3 slides: its center accelerates at g (sinθ − μ cosθ) (measured 0.971 of it;
    benchmarks/rolling.py). Its spin stays far below the rigid disc's (ωR/v 0.05 against
    0.33): not asserted, see benchmarks/RESULTS.md."""
    rec = rolling.run(0.05)
    assert not rec["rolls"] and abs(rec["ratio"] - 1.0) < 0.05


def test_disc_on_an_incline_rolls_when_mu_exceeds_tan_theta_over_3():
    """The same disc with μ = 0.4 > tanθ/3 rolls: ωR/v near 1 (measured 0.83; 0.013 on main,
    where it slid, 0.14 with per-particle sticking and mirrored spin, where it stuck). Its
    acceleration is 0.70 of the rigid disc's (2/3) g sinθ: the mirror ghosts resist the
    rotation of a body rolling past them (a rolling resistance, benchmarks/RESULTS.md), so
    the bound is loose on that side and checks that it neither slides nor sticks."""
    rec = rolling.run(0.4)
    print(f"a / a_ref = {rec['ratio']:.3f}, ωR/v = {rec['spin_ratio']:.3f}")
    assert rec["rolls"] and 0.6 < rec["ratio"] < 1.02 and rec["spin_ratio"] > 0.75


@pytest.mark.xfail(strict=True, reason="open: on a 30° slope the disc neither rolls nor slides "
                   "(a / a_ref 0.38, ωR/v −0.12 measured; at R = 20 Δx on 20° it sticks)")
def test_disc_on_a_steeper_incline_rolls():
    rec = rolling.run(0.4, theta_deg=30.0)
    assert rec["rolls"] and 0.6 < rec["ratio"] < 1.02 and rec["spin_ratio"] > 0.75


def test_frictionless_block_keeps_sliding():
    sim = mlsrk.Simulation(dim=2, spacing=0.01, domain=((0, 0), (3.0, 0.5)))
    m = mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e6, poisson_ratio=0.3)
    sim.add(mlsrk.Box((0.1, 0.0), (0.2, 0.05)), m, velocity=(1.0, 0.0))
    sim.advance(0.1)
    v = np.average(sim.velocities[:, 0], weights=sim.masses)
    assert abs(v - 1.0) < 1e-3


@pytest.mark.parametrize("dim", [2, 3])
def test_flow_does_not_penetrate_a_sphere(dim):
    """Water falls onto a fixed sphere: no particle center ends inside it by more than
    a tenth of a spacing."""
    dx = 0.02
    lo, hi = (0.0,) * dim, (0.6,) * dim
    sim = mlsrk.Simulation(dim=dim, spacing=dx, domain=(lo, hi))
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * 20.0 ** 2)
    center = (0.3,) * (dim - 1) + (0.2,)
    sim.add(mlsrk.Box((0.2,) * (dim - 1) + (0.35,), (0.4,) * (dim - 1) + (0.5,)), water)
    sim.add_collider(mlsrk.Sphere(center, 0.1), contact="slip")
    worst = 0.0
    for k in range(10):
        sim.advance(0.03 * (k + 1))
        d = np.linalg.norm(sim.positions - np.array(center), axis=1) - 0.1
        worst = min(worst, d.min())
    print(f"dim={dim}: deepest penetration {-worst / dx:.3f} dx")
    assert worst > -0.1 * dx


@pytest.mark.parametrize("blending,rms_tol,v_tol", [(0.98, 0.036, 0.003), (1.0, 0.014, 0.027)])
def test_sticky_moving_plate_drives_stokes_first_problem(blending, rms_tol, v_tol):
    """A sticky plate starting at U = 0.5 m/s over fluid at rest (periodic along x, ν =
    10⁻³ m²/s, 40 rows at Δx = 2.5 mm): its position advances by U t, and at t = 0.5 s the
    fluid follows Stokes' first problem u = U erfc(d / 2√(νt)) (d: distance to the plate).
    A fluid is not pinned to a sticky obstacle: its no-slip is the images' reversed
    velocity, their shear continued through the wall (docs/design.md §6). Measured: RMS
    error 3.2 % of U at the default blending (its numerical viscosity spreads the profile:
    the bulk 4.7 % of U fast), 1.15 % without; the first row within 0.8 % of U; the
    vertical velocity noise 0.22 % of U, 2.1 % without blending. Before:
    unpinned with the images' stress even, the first row 9.9 % slow; pinned, RMS 3.6 %,
    the profile 0.5 Δx too close to the plate."""
    dx, U, nu, t_end = 0.0025, 0.5, 1e-3, 0.5
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (0.02, 0.1)), periodic=(True, False),
                           gravity=(0, 0), threads=1, blending=blending)
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * 10.0 ** 2, viscosity=1000.0 * nu)
    sim.add(mlsrk.Box((0.0, 0.0), (0.02, 0.1)), water)
    k = sim.add_collider(mlsrk.Box((-1.0, 0.1), (1.0, 0.15)), contact="sticky", velocity=(U, 0.0))
    x0 = sim.collider_position(k).copy()
    sim.advance(t_end)
    assert np.allclose(sim.collider_position(k) - x0, [U * t_end, 0.0], atol=1e-12)
    d = 0.1 - sim.positions[:, 1]
    exact = U * np.array([math.erfc(v / (2.0 * math.sqrt(nu * t_end))) for v in d])
    err = (sim.velocities[:, 0] - exact) / U
    first = d < dx
    rms, row1 = float(np.sqrt(np.mean(err ** 2))), float(err[first].mean())
    v_max = float(np.abs(sim.velocities[:, 1]).max()) / U
    print(f"blending {blending}: RMS error {rms:.4f} U, first row {row1:+.4f} U, max |u_y| {v_max:.4f} U, "
          f"{sim.steps} steps")
    assert rms < rms_tol
    assert abs(row1) < 0.012
    assert v_max < v_tol


def test_collider_dimension_and_contact_errors():
    sim = mlsrk.Simulation(dim=2, spacing=0.01, domain=((0, 0), (1, 1)))
    with pytest.raises(ValueError, match="3D"):
        sim.add_collider(mlsrk.Sphere((0, 0, 0), 0.1))
    with pytest.raises(ValueError, match="contact"):
        sim.add_collider(mlsrk.Sphere((0, 0), 0.1), contact="bouncy")
    with pytest.raises(ValueError, match="friction"):
        sim.add_collider(mlsrk.Sphere((0, 0), 0.1), friction=-1)
