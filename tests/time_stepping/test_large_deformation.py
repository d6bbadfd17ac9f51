"""Large deformation without artificial fracture (issue 12 item 6, docs/design.md §12): the
total-Lagrangian formulation (sim.add(..., formulation="lagrangian")) keeps a strip
stretched to 3x in one piece with the analytic Neo-Hookean stress, gives the Saint-Venant
torque of a twisted bar, conserves both momenta, reproduces an affine motion's F exactly,
restarts bit for bit and validates its argument. The quick version of
benchmarks/large_deformation.py."""
import importlib.util
import os
import pathlib

import numpy as np
import pytest

import mlsrk
from mlsrk import _core

_ROOT = pathlib.Path(__file__).parents[2] / "benchmarks"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, _ROOT / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


bench = _load("large_deformation")
conservation = _load("conservation")
RUBBER = bench.RUBBER


def test_strip_stretched_three_times_stays_whole_with_the_analytic_stress():
    r = bench.strip("lagrangian", 0.005)
    bench.print_strip(r)
    assert r["failure"] is None and r["reached"] == 3.0
    for w in r["rows"]:
        # measured at this resolution (α = 10): gap ≤ 1.01, bond ≤ 1.15, |σ_xx err| ≤ 0.004,
        # lateral within 0.1 %, spread ≤ 0.032, clamp pull within 0.5–5 % (the early rows
        # still ring from the start of the pull)
        assert w["gap"] < 1.05, f"stretch {w['stretch']}: a crack opened (gap {w['gap']:.2f})"
        assert w["bond"] < 1.25, f"stretch {w['stretch']}: a bond stretched {w['bond']:.2f}× its F"
        assert abs(w["sxx_err"]) < 0.02, f"stretch {w['stretch']}: σ_xx off by {w['sxx_err']:+.3f}"
        assert abs(w["lateral_stretch"] / w["lateral_ref"] - 1) < 0.01
        assert w["sxx_spread"] < 0.05, f"stretch {w['stretch']}: σ_xx spread {w['sxx_spread']:.3f}"
        if w["stretch"] >= 1.5:
            assert abs(w["pull_err"]) < 0.04, f"stretch {w['stretch']}: clamp pull off by {w['pull_err']:+.3f}"


def test_updated_strip_fractures():
    """What the formulation fixes: the default scheme loses the strip's neighbours before
    it reaches 1.5x (pieces > 1, stress gone)."""
    r = bench.strip("updated", 0.005, stretches=(1.5,))
    bench.print_strip(r)
    assert r["failure"] is not None or r["rows"][0]["pieces"] > 1


def test_without_hourglass_control_the_strip_pairs_up():
    """What the hourglass control (default α = 10) fixes: at α = 0 the columns of the
    stretched strip pair up (zero-energy mode of nodal integration) and σ_xx is 5 % low."""
    r = bench.strip("lagrangian", 0.005, stretches=(1.5,), hourglass=0.0)
    bench.print_strip(r)
    assert r["rows"][0]["gap"] > 1.15 and r["rows"][0]["sxx_err"] < -0.03


def test_bar_torque_and_full_turn():
    r = bench.bar("lagrangian", 0.005, samples=8)
    bench.print_bar(r)
    assert r["failure"] is None and r["reached"] == pytest.approx(2 * np.pi)
    # measured at 4 particles across: 0.903 from the stress at θ ≤ 0.5, 0.937 from the
    # turning clamp's forces at the full turn (Saint-Venant G J θ / L)
    assert 0.85 < r["value"] < 1.0, f"small-twist torque ratio {r['value']:.3f}"
    last = r["rows"][-1]
    assert 0.88 < last["clamp_torque"] / last["torque_ref"] < 1.0
    for w in r["rows"]:
        assert w["gap"] < 1.05 and w["bond"] < 1.25 and w["min_J"] > 0.85


@pytest.mark.parametrize("dim,steps", [(2, 400), (3, 60)])
def test_lagrangian_body_keeps_momentum_and_angular_momentum(dim, steps):
    dP, dL, sim = conservation.tumbling_body(dim, steps, formulation="lagrangian")
    print(dim, dP, dL)
    assert dP < 1e-12 and dL < 1e-12
    assert sim.time * 5.0 > 0.01


@pytest.mark.parametrize("dim", [2, 3])
def test_affine_motion_gives_its_F(dim):
    """F_i = Σ_j (x_j − x_i) ⊗ ∇_X N_j(X_i) reproduces an affine map x = A X + b exactly
    (the linear-gradient correction), at every particle, the corners included."""
    sim = mlsrk.Simulation(dim=dim, spacing=0.01, gravity=[0.0] * dim, walls=None)
    sim.add(mlsrk.Box((0.0,) * dim, (0.06,) * dim), RUBBER, jitter=0.2, seed=1, formulation="lagrangian")
    rng = np.random.default_rng(0)
    A = np.eye(dim) + 0.4 * rng.standard_normal((dim, dim))
    sim.positions[:] = sim.reference_positions @ A.T + 0.3
    sim.internal_forces()  # rebuilds F from the positions
    err = np.abs(sim.F - A).max()
    print(dim, err)
    assert err < 1e-12


def _lagrangian_block(threads=1):
    sim = mlsrk.Simulation(dim=2, spacing=0.01, domain=((0, 0), (0.3, 0.3)), walls="slip",
                           threads=threads, reorder_interval=7)
    sim.add(mlsrk.Box((0.05, 0.02), (0.15, 0.08)), RUBBER, velocity=(1.0, -0.5), jitter=0.1,
            formulation="lagrangian")
    return sim


def test_restart_and_threads_are_bit_identical(tmp_path):
    """Reference positions are state: a restart rebuilds the same reference table (also
    after reorderings) and continues with the same bits; 2 threads give 1 thread's bits."""
    ref = _lagrangian_block()
    for _ in range(40):
        ref.step()
    saved = _lagrangian_block()
    for _ in range(20):
        saved.step()
    path = saved.save_checkpoint(tmp_path / "c.h5")
    back = _lagrangian_block()
    back.load_checkpoint(path)
    for _ in range(20):
        back.step()
    assert np.array_equal(back.positions, ref.positions)
    assert np.array_equal(back.velocities, ref.velocities)
    if _core.has_openmp and (os.cpu_count() or 1) >= 2:
        saved = _core.get_parallel_thresholds()
        _core.set_parallel_thresholds(0, 0)
        try:
            two = _lagrangian_block(threads=2)
            for _ in range(40):
                two.step()
        finally:
            _core.set_parallel_thresholds(*saved)
            mlsrk.set_num_threads(os.cpu_count() or 1)
        assert np.array_equal(two.positions, ref.positions)


def test_formulation_is_validated():
    sim = mlsrk.Simulation(dim=2, spacing=0.01)
    box = mlsrk.Box((0, 0), (0.05, 0.05))
    with pytest.raises(ValueError, match=r"formulation must be one of 'updated', 'lagrangian', got 'total'"):
        sim.add(box, RUBBER, formulation="total")
    with pytest.raises(ValueError, match=r"formulation='lagrangian' is for elastic solids.*got Fluid"):
        sim.add(box, mlsrk.Fluid(density=1000.0, bulk_modulus=1e5), formulation="lagrangian")
    with pytest.raises(ValueError, match=r"formulation='lagrangian' .*got VonMises"):
        sim.add(box, mlsrk.VonMises(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3,
                                    yield_stress=1e3), formulation="lagrangian")
    implicit = mlsrk.Simulation(dim=2, spacing=0.01, time_integration="implicit")
    with pytest.raises(ValueError, match=r"time_integration='explicit'"):
        implicit.add(box, RUBBER, formulation="lagrangian")


_SCENE = """
dim = 2
spacing = 0.01
end_time = 0.01
[materials.rubber]
type = "{kind}"
density = 1000.0
{params}
[[bodies]]
material = "rubber"
shape = "box"
lo = [0.1, 0.1]
hi = [0.2, 0.2]
formulation = "{formulation}"
"""
_RUBBER_KEYS = "youngs_modulus = 1e5\npoisson_ratio = 0.3"


def test_scene_file_formulation_key():
    from mlsrk.scene_file import SceneError, parse_scene
    sim = parse_scene(_SCENE.format(kind="NeoHookean", params=_RUBBER_KEYS, formulation="lagrangian")).build()
    assert sim.num_particles == 100 and np.all(np.asarray(sim.lagrangian) == 1)
    with pytest.raises(SceneError, match=r"bodies\[0\]\.formulation: expected one of 'updated', 'lagrangian', got 'total'"):
        parse_scene(_SCENE.format(kind="NeoHookean", params=_RUBBER_KEYS, formulation="total"))
    with pytest.raises(SceneError, match=r"bodies\[0\]: formulation='lagrangian' is for elastic solids.*got Fluid"):
        parse_scene(_SCENE.format(kind="Fluid", params="bulk_modulus = 1e5", formulation="lagrangian")).build()


def test_hourglass_parameter_is_validated():
    with pytest.raises(ValueError, match=r"hourglass"):
        mlsrk.Simulation(dim=2, spacing=0.01, hourglass=300.0)
    with pytest.raises(ValueError, match=r"hourglass"):
        mlsrk.Simulation(dim=2, spacing=0.01, hourglass=-1.0)


@pytest.mark.parametrize("walls", ["slip", None])
def test_skin_and_fresh_neighbor_lists_give_the_same_lagrangian_bits(walls):
    """The Lagrangian update runs after either neighbour path of Solver::neighbor_pass (the
    skin's filtered lists, the default, or a fresh build at neighbor_skin=0): a stretched,
    moving body gives the same bits on both, and the skin path was reused."""
    def run(skin):
        domain = ((0, 0), (0.3, 0.3)) if walls else None
        sim = mlsrk.Simulation(dim=2, spacing=0.01, domain=domain, walls=walls, gravity=(0.0, -9.81),
                               threads=1, neighbor_skin=skin)
        sim.add(mlsrk.Box((0.05, 0.05), (0.15, 0.09)), RUBBER, jitter=0.1, formulation="lagrangian",
                velocity=lambda x: np.stack([5.0 * (x[:, 0] - 0.1), np.zeros(len(x))], 1))
        for _ in range(60):
            sim.step()
        return sim
    skin, fresh = run(0.2), run(0.0)
    assert skin._solver.neighbor_reuses > 0 and fresh._solver.neighbor_reuses == 0
    assert np.array_equal(skin.positions, fresh.positions)
    assert np.array_equal(skin.velocities, fresh.velocities)
    assert np.array_equal(np.asarray(skin.F), np.asarray(fresh.F))


@pytest.mark.parametrize("dim", [2, 3])
def test_force_is_the_gradient_of_the_discrete_energy(dim):
    """Without the hourglass control, f_i = −Σ_j V0_j P_j ∇_X N_i(X_j) is exactly −∂/∂x_i of
    Σ_j V0_j ψ(F_j) (docs/design.md §12): central differences of sim.elastic_energy() on a
    jittered body under a large non-affine deformation (measured: 1e-10 of max |f|)."""
    sim = mlsrk.Simulation(dim=dim, spacing=0.01, gravity=[0.0] * dim, walls=None, hourglass=0.0,
                           threads=1, reorder_interval=0)  # storage order fixed between calls
    sim.add(mlsrk.Box((0.0,) * dim, (0.05,) + (0.04,) * (dim - 1)), RUBBER, jitter=0.2, seed=2,
            formulation="lagrangian")
    rng = np.random.default_rng(1)
    A = np.eye(dim) + 0.3 * rng.standard_normal((dim, dim))
    x0 = np.array(sim.reference_positions) @ A.T + 0.002 * rng.standard_normal((sim.num_particles, dim))
    sim.positions[:] = x0
    f = sim.internal_forces()
    h, err = 1e-7, 0.0
    for k in rng.choice(len(x0), 6, replace=False):
        for d in range(dim):
            energy = []
            for s in (1.0, -1.0):
                sim.positions[:] = x0
                sim.positions[k, d] += s * h
                sim.internal_forces()  # F from the positions
                energy.append(sim.elastic_energy())
            err = max(err, abs(-(energy[0] - energy[1]) / (2 * h) - f[k, d]) / np.abs(f).max())
    print(dim, err)
    assert err < 1e-7


def test_lagrangian_plate_period_against_plane_strain_fe():
    """The oscillating plate (mlsrk.validation.oscillating_plate) with plate and clamp added
    with formulation="lagrangian" at the default hourglass α = 10, 3 particles through the
    thickness (~4 s). Measured: T = 0.2583 s, +1.31 % from the plane-strain FE 0.2550 s
    (updated formulation: 0.2841 s, +11.4 %), energy 0.9971 of the start, J in 0.965–1.031.
    Tolerances: within 3 % of FE, energy within 1 %, J in [0.9, 1.1] (α = 1 gains energy ×5,
    α = 50 is 6 % short at n = 5)."""
    from mlsrk.validation import oscillating_plate
    r = oscillating_plate(3, formulation="lagrangian", threads=1)
    print(f"T={r['period']:.4f} s ({r['error_vs_fe']:+.2%} vs FE) E1/E0={r['energy_ratio']:.4f} "
          f"J {r['J_min']:.3f}-{r['J_max']:.3f}")
    assert abs(r["error_vs_fe"]) < 0.03
    assert abs(r["energy_ratio"] - 1.0) < 0.01
    assert 0.9 < r["J_min"] and r["J_max"] < 1.1
