"""The energies, equation of state and sound speeds come from the core (material.hpp,
energy.hpp): each energy density's derivative is its stress (central finite differences),
the EOS inverse inverts the pressure, and Simulation.elastic_energy sums them."""

import numpy as np
import pytest

import mlsrk
from mlsrk import _core

FLUID = mlsrk.Fluid(density=1000.0, bulk_modulus=2e5, tension=True)
RUBBER = mlsrk.NeoHookean(density=800.0, youngs_modulus=1e5, poisson_ratio=0.3)


def psi(material, F):
    F = np.ascontiguousarray(F[None])
    return float(_core.energy_density(material.to_core(), F, np.ones(1))[0])


def sigma(material, F):
    return _core.cauchy_stress(material.to_core(), np.ascontiguousarray(F[None]), np.ones(1))[0]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("gamma", [1.0, 7.0])
def test_fluid_energy_is_the_potential_of_the_pressure(dim, gamma):
    """dψ/dJ = −p(J), so ψ stores the work of the pressure."""
    fluid = mlsrk.Fluid(density=1000.0, bulk_modulus=2e5, gamma=gamma, tension=True)
    h = 1e-6
    for J in (0.8, 0.95, 1.0, 1.1):
        F = lambda j: j ** (1.0 / dim) * np.eye(dim)
        dpsi = (psi(fluid, F(J + h)) - psi(fluid, F(J - h))) / (2 * h)
        p = -np.trace(sigma(fluid, F(J))) / dim
        print(dim, gamma, J, dpsi, -p)
        assert dpsi == pytest.approx(-p, rel=1e-6, abs=1e-3)


@pytest.mark.parametrize("dim", [2, 3])
def test_neo_hookean_energy_derivative_is_the_stress(dim):
    """P = ∂ψ/∂F by central differences, σ = P Fᵀ / J."""
    rng = np.random.default_rng(3)
    h = 1e-6
    for _ in range(5):
        F = np.eye(dim) + 0.2 * rng.standard_normal((dim, dim))
        if np.linalg.det(F) < 0.3:
            continue
        P = np.zeros((dim, dim))
        for a in range(dim):
            for b in range(dim):
                E = np.zeros((dim, dim))
                E[a, b] = h
                P[a, b] = (psi(RUBBER, F + E) - psi(RUBBER, F - E)) / (2 * h)
        np.testing.assert_allclose(P @ F.T / np.linalg.det(F), sigma(RUBBER, F),
                                   rtol=1e-6, atol=1e-3 * RUBBER.mu * 1e-3)


def test_eos_inverse_inverts_the_pressure():
    p = np.array([0.0, 10.0, 1e3, 5e4])
    J = _core.fluid_J_at_pressure(FLUID.to_core(), p)
    for dim in (2, 3):
        F = np.array([j ** (1.0 / dim) * np.eye(dim) for j in J])
        back = -np.trace(_core.cauchy_stress(FLUID.to_core(), F, np.ones(len(J))),
                         axis1=1, axis2=2) / dim
        np.testing.assert_allclose(back, p, rtol=1e-12, atol=1e-9)


def test_sound_speeds_are_the_cores():
    assert FLUID.sound_speed == pytest.approx(np.sqrt(2e5 / 1000.0), rel=1e-15)
    assert RUBBER.sound_speed == pytest.approx(np.sqrt((RUBBER.lam + 2 * RUBBER.mu) / 800.0), rel=1e-15)


def test_simulation_energy_sums_the_densities():
    sim = mlsrk.Simulation(dim=2, spacing=0.05)
    sim.add(mlsrk.Box((0, 0), (0.2, 0.2)), FLUID)
    sim.add(mlsrk.Box((0.5, 0), (0.7, 0.2)), RUBBER)
    rng = np.random.default_rng(0)
    sim.F[...] = np.eye(2) + 0.05 * rng.standard_normal(sim.F.shape)
    want = sum(V0 * psi(FLUID if m == 0 else RUBBER, F)
               for V0, m, F in zip(sim.rest_volumes, sim.material_ids, sim.F))
    assert sim.elastic_energy() == pytest.approx(want, rel=1e-13)
