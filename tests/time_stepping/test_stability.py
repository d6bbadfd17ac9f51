"""Stability: quick versions of benchmarks/stress.py: scenes built to break the
solver stay finite and keep their invariants, and where they do break, the failure is a
DivergenceError naming the step and the particle ids, never a silent NaN. The scenes are
the benchmark's own (imported from it), at coarse spacing and short times."""

import os
import sys

import numpy as np
import pytest

import mlsrk

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "benchmarks"))
import stress  # noqa: E402

CLEAR = r"step \d+.*ids \d+"


@pytest.fixture(autouse=True)
def one_thread():
    mlsrk.set_num_threads(1)
    yield


def show(r):
    keep = ("variant", "steps", "finite", "failure", "error_metric", "error")
    print({k: r[k] for k in keep}, {k: v for k, v in r.items() if k not in keep and isinstance(v, float)})


# ---- 1. jittered and clustered particles ----------------------------------------------
@pytest.mark.parametrize("body,jitter,cluster", [
    ("water", 0.45, 0), ("water", 0.0, 8), ("water", 0.45, 8),
    ("rubber", 0.45, 0), ("rubber", 0.0, 8), ("rubber", 0.45, 8)])
def test_jittered_and_clustered_bodies_stay_finite_and_keep_volume(body, jitter, cluster):
    """Jitter 0.45 Δx and/or 8 particles within 1e-6 Δx of one point, resting for 0.2 s:
    finite, volume within 0.2% of the start for water (0.5% for rubber, whose static sag
    is ~0.25%), no energy gained, speeds well below √(gH)."""
    r = stress.run_jitter(body, 2, 0.01, jitter, cluster, until=0.2)
    show(r)
    assert r["finite"], r["failure"]
    assert abs(r["error"]) < (2e-3 if body == "water" else 5e-3)
    assert r["energy_gain_over_MgH"] < 1e-3
    assert r["max_speed_over_sqrt_gH"] < 1.0


def test_jittered_clustered_3d_water_stays_finite():
    r = stress.run_jitter("water", 3, 0.025, 0.45, 8, until=0.05)
    show(r)
    assert r["finite"], r["failure"]
    assert abs(r["error"]) < 2e-3 and r["energy_gain_over_MgH"] < 1e-3


# ---- 2. colliding elastic bodies ------------------------------------------------------
@pytest.mark.parametrize("frac", [0.1, 0.5])
def test_colliding_disks_conserve_momentum(frac):
    """Two rubber disks meeting at ±frac·c (no gravity, no walls): momentum is conserved
    to round-off, energy does not grow by more than 2%, nothing inverts."""
    r = stress.run_collision(frac, 2, dx=0.01)
    show(r)
    assert r["finite"], r["failure"]
    assert r["error"] < 1e-8
    assert r["max_energy_over_E0"] < 1.02
    assert r["min_J"] > 0.2


def test_collision_at_sixteen_times_sound_speed_fails_with_a_clear_error():
    """At ±16c the disks shatter; the run diverges (step 27 today; the talk's scheme
    diverged at ±4c, step 45, and before the pair table at ±c; with kernel_scale 1 the
    conservative scheme diverged at ±8c, step 79; at the default 0.99 it runs through ±8c
    and ±12c with J down to 7e-7 and 9e-8), and it must do so with a DivergenceError
    naming the step and the ids, every state before it finite."""
    r = stress.run_collision(16.0, 2, dx=0.01)
    show(r)
    print(r["divergence_message"])
    assert not r["silent_nan"]
    assert r["divergence_message"] is not None, "expected this scene to diverge (the error path is what is tested)"
    assert r["clear_error"], r["divergence_message"]


# ---- 3. stiffness ratio 10^4 ----------------------------------------------------------
@pytest.mark.parametrize("stiff_on_top", [True, False])
def test_stiffness_ratio_1e4_in_contact(stiff_on_top):
    """E = 1e8 Pa on 1e4 Pa (and the reverse) for 0.05 s: finite, no energy gained, the
    soft block shortens by its static estimate within a factor 2 (mean over the second
    half), the stiff block stays rigid (|F − I| < 1e-3, 50× below the soft strain)."""
    r = stress.run_stiffness(stiff_on_top, dx=0.01, until=0.05)
    show(r)
    assert r["finite"], r["failure"]
    assert r["energy_gain_over_MgH"] < 1e-3
    assert 0.5 < r["error"] < 2.0
    assert r["max_stiff_strain"] < 1e-3
    assert r["min_J_soft"] > 0.8


# ---- 4. resting column ----------------------------------------------------------------
def test_resting_column_2000_steps():
    """Quick version of the 10^5-step column: after 2000 steps the water has not moved
    (drift < 0.01 Δx), kept its volume (1e-4) and gained no energy; its speed noise does
    not grow (last tenth ≤ 1.5 × first tenth)."""
    r = stress.run_rest("water", 10, 2000)
    show(r)
    assert r["finite"], r["failure"]
    assert r["error"] < 1e-2
    assert abs(r["volume_drift"]) < 1e-4
    assert r["energy_gain_over_MgH"] < 1e-6
    assert r["max_speed_last_tenth"] <= 1.5 * r["max_speed_first_tenth"]


# ---- 5. CFL factor --------------------------------------------------------------------
MATERIALS = stress.cfl_materials()


@pytest.mark.parametrize("name", list(MATERIALS))
def test_every_material_is_stable_at_cfl_1(name):
    """The largest factor Simulation accepts (cfl = 1) keeps every material's drop test
    stable for 0.2 s: finite, energy gain ≤ 5% of M g h, |u| ≤ 2 √(2 g h)."""
    r = stress.run_cfl(name, MATERIALS[name], 1.0)
    show(r)
    assert r["stable"], r["failure"]


def test_cfl_5_neo_hookean_fails_with_a_clear_error():
    """Five times the Courant limit: the rubber block diverges within a few dozen steps
    (step 13 today; the talk's scheme already at cfl 3, the conservative one runs through
    cfl 3), with a DivergenceError naming the step and the ids (never a silent NaN)."""
    r = stress.run_cfl("NeoHookean", MATERIALS["NeoHookean"], 5.0)
    show(r)
    assert not r["silent_nan"]
    assert r["divergence_message"] is not None, r["failure"]
    assert r["clear_error"], r["divergence_message"]


def test_finite_runaway_is_caught_by_the_time_step_check():
    """The fluid column at cfl = 2 (prescribed Δt) runs away while staying finite, which
    the core cannot know with a prescribed Δt; the first adaptive step must then stop it
    with the Δt-collapse DivergenceError naming the step and the fastest ids."""
    mat = MATERIALS["Fluid"]
    sim, top = stress.cfl_scene("Fluid", mat, 0.01, cfl=1.0)
    dt = stress.cfl_dt(2.0, mat.sound_speed)
    speed = lambda s: np.linalg.norm(s.velocities, axis=1).max()  # noqa: E731
    for _ in range(300):
        sim.step(dt(sim))
        if speed(sim) > 1e4 * np.sqrt(2 * 9.81 * top):
            break
    print(f"step {sim.steps}: |u|max = {speed(sim):.3g} m/s, finite = {stress.state_finite(sim)}")
    assert stress.state_finite(sim) and speed(sim) > 1e4 * np.sqrt(2 * 9.81 * top)
    with pytest.raises(mlsrk.DivergenceError, match=CLEAR):
        sim.step()


# ---- 6. a particle far from all others ------------------------------------------------
@pytest.mark.parametrize("dim,until", [(2, 0.01), (3, 0.005)])
def test_lone_particle_far_away_or_thrown(dim, until):
    """A particle 1e4 Δx or 1e7 Δx away rests on the floor and leaves the block's motion
    unchanged to round-off; one thrown at 1e3 m/s flies ballistically (within 1e-3 Δx)."""
    recs = {r["variant"]: r for r in stress.run_far(dim, until)}
    for r in recs.values():
        show(r)
        assert r["finite"], (r["variant"], r["failure"])
    for v in ("far 1e4 dx", "far 1e7 dx"):
        assert recs[v]["block_deviation_spacings"] < 1e-9
        assert recs[v]["error"] < 1e-3 and recs[v]["lone_speed"] < 1e-3
    thrown = recs["thrown 1e3 m/s"]
    assert thrown["error"] < 1e-3
    assert thrown["lone_speed"] == pytest.approx(1000.0, rel=1e-3)


def test_resting_column_stays_at_rest_for_20000_steps():
    """A 5 × 10 hydrostatic column (8 s simulated) for 20000 steps. With the talk's
    rate-form pressure it overturned (0.19 m/s at step 20000, 1.48 Δx moved); with the
    default number-density pressure: 7.6e-5 Δx moved, 1.6e-5 √(gH) over the last tenth
    (measured). Bounds: 1e-3 Δx and 1e-4 √(gH)."""
    r = stress.run_rest("water", 5, 20000)
    show(r)
    assert r["finite"], r["failure"]
    assert r["error"] < 1e-3
    assert r["max_speed_last_tenth"] < 1e-4 * r["speed_scale_sqrt_gH"]


def test_galton_board_runs_to_its_end_time_and_loses_energy():
    """The built-in galton_board scene (with its pair filter 0.3) to its end time 1.5 s
    (~15 s, 13 000 steps). Measured: the fastest particle at 6.1 m/s (a free fall from
    the reservoir: 5 m/s), the energy (kinetic + potential per unit mass) falling to 0.087
    of the start as the water settles in the bins. Without the filter it gains energy
    (15–20 m/s, back to 1.09 of the start by 1.5 s), and when the blending's share
    followed each step's Δt instead of its bound it ran away at t = 1.18 s."""
    sim = mlsrk.scenes.load("galton_board").build(threads=1)

    def energy():
        u, y = np.asarray(sim.velocities), np.asarray(sim.positions)[:, 1]
        return float(np.sum(0.5 * np.sum(u * u, axis=1) + 9.81 * y))

    e0, worst, history = energy(), 0.0, []
    for k in range(1, 16):
        sim.advance(0.1 * k)
        worst = max(worst, float(np.linalg.norm(sim.velocities, axis=1).max()))
        history.append(energy() / e0)
    print(f"galton_board: {sim.steps} steps, max speed {worst:.2f} m/s, energy / start "
          f"{', '.join(f'{e:.3f}' for e in history)}")
    assert np.isfinite(sim.positions).all() and worst < 7.5
    assert history[-1] < 0.11 and all(b <= a * 1.02 for a, b in zip(history, history[1:]))
