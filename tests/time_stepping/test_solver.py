"""Solver properties: rest states stay at rest, internal forces conserve momentum,
divergence is reported, results do not depend on the thread count, bad input is named."""

import numpy as np
import pytest

import mlsrk


def water_column(dim, cells=10, **kw):
    H, W = 0.2, 0.1
    dx = W / cells
    c = 10 * np.sqrt(2 * 9.81 * H)
    lo, hi = (0,) * dim, (W,) * (dim - 1) + (3 * H,)
    sim = mlsrk.Simulation(dim=dim, spacing=dx, domain=(lo, hi), **kw)
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c)
    sim.add(mlsrk.Box(lo, (W,) * (dim - 1) + (H,)), water)
    sim.set_hydrostatic()
    return sim, H


@pytest.mark.parametrize("dim,steps", [(2, 3000), (3, 300)])
def test_resting_water_column_stays_at_rest(dim, steps):
    sim, H = water_column(dim)
    x0 = sim.positions[np.argsort(sim.ids)].copy()
    for _ in range(steps):
        sim.step()
    x = sim.positions[np.argsort(sim.ids)]
    drift = np.abs(x - x0).max() / sim.spacing
    speed = np.linalg.norm(sim.velocities, axis=1).max() / np.sqrt(9.81 * H)
    print(f"dim={dim} steps={steps} drift={drift:.2e} dx, speed={speed:.2e} sqrt(gH)")
    assert drift < 0.05 and speed < 1e-2


def test_resting_elastic_block_stays_at_rest():
    """A block released on the floor oscillates about its static sag (δ = ρgH²/2E ≈ 5e-5 m
    here) and must neither drift nor gain amplitude."""
    sim = mlsrk.Simulation(dim=2, spacing=0.01, domain=((0, 0), (0.4, 0.4)))
    rubber = mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e6, poisson_ratio=0.3)
    sim.add(mlsrk.Box((0.1, 0.0), (0.3, 0.1)), rubber)
    x0 = sim.positions[np.argsort(sim.ids)].copy()
    sag = 1000.0 * 9.81 * 0.1 ** 2 / (2 * 1e6)
    window_speed = []
    for w in range(10):
        speeds = []
        for _ in range(300):
            sim.step()
            speeds.append(np.linalg.norm(sim.velocities, axis=1).max())
        window_speed.append(max(speeds))
    disp = np.abs(sim.positions[np.argsort(sim.ids)] - x0).max()
    print(f"max speed per 300 steps {np.round(window_speed, 4)}, displacement {disp:.2e} m, sag {sag:.1e} m")
    assert window_speed[-1] <= 1.05 * window_speed[0]
    assert disp < 10 * sag


def free_block(dim, blending=1.0, regularization=0.0):
    sim = mlsrk.Simulation(dim=dim, spacing=0.05, domain=None, gravity=(0.0,) * dim,
                           blending=blending, regularization=regularization)
    mat = mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3)
    rng = np.random.default_rng(1)
    sim.add(mlsrk.Box((0,) * dim, (0.5,) * (dim - 1) + (0.3,)), mat, jitter=0.2,
            velocity=lambda x: 0.5 * rng.standard_normal(x.shape))
    # A deformed state, so that stresses are non-zero and non-uniform.
    F = sim.F
    F[:] = np.eye(dim) + 0.05 * rng.standard_normal(F.shape)
    return sim


@pytest.mark.parametrize("dim", [2, 3])
def test_internal_forces_sum_to_zero_and_exert_no_torque(dim):
    sim = free_block(dim)
    f = sim.internal_forces()
    x = sim.positions
    scale = np.abs(f).sum() * np.abs(x).max()
    net = np.abs(f.sum(axis=0)).max() / np.abs(f).sum()
    if dim == 2:
        torque = abs(np.sum(x[:, 0] * f[:, 1] - x[:, 1] * f[:, 0])) / scale
    else:
        torque = np.abs(np.cross(x, f).sum(axis=0)).max() / scale
    print(f"dim={dim}: |sum f|/sum|f| = {net:.2e}, |sum x×f|/(sum|f| |x|) = {torque:.2e}")
    assert net < 1e-12 and torque < 1e-12


@pytest.mark.parametrize("dim", [2, 3])
def test_default_settings_momentum_drift_is_bounded(dim):
    """With blending and ε > 0 the default (conservative) scheme still keeps linear and
    angular momentum of a free vibrating body to round-off over 100 steps (the talk's
    scheme drifted by up to 5 %: docs/design.md §3)."""
    sim = free_block(dim, blending=0.98, regularization=1e-3)
    P0 = sim.momentum()
    L0 = sim.angular_momentum()
    ref = np.sum(sim.masses * np.linalg.norm(sim.velocities, axis=1))
    for _ in range(100):
        sim.step()
    dP = np.abs(sim.momentum() - P0).max() / ref
    dL = np.abs(sim.angular_momentum() - L0).max() / (ref * 0.5)
    print(f"dim={dim}: momentum drift {dP:.2e}, angular momentum drift {dL:.2e} (relative)")
    assert dP < 1e-12 and dL < 1e-12


def test_elastic_vibration_gains_no_energy():
    """A vibrating plate's energy may oscillate by the O(Δt) of the symplectic Euler step
    (measured 0.26 % at cfl 0.4, 0.10 % at cfl 0.2, the talk's scheme 0.29 %) but must not
    grow: over 0.1 s (40 samples) the last quarter holds no more than the first."""
    sim = mlsrk.Simulation(dim=2, spacing=0.02, domain=None, gravity=(0, 0))
    mat = mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3)
    sim.add(mlsrk.Box((0, 0), (0.4, 0.2)), mat, velocity=lambda x: np.c_[0 * x[:, 0], 0.5 * np.sin(np.pi * x[:, 0] / 0.4)])
    E0 = sim.kinetic_energy() + sim.elastic_energy()
    energies = []
    for _ in range(40):
        sim.advance(sim.time + 0.0025)
        energies.append(sim.kinetic_energy() + sim.elastic_energy())
    e = np.array(energies) / E0
    print("E/E0:", np.round(e, 4))
    assert e.max() <= 1.003
    assert e[-10:].mean() <= e[:10].mean()


def test_divergence_is_reported_with_step_and_particles():
    sim = free_block(2)
    dt = 50 * sim.stable_dt()  # far beyond the CFL limit
    with pytest.raises(mlsrk.DivergenceError, match=r"step \d+.*ids \d+"):
        for _ in range(200):
            sim.step(dt=dt)


def test_two_threads_match_one_thread_bit_for_bit():
    results = []
    for threads in (1, 2):
        sim, _ = water_column(2, cells=8, threads=threads)
        for _ in range(50):
            sim.step()
        order = np.argsort(sim.ids)
        results.append((sim.positions[order].copy(), sim.velocities[order].copy()))
    mlsrk.set_num_threads(2)
    assert np.array_equal(results[0][0], results[1][0])
    assert np.array_equal(results[0][1], results[1][1])


@pytest.mark.parametrize("make,name", [
    (lambda: mlsrk.Fluid(density=-1, bulk_modulus=1), "density"),
    (lambda: mlsrk.Fluid(density=1, bulk_modulus=0), "bulk_modulus"),
    (lambda: mlsrk.Fluid(density=1, bulk_modulus=1, viscosity=-1), "viscosity"),
    (lambda: mlsrk.NeoHookean(density=1, youngs_modulus=1, poisson_ratio=0.5), "poisson_ratio"),
    (lambda: mlsrk.NeoHookean(density=1, youngs_modulus=0, poisson_ratio=0.3), "youngs_modulus"),
    (lambda: mlsrk.Simulation(dim=4), "dim"),
    (lambda: mlsrk.Simulation(dim=2, spacing=0), "spacing"),
    (lambda: mlsrk.Simulation(dim=2, cfl=2), "cfl"),
    (lambda: mlsrk.Simulation(dim=2, blending=1.5), "blending"),
    (lambda: mlsrk.Simulation(dim=2, damping=-1.0), "damping"),
    (lambda: mlsrk.Simulation(dim=2, domain=((0, 0), (1, 1)), walls="glue"), "walls"),
    (lambda: mlsrk.Simulation(dim=2, spacing=0.1, domain=((0, 0), (0.3, 1)), periodic=(True, False)), "periodic"),
])
def test_bad_parameters_name_themselves(make, name):
    with pytest.raises(ValueError, match=name):
        make()


@pytest.mark.parametrize("c", [2.0, 50.0])
def test_damping_gives_free_fall_its_terminal_velocity(c):
    """Simulation(damping=c) adds −c m u: a falling elastic block tends to g/c along the
    exact implicit-Euler sequence u_{n+1} = (u_n − g Δt)/(1 + c Δt), which is stable for
    any c Δt, close to the continuous −(g/c)(1 − e^{−ct}); damping=0 leaves u = −g t."""
    g = 9.81
    for damping in (0.0, c):
        sim = mlsrk.Simulation(dim=2, spacing=0.01, damping=damping, dt_max=1e-3, threads=1)
        sim.add(mlsrk.Box((0, 0), (0.05, 0.05)),
                mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3))
        u, t = 0.0, 0.0
        while t < 0.5 - 1e-12:
            dt = sim.step()
            u = (u - g * dt) / (1.0 + damping * dt)
            t += dt
        v = sim.velocities[:, 1]
        assert np.allclose(v, u, rtol=1e-9, atol=1e-12), (damping, v.min(), v.max(), u)
        if damping == 0.0:
            assert abs(u + g * t) < 1e-9
        else:  # the continuous −(g/c)(1 − e^{−ct}) to the scheme's O(c Δt)
            assert abs(u + g / c * (1.0 - np.exp(-c * t))) < 0.03 * g / c


def test_step_without_particles_is_an_error():
    with pytest.raises(ValueError, match="no particles"):
        mlsrk.Simulation(dim=2).step()


def test_state_arrays_are_views_with_the_right_layout():
    """Writes through the NumPy views reach the solver (no copies), and the (n, d, d)
    layout of F matches the C++ storage: the stress the core computes from an asymmetric
    F equals the Neo-Hookean formula evaluated in NumPy on the same F."""
    sim = mlsrk.Simulation(dim=2, spacing=0.1, domain=None, gravity=(0, 0))
    m = mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3)
    sim.add(mlsrk.Box((0, 0), (0.5, 0.5)), m)
    sim.velocities[3] = (1.5, -2.0)
    assert np.array_equal(sim._solver.velocities[3], [1.5, -2.0])
    F = np.array([[1.1, 0.2], [0.05, 0.95]])
    sim.F[:] = F
    sim.internal_forces()  # runs the stress pass
    J = np.linalg.det(F)
    sigma = (m.mu * (F @ F.T - np.eye(2)) + m.lam * np.log(J) * np.eye(2)) / J
    assert np.allclose(sim.stress[0], sigma, rtol=1e-12, atol=0)
    assert np.allclose(sim.pressure[0], -np.trace(sigma) / 2, rtol=1e-12)
