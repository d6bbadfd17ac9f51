"""Elastoplastic materials and mixtures (issue 4): return mappings (on/inside the yield
surface, idempotent, elastic states untouched, energy not increased), SVD robustness,
the plasticity pass only where needed, concentrations carried with their particles,
mixing rules and F_r, a sand heap's angle against its friction angle, bad input named."""

import os
import sys
import time

import numpy as np
import pytest

import mlsrk
from mlsrk import _core

HERE = os.path.dirname(os.path.abspath(__file__))

MATERIALS = {
    "snow": mlsrk.Snow(),
    "sand": mlsrk.Sand(friction_angle=30.0),
    "sand_cohesion": mlsrk.Sand(friction_angle=35.0, cohesion=500.0),
    "von_mises": mlsrk.VonMises(yield_stress=2e3),
}


def trial_states(dim, n=3000, amplitude=0.04, seed=0):
    rng = np.random.default_rng(seed)
    amp = amplitude * rng.uniform(0.1, 1.0, (n, 1, 1))
    F = np.eye(dim) + amp * rng.standard_normal((n, dim, dim))
    F[::2] *= 0.97  # half under pressure (sand is elastic only there)
    F[::97, :, 0] *= 1e-12  # nearly degenerate
    F[1::97, :, -1] *= -1.0  # inverted
    return np.ascontiguousarray(F)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", sorted(MATERIALS))
def test_return_mapping_properties(name, dim):
    p = MATERIALS[name].to_core()
    F = trial_states(dim)
    Jp = np.ones(len(F))
    scale = 1.0 if name == "snow" else p.mu
    f0 = _core.yield_function(p, F)
    e0 = _core.energy_density(p, F, Jp)
    F1, J1 = _core.return_mapping(p, F, Jp)
    assert np.all(np.isfinite(F1)) and np.all(np.isfinite(J1)) and np.all(J1 > 0)
    f1 = _core.yield_function(p, F1)
    e1 = _core.energy_density(p, F1, Jp)  # at the trial hardening
    F2, J2 = _core.return_mapping(p, F1, J1)
    inside = (f0 < -1e-9 * scale) & (np.linalg.det(F) > 1e-6)
    ok_det = np.linalg.det(F) > 1e-6
    print(f"{name} dim={dim}: {inside.sum()} inside, {(f0 > 0).sum()} outside, "
          f"max f after {f1.max() / scale:.1e}, max energy change {np.max(e1 - e0)/scale:.1e}")
    assert f1.max() <= 1e-9 * scale, "projected state outside the yield surface"
    assert np.abs(F2 - F1).max() <= 1e-12 and np.abs(J2 - J1).max() <= 1e-12, "second projection moved"
    assert np.array_equal(F1[inside], F[inside]) and np.array_equal(J1[inside], Jp[inside])
    assert inside.sum() > 100 and (f0 > 0).sum() > 100
    # Snow's clamp is not an energy projection when singular values leave the band on both
    # sides at once (see cpp/tests/materials/test_return_mapping.cpp): 2% allowed there.
    rel = 0.02 if name == "snow" else 1e-12
    assert np.all(e1[ok_det] <= e0[ok_det] * (1 + rel) + 1e-12), "elastic energy increased"


@pytest.mark.parametrize("dim", [2, 3])
def test_svd_robust_for_degenerate_and_inverted(dim):
    rng = np.random.default_rng(3)
    a, b = rng.standard_normal((2, 500, dim))
    F = np.concatenate([
        np.zeros((1, dim, dim)), -np.eye(dim)[None], np.diag([1.0] * (dim - 1) + [-1.0])[None],
        np.einsum("ni,nj->nij", a, b),                       # rank 1
        np.eye(dim) + 1e-10 * rng.standard_normal((500, dim, dim)),  # repeated σ
        rng.standard_normal((500, dim, dim)),                # half inverted
        1e-150 * rng.standard_normal((100, dim, dim)), 1e150 * rng.standard_normal((100, dim, dim)),
    ])
    U, s, V = _core.signed_svd(np.ascontiguousarray(F))
    assert np.all(np.isfinite(U)) and np.all(np.isfinite(s)) and np.all(np.isfinite(V))
    rec = np.einsum("nij,nj,nkj->nik", U, s, V)
    scale = np.maximum(np.linalg.norm(F, axis=(1, 2)), 1e-300)
    assert np.all(np.linalg.norm(rec - F, axis=(1, 2)) <= 1e-13 * scale)
    assert np.allclose(np.linalg.det(U), 1.0) and np.allclose(np.linalg.det(V), 1.0)
    Fn = F / scale[:, None, None]
    det = np.linalg.det(Fn)
    clear = np.abs(det) > 1e-8
    assert np.all((s[clear, -1] < 0) == (det[clear] < 0))


def test_sand_apex_takes_no_tension_and_volume_gain_is_given_back():
    p = mlsrk.Sand().to_core()
    for dim in (2, 3):
        F = 1.03 * np.eye(dim)[None]
        F1, J1 = _core.return_mapping(p, F, np.ones(1))
        assert np.allclose(F1[0], np.eye(dim)) and np.isclose(J1[0], 1.03 ** dim)
        F2, J2 = _core.return_mapping(p, F1 / 1.03, J1)
        assert np.allclose(F2[0], np.eye(dim)) and np.isclose(J2[0], 1.0)


def small_scene(material, *, reorder_interval=50, **kw):
    sim = mlsrk.Simulation(dim=2, spacing=0.02, domain=((0, 0), (1, 0.5)), threads=1,
                           reorder_interval=reorder_interval)
    sim.add(mlsrk.Box((0.3, 0.0), (0.7, 0.2)), material, **kw)
    return sim


def test_plasticity_pass_only_with_plastic_materials():
    sim = small_scene(mlsrk.NeoHookean(density=1000, youngs_modulus=1e5, poisson_ratio=0.3))
    for _ in range(20):
        sim.step()
    assert sim.timings["plasticity"] == 0.0
    sim = small_scene(mlsrk.Sand())
    for _ in range(20):
        sim.step()
    assert sim.timings["plasticity"] > 0.0


def test_plastic_state_and_concentrations_follow_their_particles():
    """Reordering every step must carry J_p and c with ids."""
    mix = mlsrk.Mixture(phases=[mlsrk.Sand(friction_angle=35), mlsrk.Sand(friction_angle=20,
                                                                          density=1800)])
    sim = small_scene(mix, reorder_interval=1,
                      concentration=lambda x: np.c_[x[:, 0] > 0.5, x[:, 0] <= 0.5].astype(float))
    c_by_id = np.empty(sim.num_particles)
    c_by_id[sim.ids] = sim.concentrations[:, 0]
    for _ in range(30):
        sim.step()
    assert np.array_equal(sim.concentrations[:, 0], c_by_id[sim.ids])
    assert np.allclose(sim.concentrations.sum(axis=1), 1.0)
    assert sim.plastic_J.min() >= 1.0


def test_mixing_rules():
    a = mlsrk.VonMises(density=1000, youngs_modulus=1e5, yield_stress=4e3, viscosity=1.0)
    b = mlsrk.VonMises(density=2000, youngs_modulus=4e5, yield_stress=1e3, viscosity=100.0)
    c = [0.25, 0.75]
    for rule, f in [("linear", lambda x, y: 0.25 * x + 0.75 * y),
                    ("geometric", lambda x, y: x ** 0.25 * y ** 0.75),
                    ("harmonic", lambda x, y: 1 / (0.25 / x + 0.75 / y))]:
        p = mlsrk.Mixture(phases=[a, b], rule=rule).params(c)
        assert np.isclose(p.mu, f(a.mu, b.mu)) and np.isclose(p.viscosity, f(1.0, 100.0))
        assert np.isclose(p.yield_stress, f(4e3, 1e3))
        assert np.isclose(p.density, 0.25 * 1000 + 0.75 * 2000)  # always linear
    # Threshold: phase 0's strength until 1 − c_0 passes 0.5, fully mixed from 0.6.
    m = mlsrk.Mixture(phases=[a, b], yield_threshold=0.5, yield_width=0.1)
    assert np.isclose(m.params([0.6, 0.4]).yield_stress, 4e3)
    assert np.isclose(m.params([0.3, 0.7]).yield_stress, 0.3 * 4e3 + 0.7 * 1e3)
    assert 0.3 * 4e3 + 0.7 * 1e3 < m.params([0.45, 0.55]).yield_stress < 4e3


def test_rest_density_change_gives_F_r():
    """Switching particles to a phase of half the rest density doubles their rest volume:
    J_r = ρ⁰/ρ = 2, and a free, unloaded block grows to V = V0 J_e J_p J_r ≈ 2 V0."""
    light = mlsrk.NeoHookean(density=500, youngs_modulus=1e5, poisson_ratio=0.3)
    heavy = mlsrk.NeoHookean(density=1000, youngs_modulus=1e5, poisson_ratio=0.3)
    sim = mlsrk.Simulation(dim=2, spacing=0.02, domain=None, gravity=(0, 0), threads=1)
    sim.add(mlsrk.Box((0, 0), (0.2, 0.2)), mlsrk.Mixture(phases=[heavy, light]), concentration=[1, 0])
    m0 = sim.masses.copy()
    sim.set_concentrations([0.0, 1.0])
    sim.step()
    assert np.allclose(sim.mixing_J, 2.0)
    assert np.allclose(sim.masses, m0)
    J = np.linalg.det(sim.F)
    assert np.allclose(sim.volumes, sim.rest_volumes * J * sim.plastic_J * sim.mixing_J)
    for _ in range(300):
        sim.step()
    ratio = sim.volumes.sum() / sim.rest_volumes.sum()
    print(f"volume ratio after 300 steps {ratio:.3f}")
    assert abs(ratio - 2.0) < 0.1


def test_bad_parameters_are_named():
    for kw, name in [({"theta_c": 0.0}, "theta_c"), ({"theta_c": -0.1}, "theta_c"),
                     ({"theta_s": 0.0}, "theta_s"), ({"hardening": -1}, "hardening"),
                     ({"youngs_modulus": -1}, "youngs_modulus")]:
        with pytest.raises(ValueError, match=name):
            mlsrk.Snow(**kw)
    for phi in (0.0, 90.0, -5.0, 120.0, float("nan")):
        with pytest.raises(ValueError, match="friction_angle"):
            mlsrk.Sand(friction_angle=phi)
    with pytest.raises(ValueError, match="cohesion"):
        mlsrk.Sand(cohesion=-1.0)
    with pytest.raises(ValueError, match="yield_stress"):
        mlsrk.VonMises(yield_stress=0.0)
    with pytest.raises(ValueError, match="phases"):
        mlsrk.Mixture(phases=[mlsrk.Sand(), mlsrk.Snow()])
    with pytest.raises(ValueError, match="phases"):
        mlsrk.Mixture(phases=[mlsrk.Sand()] * 5)
    with pytest.raises(ValueError, match="rule"):
        mlsrk.Mixture(phases=[mlsrk.Sand()], rule="max")
    mix = mlsrk.Mixture(phases=[mlsrk.Sand(), mlsrk.Sand(friction_angle=20)])
    sim = mlsrk.Simulation(dim=2, spacing=0.05, domain=((0, 0), (1, 1)))
    with pytest.raises(ValueError, match="sum to 1"):
        sim.add(mlsrk.Box((0, 0), (0.3, 0.3)), mix, concentration=[0.5, 0.6])
    with pytest.raises(ValueError, match="2 entries"):
        sim.add(mlsrk.Box((0, 0), (0.3, 0.3)), mix, concentration=[1.0])
    with pytest.raises(ValueError, match="concentration is only for Mixture"):
        sim.add(mlsrk.Box((0, 0), (0.3, 0.3)), mlsrk.Sand(), concentration=[1.0])
    sim.add(mlsrk.Box((0, 0), (0.3, 0.3)), mix, concentration=[0.5, 0.5])
    with pytest.raises(ValueError, match="sum to 1"):
        sim.set_concentrations(lambda x: np.full((len(x), 2), 0.7))


def test_sand_repose_angle():
    """Quick version of benchmarks/sand_repose.py (dx = 0.01 instead of 0.005).
    Sliding friction: a sheared layer on a slope φ − 10° decelerates with μ = tan φ, i.e.
    tan⁻¹ μ within 2° of φ (measured 29.1° at φ = 30°, 38.9° at 40°; with the plain
    Mohr–Coulomb cone it was tan⁻¹ sin φ = 26.6° at 30°). Static: a heap at φ − 3° stands
    (mean flank within 1.5°). Dynamic: a heap started at φ + 10° slumps to a flank angle
    between 0.65 φ and φ (measured 23-25° at φ = 30°; the rate-independent flowing layer
    runs out past the static limit, see the benchmark)."""
    sys.path.insert(0, os.path.join(HERE, "..", "..", "benchmarks"))
    from sand_repose import heap, slide
    t0 = time.perf_counter()
    slid = {phi: np.degrees(np.arctan(slide(phi, phi - 10.0, dx=0.01)[0])) for phi in (30.0, 40.0)}
    hold, _ = heap(30.0, 27.0, until=0.5)
    slump, sim = heap(30.0, 40.0, until=1.5)
    print(f"sliding friction angles {slid}, hold {np.round(hold, 1)}, slump {np.round(slump, 1)}, "
          f"{time.perf_counter() - t0:.1f} s")
    assert all(abs(a - phi) < 2.0 for phi, a in slid.items())
    assert np.mean(hold) >= 27.0 - 1.5
    assert all(0.65 * 30.0 <= a <= 30.0 for a in slump)


@pytest.mark.parametrize("dim", [2, 3])
def test_mu_i_return_lands_on_the_rate_dependent_cone(dim):
    """With μ(I) the return solves δγ = ‖ε̂_trial‖ − α(I) P with I = √2 δγ d √(ρ/p)/Δt:
    checked against that equation on random trial states (Hencky strains from the
    returned F); volume unchanged (no dilatancy), energy not increased, the state between
    the static cone (rate independent, below) and the trial; and μ(I) off gives the
    rate-independent projection bit for bit."""
    sand = mlsrk.Sand(friction_angle=25.0, dynamic_friction_angle=35.0, grain_diameter=2e-3)
    p = sand.to_core()
    static = mlsrk.Sand(friction_angle=25.0).to_core()
    F = trial_states(dim)
    F[::2] *= 0.995  # more states under pressure
    Jp = np.ones(len(F))
    dt = 1e-4
    F1, _ = _core.return_mapping(p, F, Jp, dt)
    F0, _ = _core.return_mapping(static, F, Jp, dt)
    # Off: the rate-independent projection, also with a grain diameter but no angle gain.
    off = mlsrk.Sand(friction_angle=25.0).to_core()
    off.grain_diameter = 2e-3
    assert np.array_equal(_core.return_mapping(off, F, Jp, dt)[0], F0)

    def hencky(G):
        s = np.linalg.svd(G, compute_uv=False)
        e = np.log(np.maximum(np.abs(s), 1e-300))
        return e.sum(axis=1), np.linalg.norm(e - e.mean(axis=1, keepdims=True), axis=1)

    t0, n0 = hencky(F)
    t1, n1 = hencky(F1)
    tr_static, n_static = hencky(F0)
    alpha = (lambda phi: np.tan(np.radians(phi)) / np.sqrt(2.0)) if dim == 2 else \
        (lambda phi: np.sqrt(2.0) * np.tan(np.radians(phi)) / 3.0)
    stiff = dim * p.lambda_ + 2.0 * p.mu
    P = stiff / (2.0 * p.mu) * (-t0)
    pressure = stiff * (-t0) / dim
    flowing = (np.linalg.det(F) > 1e-6) & (t0 < -1e-4) & (n_static < n0 - 1e-9)
    dgamma = n0 - n1
    with np.errstate(invalid="ignore", divide="ignore"):  # states under tension: not used
        I = np.sqrt(2.0) * dgamma * sand.grain_diameter * np.sqrt(sand.density / pressure) / dt
    a_I = alpha(25.0) + (alpha(35.0) - alpha(25.0)) * I / (I + sand.inertial_number_i0)
    resid = np.abs(dgamma - (n0 - a_I * P))[flowing]
    print(f"dim {dim}: {flowing.sum()} flowing states, max residual {resid.max():.1e}, "
          f"δγ/δγ_static {np.median(dgamma[flowing] / (n0 - n_static)[flowing]):.3f}")
    assert flowing.sum() > 200
    assert resid.max() < 1e-12
    assert np.allclose(t1[flowing], t0[flowing], atol=1e-12)  # no dilatancy
    assert np.all(n1[flowing] >= n_static[flowing] - 1e-15) and np.all(n1[flowing] < n0[flowing])
    e0 = _core.energy_density(p, F, Jp)
    e1 = _core.energy_density(p, F1, Jp)
    assert np.all(e1[flowing] <= e0[flowing] + 1e-12 * p.mu)


def test_mu_i_layer_reaches_bagnold_flow():
    """Quick version of benchmarks/sand_mu_i.py (dx = 0.005, 5 s, the defaults). A layer
    with μ(I) (φ = 20°, φ_2 = 33°, I0 = 0.279, d = 1 cm) flowing from rest down a rough 26°
    slope reaches Bagnold's steady flow (GDR MiDi 2004): mean velocity within 3 % of
    (3/5)·(2/3)(I_θ/d)√(g cos θ) h^{3/2} (measured 0.8 % below; 0.4 % below without the
    grain contact), the profile in the upper three quarters within 10 % (measured 8.1 %),
    the depth steady within 1 % (measured 0.2 %), steady: the last second adds 1.3 %.
    At dx = 0.01 the layer is 8 particles deep and the grain contact costs it: 11 % below
    Bagnold with a depth 3.5 % dilated by 5 s, against 8 % below and steady without it
    (docs/design.md §7). Control: without μ(I) the same layer keeps accelerating at
    g (sin θ − tan φ cos θ) = 1.09 m/s² (measured 1.94 m/s at 2 s; asserted > 1.5)."""
    sys.path.insert(0, os.path.join(HERE, "..", "..", "benchmarks"))
    from sand_mu_i import CASE, bagnold, inclined_layer, profile
    dx, depths = 0.005, []
    ts, means, sim = inclined_layer(dx, until=5.0, blending=0.98, depths=depths)
    assert sim.params.filter == 0.3 and sim.params.blending == 0.98  # the defaults
    assert sim.params.grain_contact == 1.0
    h, z, u = profile(sim, dx)
    ub = bagnold(z, h)
    upper = z > 0.25 * h
    ref = 0.6 * float(bagnold(h, h))
    print(f"mean {np.round(means, 3)} vs Bagnold {ref:.3f}; profile {np.round(u, 3)} vs "
          f"{np.round(ub, 3)}; depths {np.round(depths, 4)}")
    assert abs(means[-1] / ref - 1.0) < 0.03
    assert np.max(np.abs(u[upper] / ub[upper] - 1.0)) < 0.10
    assert np.all(np.diff(means) > -1e-3)  # from rest up to the steady state, no overshoot
    assert means[-1] < 1.02 * means[-5]  # steady: the last second adds < 2 %
    assert np.all(np.abs(np.array(depths) / CASE["h"] - 1.0) < 0.01)
    _, free, _ = inclined_layer(0.01, until=2.0, blending=1.0, mu_i=False)
    assert free[-1] > 1.5 and free[-1] > 2.0 * means[-1]


def test_mu_i_layer_stays_steady_without_blending():
    """With blending = 1 and the default pair filter the layer (dx = 0.005) stays steady to
    5 s (depth within 0.8 %, the mean still rising by 0.2 % per 0.25 s), where without the
    filter its particles pair up after ~3.5 s
    (test_mu_i_layer_breaks_down_without_blending_and_filter). At dx = 0.01 the grain
    contact dilates it: depth 3.8 % over by 5 s (docs/design.md §7)."""
    sys.path.insert(0, os.path.join(HERE, "..", "..", "benchmarks"))
    from sand_mu_i import CASE, inclined_layer
    depths = []
    _, means, _ = inclined_layer(0.005, until=5.0, blending=1.0, depths=depths)
    print(f"means {np.round(means, 3)}, depths {np.round(depths, 4)}")
    assert np.all(np.abs(np.array(depths) / CASE["h"] - 1.0) < 0.015)
    assert np.all(np.diff(means) > -1e-3) and means[-1] < 1.1 * means[len(means) // 2]


@pytest.mark.xfail(strict=True, reason=(
    "known bug: a sheared sand layer with neither velocity blending nor the pair filter "
    "does not stay steady: the μ(I) layer follows Bagnold to ~3.5 s, then its particles "
    "pair up, the layer compacts (depth 0.080 -> 0.040 m at dx = 0.005) and its speed runs "
    "away (benchmarks/sand_mu_i.py breakdown_time)"))
def test_mu_i_layer_breaks_down_without_blending_and_filter():
    sys.path.insert(0, os.path.join(HERE, "..", "..", "benchmarks"))
    from sand_mu_i import CASE, inclined_layer
    depths = []
    _, means, _ = inclined_layer(0.01, until=5.0, blending=1.0, depths=depths, filter=0.0)
    print(f"means {np.round(means, 3)}, depths {np.round(depths, 4)}")
    assert np.all(np.abs(np.array(depths) / CASE["h"] - 1.0) < 0.03)
    assert np.all(np.diff(means) > -1e-3) and means[-1] < 1.1 * means[len(means) // 2]


def test_mu_i_parameters_are_checked():
    with pytest.raises(ValueError, match="dynamic_friction_angle"):
        mlsrk.Sand(friction_angle=30.0, dynamic_friction_angle=25.0, grain_diameter=1e-3)
    with pytest.raises(ValueError, match="grain_diameter"):
        mlsrk.Sand(dynamic_friction_angle=40.0, grain_diameter=0.0)
    with pytest.raises(ValueError, match="go together"):
        mlsrk.Sand(dynamic_friction_angle=40.0)
    with pytest.raises(ValueError, match="inertial_number_i0"):
        mlsrk.Sand(inertial_number_i0=-1.0)


def test_quasi_static_pile_stands_at_the_friction_angle():
    """Quick version of `benchmarks/sand_repose.py --cases quasi-static` (dx = 0.01 instead
    of 0.005). The repose angle of a slowly built pile: a 0.15 × 0.25 m column (φ = 30°) on
    a sticky floor between two frictionless gates lifted at 0.02 m/s, with velocity damping
    20 /s so that the sand leaving under the gates builds the heap quasi-statically. Its
    flanks (mean of both, fitted between 20 % and 80 % of the height) must lie within 20 %
    of φ. Measured with the grain contact (the default): 27.6° here (flanks 26.7° / 28.6°,
    packing 1.01), 29.6° at dx = 0.005 (packing 1.06). Before it, with the default
    kernel_scale 0.99: 25.2° here (flanks 22.1° / 28.4°),
    23.9° / 26.4° / 32.5° for damping 10 / 30 / 40 /s; 27.4° at dx = 0.0075 and 27.5° at
    dx = 0.005 (the benchmark's resolution). With kernel_scale 1: 27.5° here, 26.8° at
    dx = 0.005 (docs/design.md §13). Earlier (kernel_scale 1): 28.7° here, 29.3° / 31.4°
    with the lattice jittered by 1e-4 m (seeds 1, 2); at dx = 0.005 the benchmark gave
    18.9° / 29.1° / 37.6° at φ = 20° / 30° / 40°. Undamped, the run-out of the collapsing column leaves the
    flanks 5–20 % lower (no rate-dependent friction: the benchmark's docstring).
    Run at cfl 0.25: with the conservative scheme's particle mass the outer grains of the
    heap respond up to 1.3× faster than with the talk's lumped mass and at cfl 0.4 kept
    jittering (KE 1.2e-3 J, flanks 26.5° / 22.3°); at 0.25: 26.8° / 26.4°, KE 6e-4 J
    (docs/design.md §7)."""
    from mlsrk.validation import repose_angle
    r = repose_angle(30.0, 0.01, damping=20.0, threads=1, solver={"cfl": 0.25})
    print(f"quasi-static pile: flanks {np.round(r['flank_angles'], 2)}, packing "
          f"{r['packing']:.2f}, {r['steps']} steps, {r['wall_seconds']:.1f} s")
    assert r["simulation"].kinetic_energy() < 1e-3  # at rest
    assert abs(r["error"]) < 0.2 and r["repose_angle"] == pytest.approx(np.mean(r["flank_angles"]))


@pytest.mark.parametrize("rotation", [30.0, 45.0])
def test_sand_sticky_floor_grips_any_particle_arrangement(rotation):
    """A sticky floor is rough for sand however its particles sit: an 8-row layer (φ = 30°,
    dx = 0.01) on a lattice rotated against the floor, started at 0.6 m/s on a 20° slope,
    decelerates with the friction tan φ, like the aligned layer of test_sand_repose_angle.
    With the sticky wall images' stress mirrored (R σ Rᵀ) the floor held only the particles
    within the contact distance: μ = 0.84 / 0.34 tan φ at 30° / 45° (0.975 / 0.98 now)."""
    g, dx, L, thick, u0, phi = 9.81, 0.01, 0.2, 0.08, 0.6, 30.0
    th = np.radians(20.0)
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (L, 0.5)), periodic=(True, False),
                           gravity=(g * np.sin(th), -g * np.cos(th)), walls="sticky", threads=1)
    a = np.radians(rotation)
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    k = np.arange(-60, 61)
    I, J = np.meshgrid(k, k)
    P = ((np.c_[I.ravel(), J.ravel()] + 0.5) * dx) @ R.T
    P = P[(P[:, 1] > 0.495 * dx) & (P[:, 1] < thick) & (P[:, 0] >= 0) & (P[:, 0] < L)]
    # Across the periodic seam the rotated lattice does not match: drop near duplicates.
    keep = np.ones(len(P), bool)
    for i in range(len(P)):
        d = P[keep] - P[i]
        d[:, 0] -= L * np.round(d[:, 0] / L)
        if np.count_nonzero(np.hypot(d[:, 0], d[:, 1]) < 0.6 * dx) > 1:
            keep[i] = False
    P = P[keep]
    sim.add_particles(P, L * thick / len(P), mlsrk.Sand(friction_angle=phi), velocity=(u0, 0.0))
    ts = np.arange(0.02, 0.3 + 1e-9, 0.02)
    us = []
    for t in ts:
        sim.advance(t)
        us.append(np.average(sim.velocities[:, 0], weights=sim.masses))
    us = np.array(us)
    sel = (ts >= 0.04) & (us > 0.15 * u0)
    mu = (-np.polyfit(ts[sel], us[sel], 1)[0] / g + np.sin(th)) / np.cos(th)
    print(f"rotation {rotation}°: μ / tan φ = {mu / np.tan(np.radians(phi)):.3f}")
    assert abs(mu / np.tan(np.radians(phi)) - 1.0) < 0.08


def test_sand_column_collapse_keeps_its_volume_and_does_not_pair():
    """Quick version of benchmarks/sand_collapse.py: a 2:1 column (φ = 30°, dx = 0.01,
    10 √(H0/g)) collapsing onto a rough floor keeps its area within 5 %, leaves ≤ 2 % of its
    particles within Δx/2 of another and comes to rest (max speed ≤ 1e-3 √(gH0)) (issue 12).
    Measured: area 0.985, none close, rest 2.5e-4, runout 1.88 L0 (Lube et al. 2005: 2.52;
    asserted > 0.7 of it). Control: without the grain contact (grain_contact = 0) the
    column pairs up: area 0.690, 34.5 % close, rest 1.6e-2 (docs/design.md §7)."""
    from mlsrk.validation import column_collapse
    r = column_collapse(2.0, 0.01)
    print(f"area {r['area']:.3f}, close {r['close']:.3f}, rest {r['rest']:.2e}, runout {r['runout']:.2f}")
    assert np.isfinite(r["simulation"].positions).all()
    assert abs(r["area"] - 1.0) < 0.05 and r["close"] <= 0.02 and r["rest"] <= 1e-3
    assert r["runout"] > 0.7 * r["runout_lube"]
    off = column_collapse(2.0, 0.01, grain_contact=0.0)
    print(f"without contact: area {off['area']:.3f}, close {off['close']:.3f}")
    assert off["area"] < 0.85 and off["close"] > 0.2


@pytest.mark.parametrize("kw,name", [({"aspect": 0.0}, "aspect"), ({"aspect": float("nan")}, "aspect"),
                                     ({"spacing": -0.01}, "spacing"), ({"duration": 0}, "duration"),
                                     ({"width": 0.01}, "column")])
def test_column_collapse_rejects_bad_input(kw, name):
    from mlsrk.validation import column_collapse
    with pytest.raises(ValueError, match=name):
        column_collapse(**kw)
