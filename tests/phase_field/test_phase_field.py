"""Cahn–Hilliard phase field (issue 5): conservation, energy dissipation, bounds, the
analytic tanh profile and its convergence, the large-step integrator against the plain
explicit one, coupling to mixtures, skipped passes, restarts and bad input."""

import numpy as np
import pytest

import mlsrk

WATER = mlsrk.Fluid(density=1000.0, bulk_modulus=1e5)


def static_scene(dim, *, k=2, periodic=True, jitter=0.3, n=12, seed=1, pf=None, threads=1):
    """Kinematic particles at rest (a static particle set) with random concentrations."""
    dx = 1.0 / n
    lo, hi = (0.0,) * dim, (1.0,) * dim
    sim = mlsrk.Simulation(dim, dx, (lo, hi), periodic=(periodic,) * dim, gravity=(0.0,) * dim,
                           walls=None if periodic else "slip", threads=threads,
                           phase_field=pf or mlsrk.PhaseField(kappa=2e-3, mobility=1.0,
                                                              mobility_model="constant"))
    rng = np.random.default_rng(seed)

    def conc(x):
        c = rng.random((len(x), k)) + 0.05
        return c / c.sum(axis=1, keepdims=True)

    sim.add(mlsrk.Box(lo, hi), mlsrk.Mixture((WATER,) * k), kinematic=True, jitter=jitter,
            concentration=conc)
    return sim


@pytest.mark.parametrize("dim,k,periodic", [(2, 2, True), (2, 3, False), (3, 2, False),
                                            (2, 4, True)])
def test_conservation_sum_and_bounds_on_a_static_set(dim, k, periodic):
    n = 12 if dim == 2 else 7
    sim = static_scene(dim, k=k, periodic=periodic, n=n)
    total0 = sim.phase_field_totals()
    for _ in range(15):
        sim.step(2e-3)
    total = sim.phase_field_totals()
    c = sim.concentrations
    # Σ_i w_i c_ik to round-off (walls: mirror ghosts fold into their sources).
    np.testing.assert_allclose(total, total0, rtol=0, atol=1e-13 * total0.sum())
    np.testing.assert_allclose(c.sum(axis=1), 1.0, atol=1e-12)
    assert c.min() >= -1e-12 and c.max() <= 1 + 1e-12
    assert np.abs(c - sim.concentrations.mean(axis=0)).max() > 1e-3  # it evolved, not reset


def test_free_energy_never_increases():
    pf = mlsrk.PhaseField(kappa=1e-3, mobility=1.0, barrier=1.0, mobility_model="degenerate",
                          mobility_floor=0.05)
    sim = static_scene(2, n=24, jitter=0.2, pf=pf)
    def perturbed(x):  # a mixed state near c = ½, inside the spinodal
        c0 = 0.5 + 0.05 * np.sin(37 * x[:, 0] + 11 * x[:, 1]) + 0.05 * np.cos(23 * x[:, 1])
        return np.stack([c0, 1 - c0], 1)
    sim.set_concentrations(perturbed)
    energies = [sim.phase_field_energy()]
    for _ in range(40):
        sim.step(5e-3)
        energies.append(sim.phase_field_energy())
    e = np.array(energies)
    assert np.all(np.diff(e) <= 1e-12 * abs(e[0])), np.diff(e).max()
    assert e[-1] < 0.9 * e[0]  # spinodal decomposition lowered it


def _profile_run(nx, *, integrator="rkl2", dt=4e-3, until=0.2):
    """Two flat interfaces at x = 0.25, 0.75 in a periodic strip, released from a tanh
    twice too wide; the double well relaxes it to c = ½[tanh((x−¼)/ℓ) − tanh((x−¾)/ℓ)]."""
    pf = mlsrk.PhaseField(kappa=1.25e-3, mobility=1.0, barrier=1.0, mobility_model="constant",
                          integrator=integrator)
    dx = 1.0 / nx
    sim = mlsrk.Simulation(2, dx, ((0, 0), (1, 8 * dx)), periodic=(True, True), gravity=(0, 0),
                           phase_field=pf, threads=1)
    ell = pf.interface_width
    profile = lambda x, w: 0.5 * (np.tanh((x - 0.25) / w) - np.tanh((x - 0.75) / w))
    sim.add(mlsrk.Box((0, 0), (1, 8 * dx)), mlsrk.Mixture((WATER, WATER)), kinematic=True,
            concentration=lambda x: np.stack([profile(x[:, 0], 2 * ell), 1 - profile(x[:, 0], 2 * ell)], 1))
    sim.evaluations = 0
    while sim.time < until - 1e-12:
        sim.step(min(dt, until - sim.time))
        sim.evaluations += sim.phase_field_stats()["evaluations"]
    err = np.abs(sim.concentrations[:, 0] - profile(sim.positions[:, 0], ell)).max()
    return err, sim


def test_interface_relaxes_to_the_tanh_profile_and_converges():
    # Measured (benchmarks/phase_field.py, out/phase_field_profile.json): max error 0.122 /
    # 0.0141 / 0.0053 at 32 / 64 / 128 cells (ℓ = 1.6 / 3.2 / 6.4 Δx).
    e32, _ = _profile_run(32)
    e64, sim = _profile_run(64)
    assert e64 < 0.02, e64
    assert e32 / e64 > 4.0, (e32, e64)
    assert sim.phase_field_stats()["clipped"] == 0.0


def test_rkl2_super_steps_match_the_explicit_update():
    # Measured: 5 ms RKL2 steps (19 stages) differ from 1 ms explicit steps (18 Euler
    # substeps each) by 2.3e-6 at t = 0.1, for a fifth of the evaluations.
    _, euler = _profile_run(48, integrator="euler", dt=1e-3, until=0.1)
    _, rkl2 = _profile_run(48, integrator="rkl2", dt=5e-3, until=0.1)
    diff = np.abs(euler.concentrations[np.argsort(euler.ids), 0] -
                  rkl2.concentrations[np.argsort(rkl2.ids), 0]).max()
    assert diff < 1e-4, diff
    assert rkl2.evaluations < 0.3 * euler.evaluations, (rkl2.evaluations, euler.evaluations)


def test_an_isolated_particle_stays_finite_and_unchanged():
    pf = mlsrk.PhaseField(kappa=1e-3, mobility=1.0)
    sim = mlsrk.Simulation(2, 0.1, ((0, 0), (10, 10)), gravity=(0, 0), phase_field=pf, threads=1)
    mix = mlsrk.Mixture((WATER, WATER))
    sim.add_particles([[5.0, 5.0]], 0.01, mix, concentration=[0.3, 0.7], kinematic=True)
    sim.add_particles([[1.0, 1.0], [1.1, 1.0]], 0.01, mix, concentration=[0.6, 0.4], kinematic=True)
    for _ in range(5):
        sim.step(1e-3)
    c = sim.concentrations[np.argsort(sim.ids)]
    assert np.all(np.isfinite(c))
    np.testing.assert_allclose(c[0], [0.3, 0.7], atol=1e-14)


def test_no_phase_field_pass_without_a_phase_field():
    def run(pf):
        sim = mlsrk.Simulation(2, 0.05, ((0, 0), (1, 1)), phase_field=pf, threads=1)
        sim.add(mlsrk.Box((0.2, 0.0), (0.6, 0.4)), mlsrk.Mixture((WATER, WATER)),
                concentration=lambda x: np.stack([x[:, 0] > 0.4, x[:, 0] <= 0.4], 1).astype(float))
        for _ in range(3):
            sim.step()
        return sim.timings["phase_field"]
    assert run(None) == 0.0
    assert run(mlsrk.PhaseField(kappa=1e-4, mobility=1e-3, mobility_floor=0.05)) > 0.0


def test_same_bits_for_one_and_two_threads_and_after_a_restart(tmp_path):
    def build(threads):
        return static_scene(2, n=16, threads=threads, periodic=False)
    a, b = build(1), build(2)
    for _ in range(6):
        a.step(2e-3)
        b.step(2e-3)
    np.testing.assert_array_equal(a.concentrations, b.concentrations)
    mlsrk.set_num_threads(1)
    ref = build(1)
    for _ in range(3):
        ref.step(2e-3)
    ref.save_checkpoint(tmp_path / "pf.h5")
    for _ in range(3):
        ref.step(2e-3)
    resumed = build(1)
    resumed.load_checkpoint(tmp_path / "pf.h5")
    for _ in range(3):
        resumed.step(2e-3)
    np.testing.assert_array_equal(resumed.concentrations, ref.concentrations)


def test_concentration_weakens_a_dissolving_solid():
    """Mixture(Sand, Fluid): a sand block beside water takes up the fluid phase through
    the (miscible) phase field, and the mixed friction angle falls where it does."""
    sand = mlsrk.Sand(friction_angle=35.0)
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=2e5, viscosity=1.0)
    mix = mlsrk.Mixture((sand, water))
    pf = mlsrk.PhaseField(kappa=1e-6, mobility=0.05, barrier=1.0, free_energy="quadratic",
                          mobility_model="constant")
    sim = mlsrk.Simulation(2, 0.02, ((0, 0), (0.6, 0.4)), phase_field=pf, threads=1)
    sim.add(mlsrk.Box((0.0, 0.0), (0.6, 0.2)), mix,
            concentration=lambda x: np.where(x[:, :1] < 0.3, [1.0, 0.0], [0.0, 1.0]))
    sim.set_hydrostatic()
    totals0 = sim.phase_field_totals()
    sim.advance(0.05)
    c_fluid = sim.concentrations[:, 1]
    x = sim.positions[:, 0]
    near = (x > 0.22) & (x < 0.3)
    assert c_fluid[near].mean() > 0.05, c_fluid[near].mean()  # the fluid soaked in
    assert c_fluid[x < 0.1].max() < c_fluid[near].mean()      # from the interface, not everywhere
    # The phase amounts Σ V0 c are exact while the particles move and compress.
    np.testing.assert_allclose(sim.phase_field_totals(), totals0, rtol=1e-12)
    np.testing.assert_allclose((sim.rest_volumes[:, None] * sim.concentrations).sum(0), totals0, rtol=1e-12)
    assert np.abs(sim.velocities).max() > 1e-3  # they did move
    phi_wet = np.degrees(mix.params([1 - c_fluid[near].mean(), c_fluid[near].mean()]).friction_angle)
    assert phi_wet < 35.0 * (1 - 0.9 * c_fluid[near].mean())


def test_miscible_phases_diffuse_like_the_erfc_solution():
    """f = (A/2)c² with constant mobility is linear diffusion with D = L A (plus a small
    κ∇⁴ term): a step spreads as c = ½ erfc(x / 2√(D t))."""
    from math import erfc
    D, t_end, nx = 0.1, 0.1, 64
    pf = mlsrk.PhaseField(kappa=1e-9, mobility=D, barrier=1.0, free_energy="quadratic",
                          mobility_model="constant")
    dx = 2.0 / nx
    sim = mlsrk.Simulation(2, dx, ((-1, 0), (1, 6 * dx)), periodic=(False, True), gravity=(0, 0),
                           walls="slip", phase_field=pf, threads=1)
    sim.add(mlsrk.Box((-1, 0), (1, 6 * dx)), mlsrk.Mixture((WATER, WATER)), kinematic=True,
            concentration=lambda x: np.where(x[:, :1] < 0, [1.0, 0.0], [0.0, 1.0]))
    sim.advance(t_end)
    x = sim.positions[:, 0]
    ref = np.array([0.5 * erfc(v / (2 * np.sqrt(D * t_end))) for v in x])
    err = np.abs(sim.concentrations[:, 0] - ref).max()
    # Measured 1.3e-2 (the step starts between two particle columns, ~√(Dt) = 5 Δx wide).
    assert err < 0.03, err


@pytest.mark.parametrize("kwargs,name", [
    (dict(kappa=0.0, mobility=1.0), "kappa"),
    (dict(kappa=1.0, mobility=-1.0), "mobility"),
    (dict(kappa=1.0, mobility=1.0, barrier=float("nan")), "barrier"),
    (dict(kappa=1.0, mobility=1.0, free_energy="flory"), "free_energy"),
    (dict(kappa=1.0, mobility=1.0, integrator="implicit"), "integrator"),
    (dict(kappa=1.0, mobility=1.0, phases=5), "phases"),
    (dict(kappa=1.0, mobility=1.0, mobility_floor=0.7), "mobility_floor"),
])
def test_bad_parameters_name_themselves(kwargs, name):
    with pytest.raises(ValueError, match=name):
        mlsrk.PhaseField(**kwargs)


def test_phase_field_with_fewer_phases_than_the_mixture_is_refused():
    sim = mlsrk.Simulation(2, 0.1, ((0, 0), (1, 1)), phase_field=mlsrk.PhaseField(1e-3, 1.0, phases=2))
    sim.add(mlsrk.Box((0, 0), (0.5, 0.5)), mlsrk.Mixture((WATER,) * 3))
    with pytest.raises(ValueError, match="phases"):
        sim.step()


def test_snow_cannot_mix_with_a_fluid():
    with pytest.raises(ValueError, match="phases"):
        mlsrk.Mixture((mlsrk.Snow(), WATER))


def test_a_phase_field_blow_up_is_reported_with_step_and_ids():
    # The integrators keep below the stability limit by themselves, so a blow-up is
    # simulated by poisoning one concentration: the next step must stop, naming the step
    # and the particle, instead of carrying the NaN on.
    sim = static_scene(2, n=8)
    sim.step(1e-3)
    sim._solver.concentrations[3, 0] = np.nan
    with pytest.raises(mlsrk.DivergenceError, match=r"step 1 .*ids"):
        sim.step(1e-3)


def test_yield_rule_mixes_strength_apart_from_stiffness():
    """rule="linear", yield_rule="harmonic": a little water keeps 90 % of the stiffness but
    takes the strength (harmonic mixing with the fluid's zero friction angle is 0)."""
    import math
    sand = mlsrk.Sand(friction_angle=35.0, cohesion=400.0)
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=2e5)
    plain = mlsrk.Mixture((sand, water), rule="linear").params([0.9, 0.1])
    weak = mlsrk.Mixture((sand, water), rule="linear", yield_rule="harmonic").params([0.9, 0.1])
    assert math.isclose(plain.mu, weak.mu) and math.isclose(weak.mu, 0.9 * sand.mu)
    assert math.isclose(math.degrees(plain.friction_angle), 31.5)
    assert weak.friction_angle == 0.0 and weak.cohesion == 0.0
    with pytest.raises(ValueError, match="yield_rule"):
        mlsrk.Mixture((sand, water), yield_rule="cubic")
