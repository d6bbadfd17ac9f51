"""A lone particle (at most d neighbours) meets its own wall image inside the kernel
support, and the two stresses repel it elastically before it reaches contact_distance:
before the fix a sand grain dropped on a sticky floor bounced back at 0.95 of its impact
speed, forever (docs/design.md §6). Non-fluid lone particles now get the contact
conditions from 1.2 a, so that they land."""
import numpy as np
import pytest

import mlsrk


def _drop(material, contact, dim=2, velocity=0.3):
    """One particle started 0.05 m above a floor collider at `velocity` along x; its
    heights and velocities every 0.01 s for 0.6 s."""
    dx = 0.01
    hi = (1.0, 0.3) if dim == 2 else (1.0, 0.3, 0.3)
    sim = mlsrk.Simulation(dim=dim, spacing=dx, domain=((0.0,) * dim, hi), walls="slip", threads=1)
    sim.add_collider(mlsrk.Box((-0.1,) * dim, (1.1,) * (dim - 1) + (0.0,)), contact=contact)
    start = (0.1, 0.05) if dim == 2 else (0.1, 0.15, 0.05)
    sim.add(mlsrk.Box(start, tuple(s + dx for s in start)), material,
            velocity=(velocity,) + (0.0,) * (dim - 1))
    assert sim.num_particles == 1
    heights, speeds = [], []
    for k in range(1, 61):
        sim.advance(0.01 * k)
        heights.append(sim.positions[0, -1])
        speeds.append(sim.velocities[0].copy())
    return sim, np.array(heights), np.array(speeds)


@pytest.mark.parametrize("dim", [2, 3])
def test_lone_grain_lands_and_stops_on_a_sticky_floor(dim):
    # measured: it lands at 1.19 Δx (the reach 1.2 a, a = 0.99 Δx) and stays; before it
    # bounced between 0.010 and 0.057 m
    sim, heights, speeds = _drop(mlsrk.Sand(), "sticky", dim)
    reach = 1.2 * sim.params.kernel_scale * sim.spacing
    assert np.all(heights[25:] <= reach + 1e-12)
    assert np.ptp(heights[25:]) < 1e-9
    assert np.abs(speeds[25:]).max() < 1e-12


def test_lone_grain_slides_on_a_slip_floor_without_bouncing():
    sim, heights, speeds = _drop(mlsrk.Sand(), "slip")
    assert np.ptp(heights[25:]) < 1e-9
    assert np.abs(speeds[25:, 1]).max() < 1e-12
    assert speeds[-1, 0] == pytest.approx(0.3, rel=1e-12)  # no friction: it keeps its speed


def test_no_grain_skates_away_from_a_collapsed_column():
    """A 4:1 column (dx = 0.01, 10 √(H0/g)): the grains flung off the flow, beyond the
    column's footprint x > L0, land and stop. Measured: 2 such grains at the end, at
    1e-12 √(gH0), runout 4.40 L0 (the farthest grain); before the fix a lone grain still
    skated at 0.12 √(gH0), 0.8 Δx above the floor, and set the runout to 5.37 L0."""
    from mlsrk.validation import column_collapse
    from mlsrk.validation.neighbours import neighbour_counts
    r = column_collapse(4.0, 0.01)
    sim = r["simulation"]
    counts = neighbour_counts(sim.positions, 2.0 * sim.params.kernel_scale * sim.spacing)
    speed = np.linalg.norm(sim.velocities, axis=1) / np.sqrt(9.81 * 0.4)
    lone = (counts < sim.dim + 1) & (sim.positions[:, 0] > 0.1)  # L0 = H0 / 4
    print(f"lone grains {lone.sum()}, their top speed {speed[lone].max(initial=0):.2e}, runout {r['runout']:.2f}")
    assert speed[lone].max(initial=0.0) <= 1e-3
    assert r["runout"] < 1.2 * r["runout_lube"]


def test_sand_column_of_low_aspect_ratio_comes_to_rest():
    """Issue 12's rest criterion on the shallow columns (max speed ≤ 1e-3 √(gH0) over the
    last tenth of 10 √(H0/g)). Measured at dx = 0.01: 4.1e-4 (a = 0.5) and 6.5e-5 (a = 1)."""
    from mlsrk.validation import column_collapse
    for aspect in (0.5, 1.0):
        r = column_collapse(aspect, 0.01)
        print(f"a = {aspect}: rest {r['rest']:.2e}, area {r['area']:.3f}, runout {r['runout']:.2f}")
        assert r["rest"] <= 1e-3


def test_lone_grain_falls_away_from_a_rising_slip_gate():
    """The lone reach only stops an approach: a grain 1 Δx below the face of a slip box
    that rises at 0.02 m/s falls freely (0.1 s: ½ g t² = 0.049 m). Before, the slip
    condition held its normal velocity to the box's and it rode up with it, 1 Δx below the
    face (the stray grains at the top of benchmarks/sand_repose.py's poured heaps)."""
    dx = 0.01
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (0.2, 0.5)), walls="slip", threads=1)
    sim.add_collider(mlsrk.Box((0.05, 0.31), (0.15, 0.35)), contact="slip", velocity=(0.0, 0.02))
    sim.add_particles([[0.1, 0.30]], dx * dx, mlsrk.Sand())
    sim.advance(0.1)
    y = float(sim.positions[0, 1])
    print(f"grain at y = {y:.4f} (free fall: {0.30 - 0.5 * 9.81 * 0.01:.4f})")
    assert y == pytest.approx(0.30 - 0.5 * 9.81 * 0.1 ** 2, abs=2e-3)
