"""Layered fluids start at rest (Simulation.set_hydrostatic, _overburden.py): the lower
layer carries the upper one's weight. Reference: p = ρ₂ g h₂ + ρ₁ g (h₁ − y) at the
bottom of an oil layer (h₂ = 0.15 m, 800 kg/m³) on water (h₁ = 0.2 m). Before the
overburden the water started at its own ρ₁ g (h₁ − y) and the bottom pressure swung
between 0.60 and 1.36 of the reference in the first 0.4 s."""
import numpy as np
import pytest

import mlsrk

DX, H_WATER, H_OIL = 0.01, 0.2, 0.15


def layered(pressure_form, scene_file=False, tmp_path=None):
    if scene_file:
        text = f"""
dim = 2
spacing = {DX}
end_time = 0.1
[domain]
lo = [0.0, 0.0]
hi = [0.4, 0.6]
walls = "separate"
[materials.water]
type = "Fluid"
density = 1000.0
bulk_modulus = 1.0e6
[materials.oil]
type = "Fluid"
density = 800.0
bulk_modulus = 8.0e5
[[bodies]]
material = "oil"
shape = "box"
lo = [0.0, {H_WATER}]
hi = [0.4, {H_WATER + H_OIL}]
hydrostatic = true
[[bodies]]
material = "water"
shape = "box"
lo = [0.0, 0.0]
hi = [0.4, {H_WATER}]
hydrostatic = true
[solver]
fluid_pressure = "{pressure_form}"
"""
        path = tmp_path / "layers.toml"
        path.write_text(text)
        return mlsrk.load_scene(path).build(threads=1)
    sim = mlsrk.Simulation(dim=2, spacing=DX, domain=((0, 0), (0.4, 0.6)), walls="separate",
                           fluid_pressure=pressure_form, threads=1)
    sim.add(mlsrk.Box((0, 0), (0.4, H_WATER)), mlsrk.Fluid(density=1000.0, bulk_modulus=1e6))
    sim.add(mlsrk.Box((0, H_WATER), (0.4, H_WATER + H_OIL)), mlsrk.Fluid(density=800.0, bulk_modulus=8e5))
    sim.set_hydrostatic()
    return sim


def bottom_pressure_ratio(sim):
    x, p = sim.positions, sim.pressure
    low = x[:, 1] < 3 * DX
    g = 9.81
    expected = g * (800.0 * H_OIL + 1000.0 * (H_WATER - x[low, 1]))
    return float(np.mean(p[low] / expected))


@pytest.mark.parametrize("pressure_form", ["number_density", "galerkin"])
def test_oil_on_water_starts_in_balance(pressure_form):
    sim = layered(pressure_form)
    x, mid = sim.positions, sim.material_ids
    # the oil settles onto the compressed water: one spacing between the layers' rows
    gap = (x[mid == 1, 1].min() - x[mid == 0, 1].max()) / DX
    assert gap == pytest.approx(1.0, abs=0.01)
    ratios = []
    for k in range(20):
        sim.advance(0.02 * (k + 1))
        ratios.append(bottom_pressure_ratio(sim))
    # measured: 0.999–1.000 (number density), 1.001–1.005 (Galerkin)
    assert min(ratios) > 0.99 and max(ratios) < 1.01, ratios
    assert np.abs(sim.velocities).max() < 0.01


def test_scene_file_layers_are_set_after_every_body(tmp_path):
    # the oil is listed first: its weight must still reach the water below
    sim = layered("number_density", scene_file=True, tmp_path=tmp_path)
    sim.advance(0.02)
    assert bottom_pressure_ratio(sim) == pytest.approx(1.0, abs=0.01)


def test_a_drop_above_the_pool_is_not_overburden():
    # A blob of water 0.1 m above the pool is falling, not resting: the pool starts at its
    # own ρ g (h − y).
    sim = mlsrk.Simulation(dim=2, spacing=DX, domain=((0, 0), (0.4, 0.6)), walls="separate", threads=1)
    pool = sim.add(mlsrk.Box((0, 0), (0.4, H_WATER)), mlsrk.Fluid(density=1000.0, bulk_modulus=1e6))
    sim.add(mlsrk.Box((0.1, 0.3), (0.3, 0.4)), mlsrk.Fluid(density=1000.0, bulk_modulus=1e6))
    sim.set_hydrostatic(pool)
    sim.step()
    x, p = sim.positions, sim.pressure
    low = x[:, 1] < 3 * DX
    assert np.mean(p[low] / (9810.0 * (H_WATER - x[low, 1]))) == pytest.approx(1.0, abs=0.01)


def test_set_hydrostatic_rejects_what_is_not_a_group():
    sim = layered("number_density")
    with pytest.raises(TypeError, match="ParticleGroup"):
        sim.set_hydrostatic([1, 2])


@pytest.mark.parametrize("dim", [2, 3])
def test_layers_across_any_gravity(dim):
    """The columns run along gravity, whatever its direction: 3D with gravity along −z, and
    2D with gravity along −x (the layers side by side). Measured: 0.9996 / 0.9995."""
    dx = 0.02 if dim == 3 else DX
    if dim == 3:
        gravity, lo, hi = (0, 0, -9.81), (0, 0, 0), (0.2, 0.2, 0.6)
        water, oil = mlsrk.Box((0, 0, 0), (0.2, 0.2, H_WATER)), mlsrk.Box((0, 0, H_WATER), (0.2, 0.2, H_WATER + H_OIL))
    else:
        gravity, lo, hi = (-9.81, 0), (0, 0), (0.6, 0.4)
        water, oil = mlsrk.Box((0, 0), (H_WATER, 0.4)), mlsrk.Box((H_WATER, 0), (H_WATER + H_OIL, 0.4))
    sim = mlsrk.Simulation(dim=dim, spacing=dx, domain=(lo, hi), gravity=gravity, walls="separate", threads=1)
    sim.add(water, mlsrk.Fluid(density=1000.0, bulk_modulus=1e6))
    sim.add(oil, mlsrk.Fluid(density=800.0, bulk_modulus=8e5))
    sim.set_hydrostatic()
    sim.advance(0.05)
    axis = dim - 1 if dim == 3 else 0
    x, p = sim.positions, sim.pressure
    low = x[:, axis] < 2 * dx
    # the layers as sampled (0.15 m is 7.5 spacings of 0.02: eight rows of oil in 3D)
    h = [np.ptp(x[sim.material_ids == k, axis]) + dx for k in (0, 1)]
    expected = 9.81 * (800.0 * h[1] + 1000.0 * (h[0] - x[low, axis]))
    assert np.mean(p[low] / expected) == pytest.approx(1.0, abs=0.005)
    assert np.abs(sim.velocities).max() < 1e-3


def test_set_hydrostatic_rejects_a_group_of_another_simulation():
    other = layered("galerkin")
    sim = layered("number_density")
    with pytest.raises(ValueError, match="belongs to another Simulation"):
        sim.set_hydrostatic(other._groups[0])
