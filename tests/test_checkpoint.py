"""Checkpoints restore the whole evolving state: stopping, restoring into a freshly built
simulation and continuing gives the same bits as never stopping (fixed thread count)."""

import h5py
import numpy as np
import pytest

import mlsrk
from mlsrk.checkpoint import STATE_FIELDS


def build(dim):
    mlsrk.set_num_threads(1)
    lo, hi = (0.0,) * dim, (0.5,) * (dim - 1) + (0.4,)
    # reorder_interval 7: storage is reordered between the checkpoint and the end, which
    # the step count (restored) schedules.
    sim = mlsrk.Simulation(dim=dim, spacing=0.05, domain=(lo, hi), reorder_interval=7)
    sim.add(mlsrk.Box(lo, (0.2,) * (dim - 1) + (0.25,)),
            mlsrk.Fluid(density=1000.0, bulk_modulus=1e5))
    sim.set_hydrostatic()
    sim.add(mlsrk.Sphere((0.35,) * (dim - 1) + (0.2,), 0.08),
            mlsrk.NeoHookean(density=800.0, youngs_modulus=5e4, poisson_ratio=0.3),
            velocity=(-0.3,) + (0.0,) * (dim - 1))
    # A moving collider: its position is state too.
    sim.add_collider(mlsrk.Box((0.4,) + (0.0,) * (dim - 1), (0.5,) + (0.1,) * (dim - 1)),
                     velocity=(-0.5,) + (0.0,) * (dim - 1))
    return sim


@pytest.mark.parametrize("dim", [2, 3])
def test_restore_continues_bit_for_bit(tmp_path, dim):
    a = build(dim)
    a.advance(0.02)
    a.save_checkpoint(tmp_path / "c.h5", meta={"note": "mid"})
    a.advance(0.05)

    b = build(dim)
    assert b.load_checkpoint(tmp_path / "c.h5") == {"note": "mid"}
    assert b.steps > 7 and b.time == pytest.approx(0.02)
    b.advance(0.05)
    assert (a.steps, a.time) == (b.steps, b.time)
    for name in STATE_FIELDS:
        np.testing.assert_array_equal(getattr(a._solver, name), getattr(b._solver, name),
                                      err_msg=f"{dim}D {name}")
    np.testing.assert_array_equal(a.collider_position(0), b.collider_position(0))
    assert a.collider_position(0)[0] == pytest.approx(0.45 - 0.5 * 0.05)


def test_checkpoint_holds_every_state_array(tmp_path):
    sim = build(2)
    sim.advance(0.01)
    sim.save_checkpoint(tmp_path / "c.h5")
    with h5py.File(tmp_path / "c.h5") as f:
        assert set(f["particles"]) == set(STATE_FIELDS)
        np.testing.assert_array_equal(f["particles/F"][()], sim.F)
        assert f.attrs["steps"] == sim.steps and f.attrs["time"] == sim.time


def test_mismatched_scene_is_refused(tmp_path):
    sim = build(2)
    sim.save_checkpoint(tmp_path / "c.h5")
    other = mlsrk.Simulation(dim=2, spacing=0.05, domain=((0, 0), (0.5, 0.4)))
    other.add(mlsrk.Box((0, 0), (0.1, 0.1)), mlsrk.Fluid(density=1000.0, bulk_modulus=1e5))
    with pytest.raises(ValueError, match="particles"):
        other.load_checkpoint(tmp_path / "c.h5")


def test_checkpoint_without_the_density_reference_still_loads(tmp_path):
    """A checkpoint written before density_reference existed: the field is restored as 0,
    which the core reads as "set it from the state at the next step" (number_density.hpp),
    so the run continues close to the uninterrupted one instead of being refused."""
    a = build(2)
    a.advance(0.02)
    a.save_checkpoint(tmp_path / "c.h5")
    with h5py.File(tmp_path / "c.h5", "a") as f:
        del f["particles/density_reference"]
    a.advance(0.05)
    b = build(2)
    b.load_checkpoint(tmp_path / "c.h5")
    assert np.all(b._solver.density_reference == 0.0)
    b.advance(0.05)
    fluid = b.material_ids == 0  # the water (solids carry no reference)
    assert np.all(b._solver.density_reference[fluid] > 0.0)
    assert np.all(b._solver.density_reference[~fluid] == 0.0)
    order_a, order_b = np.argsort(a.ids), np.argsort(b.ids)
    drift = np.abs(a.positions[order_a] - b.positions[order_b]).max() / a.spacing
    print(f"largest position difference after 0.03 s: {drift:.2e} spacings")
    assert drift < 5e-3  # 1.15e-3 measured
