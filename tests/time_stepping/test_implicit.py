"""time_integration="implicit" (cpp/include/mlsrk/time_stepping/implicit_step.hpp,
docs/design.md §11): the operator is the linearization of the explicit force, the solve
converges and reports, momentum is kept, a resting column stays at rest at 14 explicit
limits per step, an elastic plate keeps its period and never gains energy, the step is not
bound by the sound speed, a solve that cannot converge stops the run naming the step,
threads give the same bits, and the phase field runs with it."""

import os

import numpy as np
import pytest

import importlib.util
import pathlib

import mlsrk
from mlsrk import _core

# the tumbling body of benchmarks/conservation.py
_spec = importlib.util.spec_from_file_location(
    "conservation", pathlib.Path(__file__).resolve().parents[2] / "benchmarks" / "conservation.py")
conservation = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(conservation)

G = 9.81


def compressed_lattice(n=12, J=0.98, jitter=0.0, **kw):
    dx, c = 0.01, 20.0
    L = n * dx
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c)
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (L, L)), periodic=[True, True],
                           walls=None, gravity=[0.0, 0.0], threads=1, time_integration="implicit", **kw)
    sim.add(mlsrk.Box((0, 0), (L, L)), water, jitter=jitter, seed=1)
    sim.F[:] = np.sqrt(J) * np.eye(2)
    return sim


def test_operator_is_the_linearized_pair_force():
    """F(u) over a step ε equals the central difference of the explicit force when the
    positions move by ±ε u: on a compressed lattice the whole pressure is on the pair
    forces, whose Gauss–Newton Hessian plus radial stiffness the operator holds. The
    transverse stiffness c W'/r < 0 is left out (explicit, it cannot destabilize): measured
    10.2 % of the change, the projection 1.063."""
    sim = compressed_lattice()
    s = sim._solver
    s.compute_forces()  # sets the number-density references
    u = np.random.default_rng(0).normal(size=(sim.num_particles, 2))
    x0 = np.array(sim.positions)
    eps = 1e-6
    sim.positions[:] = x0 + eps * u
    s.compute_forces()
    fp = np.array(s.force)
    sim.positions[:] = x0 - eps * u
    s.compute_forces()
    fm = np.array(s.force)
    sim.positions[:] = x0
    fd = 0.5 * (fp - fm)
    F = s.linearized_force(u, eps)
    rel = np.linalg.norm(F - fd) / np.linalg.norm(fd)
    ratio = float((F * fd).sum() / (fd * fd).sum())
    print(f"relative difference {rel:.4f}, projection {ratio:.4f}")
    assert rel < 0.11
    assert 1.0 < ratio < 1.08  # an overestimate: the omitted transverse stiffness is negative


def tumbling(dim, steps):
    return conservation.tumbling_body(dim, steps, time_integration="implicit")


@pytest.mark.parametrize("dim,steps", [(2, 100), (3, 30)])
def test_momentum_kept_by_implicit_steps(dim, steps):
    """A tumbling jittered rubber body, 20 explicit limits per step: Σ m u and Σ x × m u to
    round-off (the residual's net momentum is removed per body; without that, 0.2 % and
    150 % over 300 steps at tolerance 1e-4)."""
    dP, dL, sim = tumbling(dim, steps)
    stats = sim.implicit_stats
    print(f"{dim}D: dP {dP:.2e}, dL {dL:.2e}, dt {sim.last_dt:.3g} s, {stats}")
    assert stats["solves"] == steps and stats["max_residual"] <= 1e-4
    assert dP < 1e-13
    assert dL < 1e-11


def test_resting_column_holds_still_at_large_steps():
    """A hydrostatic 2D water column (H = 0.4 m, H/Δx = 20, c = 10 √(2gH)) for 4 s: the
    steps grow from the explicit limit to dt_max (0.01 s, 35 explicit limits) by step 100.
    Measured 5.6e-6 √(gH) at 4 s (1.35e-4 Δx moved), the pressure 0.49 % off ρ g (H − y);
    6.5e-6 and 1.1e-4 Δx at 20 s (not growing)."""
    H, cells = 0.4, 20
    dx = H / cells
    c = 10 * np.sqrt(2 * G * H)
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c)
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (H / 2, 1.5 * H)), threads=1,
                           time_integration="implicit")
    sim.add(mlsrk.Box((0, 0), (H / 2, H)), water)
    sim.set_hydrostatic()
    explicit_dt = 0.4 * dx / c
    assert sim.stable_dt() == pytest.approx(explicit_dt)
    x0 = sim.positions[np.argsort(sim.ids)].copy()
    sim.advance(4.0)
    speed = float(np.linalg.norm(sim.velocities, axis=1).max() / np.sqrt(G * H))
    moved = float(np.linalg.norm(sim.positions[np.argsort(sim.ids)] - x0, axis=1).max() / dx)
    h = sim.positions[:, 1]
    ref = 1000.0 * G * (h.max() + 0.5 * dx - h)
    p_err = float(np.linalg.norm(sim.pressure - ref) / np.linalg.norm(ref))
    print(f"{sim.steps} steps: speed {speed:.2e} sqrt(gH), moved {moved:.2e} dx, pressure {p_err:.4f}")
    assert sim.steps < 450  # explicit: 13 900
    assert sim.stable_dt() > 30 * explicit_dt
    assert speed < 1e-5
    assert moved < 2e-4
    assert p_err < 0.0055


def test_step_grows_from_the_explicit_limit_to_the_motion_bound():
    """A viscous, stiff fluid moving at 1 m/s: the first implicit step is the explicit
    acoustic limit cfl Δx/(c + |u|) (not bound by Δx²/(4dν)), each next one at most 1.1×
    the last, until the motion bounds it: cfl Δx/|u| and the gravity bound."""
    dx = 0.005
    syrup = mlsrk.Fluid(density=1500.0, bulk_modulus=1500.0 * 30.0 ** 2, viscosity=50.0)
    kw = dict(dim=2, spacing=dx, domain=((0, 0), (0.5, 0.25)), threads=1)
    exp = mlsrk.Simulation(**kw)
    imp = mlsrk.Simulation(**kw, time_integration="implicit")
    for sim in (exp, imp):
        sim.add(mlsrk.Box((0, 0), (0.1, 0.2)), syrup)
        sim.velocities[:, 0] = 1.0
    nu = 50.0 / 1500.0
    assert exp.stable_dt() == pytest.approx(min(0.4 * dx / 31.0, 0.5 * dx * dx / (4 * nu)))
    assert imp.stable_dt() == pytest.approx(0.4 * dx / 31.0)
    dts = []
    for _ in range(40):
        imp.step()
        dts.append(imp.last_dt)
    growth = np.array(dts[1:]) / np.array(dts[:-1])
    assert growth.max() <= 1.1 * (1 + 1e-12)
    assert growth[:10].min() == pytest.approx(1.1)  # it does grow while nothing else binds
    u = float(np.linalg.norm(imp.velocities, axis=1).max())
    assert imp.stable_dt() == pytest.approx(min(0.4 * dx / u, 0.25 * np.sqrt(dx / G)))


def test_step_bound_survives_a_checkpoint(tmp_path):
    """The step grows from the last one's bound, which a checkpoint keeps: a resumed run
    takes the same steps as one never stopped."""
    def build():
        water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * 20.0 ** 2)
        sim = mlsrk.Simulation(dim=2, spacing=0.02, domain=((0, 0), (0.6, 0.4)), threads=1,
                               time_integration="implicit")
        sim.add(mlsrk.Box((0, 0), (0.2, 0.2)), water)
        sim.set_hydrostatic()
        return sim
    a = build()
    a.advance(0.01)
    a.save_checkpoint(tmp_path / "c.h5")
    saved_dt = a.stable_dt()
    assert saved_dt > 1.2 * 0.4 * 0.02 / 20.0  # grown past the explicit limit
    a.advance(0.05)
    b = build()
    b.load_checkpoint(tmp_path / "c.h5")
    assert b.stable_dt() == saved_dt
    b.advance(0.05)
    assert b.steps == a.steps
    np.testing.assert_array_equal(b.positions, a.positions)


def test_non_convergence_stops_the_run_naming_the_step():
    water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * 20.0 ** 2)
    sim = mlsrk.Simulation(dim=2, spacing=0.01, domain=((0, 0), (0.4, 0.3)), threads=1,
                           time_integration="implicit", implicit_max_iterations=2,  # 2 CG + 2 BiCGSTAB
                           implicit_tolerance=1e-10)
    sim.add(mlsrk.Box((0, 0), (0.1, 0.2)), water)
    sim.set_hydrostatic()
    with pytest.raises(mlsrk.DivergenceError, match=r"implicit solve did not converge at step 0 .*"
                                                    r"after 4 iterations, above implicit_tolerance"):
        sim.step()


def test_parameters_are_checked():
    with pytest.raises(ValueError, match="time_integration"):
        mlsrk.Simulation(dim=2, spacing=0.01, time_integration="backward")
    with pytest.raises(ValueError, match=r"implicit_tolerance must be in \(0\.0, 1\.0\), got 0\.0"):
        mlsrk.Simulation(dim=2, spacing=0.01, implicit_tolerance=0.0)
    with pytest.raises(ValueError, match="implicit_max_iterations"):
        mlsrk.Simulation(dim=2, spacing=0.01, implicit_max_iterations=0)


def test_elastic_plate_keeps_its_period_and_never_gains_energy():
    """The oscillating plate (E = 2e6 Pa, 3 cells through the thickness) with steps of 10
    elastic CFL limits: period within 2 % of the explicit run, energy never above its
    start (the θ-step, θ = 0.6, dissipates). Measured: 891 steps against 8832, period
    −0.10 % of the explicit one, energy 0.951 of its start at 0.35 s (explicit 0.998;
    backward Euler gave 0.923)."""
    import importlib
    op = importlib.import_module("mlsrk.validation.oscillating_plate")  # the package exports the function under the same name
    n = 3
    limit = 0.4 * (op.H_PLATE / n) / op.bulk_sound_speed()
    exp = op.oscillating_plate(n, t_end=0.35, threads=1)
    imp = op.oscillating_plate(n, t_end=0.35, threads=1, time_integration="implicit", dt_max=10 * limit)
    print(f"explicit {exp['steps']} steps period {exp['period']:.5f} energy {exp['energy_ratio']:.4f}; "
          f"implicit {imp['steps']} steps period {imp['period']:.5f} energy {imp['energy_ratio']:.4f}")
    assert imp["steps"] * 8 < exp["steps"]
    assert abs(imp["period"] / exp["period"] - 1.0) < 0.005
    assert 0.93 < imp["energy_ratio"] <= 1.0


def test_stiff_block_dropped_at_ten_elastic_limits_never_gains_energy():
    """A block (E = 1e7 Pa, 0.1 m, Δx = 1 cm) dropped 5 cm onto the floor with dt_max = 10
    explicit limits (benchmarks/implicit_steps.py's block case, to 0.15 s: through the
    impact): the total energy never rises above its start, in a tenth of the explicit steps.
    Measured: 465 steps (0.15 s is 4351 explicit limits), max E(t) − E0 = −2.9e-4 m g h."""
    dx, gap = 0.01, 0.05
    def block(**kw):
        sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (0.4, 0.4)), walls="separate",
                               threads=1, **kw)
        sim.add(mlsrk.Box((0.15, gap), (0.25, gap + 0.1)),
                mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e7, poisson_ratio=0.3))
        return sim
    limit = block().stable_dt()
    sim = block(time_integration="implicit", dt_max=10 * limit)
    energy = lambda: sim.kinetic_energy() + sim.gravitational_energy() + sim.elastic_energy()
    e0, scale = energy(), sim.masses.sum() * 9.81 * gap
    gains = []
    for t in np.linspace(0.01, 0.15, 15):
        sim.advance(t)
        gains.append((energy() - e0) / scale)
    print(f"{sim.steps} steps (explicit limit {limit:.3g} s: {0.15 / limit:.0f}), max gain {max(gains):.2e} m g h")
    assert max(gains) <= 0.0
    assert sim.steps * 9 < 0.15 / limit


@pytest.mark.skipif(not _core.has_openmp or (os.cpu_count() or 1) < 2, reason="needs OpenMP and 2 cores")
def test_same_bits_for_any_thread_count():
    def run(threads, thresholds):
        saved = _core.get_parallel_thresholds()
        _core.set_parallel_thresholds(*thresholds)
        try:
            water = mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * 20.0 ** 2)
            sim = mlsrk.Simulation(dim=2, spacing=0.005, domain=((0, 0), (0.4, 0.3)), threads=threads,
                                   time_integration="implicit")
            sim.add(mlsrk.Box((0, 0), (0.1, 0.2)), water)
            sim.set_hydrostatic()
            for _ in range(6):
                sim.step()
            o = np.argsort(sim.ids)
            return sim.positions[o].copy(), sim.velocities[o].copy()
        finally:
            _core.set_parallel_thresholds(*saved)
            mlsrk.set_num_threads(os.cpu_count() or 1)
    one = run(1, _core.get_parallel_thresholds())
    two = run(2, (0, 0))
    assert np.array_equal(one[0], two[0]) and np.array_equal(one[1], two[1])


def test_phase_field_and_summary_with_implicit_steps():
    """The mixture dam break (phase field, two fluids) runs with implicit steps: the
    concentration totals are kept and the run summary reports the solves."""
    from mlsrk import scenes
    scene = scenes.load("mixture_dam_break")
    scene.solver["time_integration"] = "implicit"
    sim = scene.build(threads=1)
    total0 = sim.phase_field_totals()
    summary = sim.run(until=0.05, fps=40, progress=False)
    assert summary.implicit["solves"] == summary.steps > 0
    assert "implicit:" in str(summary)
    assert np.allclose(sim.phase_field_totals(), total0, rtol=1e-12, atol=1e-15)


def test_default_scene_runs_with_implicit_steps():
    """The default scene with implicit steps, frame by frame to 0.5 s. With CG's global
    residual test alone (implicit_tolerance 1e-4) it ran away at t = 0.43 s: a lone splash
    particle at the ceiling went 3 -> 8 -> 1.9e8 m/s, its row unconverged inside a small
    global residual (docs/design.md §11). With the row test, measured: runs to 2 s in
    1129 steps (explicit 15550), 29 876 CG iterations."""
    import importlib.resources
    from mlsrk import scene_file
    path = importlib.resources.files("mlsrk") / "scenes" / "default.toml"
    text = path.read_text(encoding="utf-8") + '\n[solver]\ntime_integration = "implicit"\n'
    sim = scene_file.parse_scene(text, str(path)).build(threads=1)
    for t in np.arange(1, 16) / 30:  # to 0.5 s, frame by frame as `mlsrk run` does
        sim.advance(t)
    assert np.isfinite(sim.velocities).all()
    assert np.linalg.norm(sim.velocities, axis=1).max() < 2.0 * np.sqrt(2 * 9.81 * 0.4)
