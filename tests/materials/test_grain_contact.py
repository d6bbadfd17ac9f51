"""Grain contact between sand particles (grain_contact.hpp, docs/design.md §7): its pair
terms keep Σ m u and Σ x × m u to round-off, it acts on sand only, and grain_contact = 0
turns it off. The collapse it was made for: tests/materials/test_plasticity.py."""
import importlib.util
import pathlib

import numpy as np
import pytest

import mlsrk

_spec = importlib.util.spec_from_file_location(
    "conservation", pathlib.Path(__file__).parents[2] / "benchmarks" / "conservation.py")
conservation = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(conservation)


def _close_pairs(sim, reach=mlsrk._core.GRAIN_CONTACT_REACH):
    """Share of the particles within reach · Δx of another."""
    from mlsrk.validation.column_collapse import close_fraction
    return close_fraction(sim.positions, reach * sim.spacing)


@pytest.mark.parametrize("dim,steps", [(2, 300), (3, 40)])
def test_tumbling_sand_keeps_momentum_and_angular_momentum(dim, steps):
    """A jittered sand body (jitter 0.2 Δx: pairs start within 0.8 Δx, so springs and
    dashpots act from the first step) tumbling in zero gravity."""
    sand = mlsrk.Sand(friction_angle=30.0)
    dP, dL, sim = conservation.tumbling_body(dim, steps, material=sand)
    assert sim.params.grain_contact == 1.0
    _, _, off = conservation.tumbling_body(dim, steps, material=sand, grain_contact=0.0)
    print(dim, dP, dL, "close pairs", _close_pairs(sim), "without contact", _close_pairs(off))
    assert dP < 1e-12 and dL < 1e-12
    assert np.isfinite(sim.positions).all()
    # the contact did act: the two runs part
    assert np.abs(sim.positions[np.argsort(sim.ids)] - off.positions[np.argsort(off.ids)]).max() > 1e-6


def test_water_does_not_see_the_grain_contact():
    """Fluids and elastic solids have no grain contact: the default scene's water and rubber
    step bit for bit alike with grain_contact 0 and 1."""
    runs = []
    for kappa in (0.0, 1.0):
        sim = mlsrk.Simulation(dim=2, spacing=0.02, domain=((0, 0), (0.6, 0.4)), threads=1,
                               grain_contact=kappa)
        sim.add(mlsrk.Box((0, 0), (0.2, 0.2)), mlsrk.Fluid(density=1000.0, bulk_modulus=4e5))
        sim.add(mlsrk.Box((0.4, 0.0), (0.5, 0.1)),
                mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3))
        sim.advance(0.05)
        runs.append(sim.positions.copy())
    assert np.array_equal(runs[0], runs[1])


def test_sand_pairs_stay_apart_under_load():
    """A sand column settling under gravity on a sticky floor (dx = 0.01, 0.3 s): with the
    contact no two particles end within Δx/2; without it some do (the pairing of §7)."""
    counts = []
    for kappa in (1.0, 0.0):
        sim = mlsrk.Simulation(dim=2, spacing=0.01, domain=((0, 0), (0.4, 0.3)), walls="sticky",
                               threads=1, grain_contact=kappa)
        sim.add(mlsrk.Box((0, 0), (0.1, 0.2)), mlsrk.Sand(friction_angle=30.0))
        sim.advance(0.3)
        counts.append(_close_pairs(sim, 0.5))
    print("pairs within Δx/2 with / without the contact", counts)
    assert counts[0] == 0.0 and counts[1] > 0.02


def test_grain_contact_is_checked():
    with pytest.raises(ValueError, match="grain_contact"):
        mlsrk.Simulation(dim=2, spacing=0.01, grain_contact=-1.0)
    with pytest.raises(ValueError, match="grain_contact"):
        mlsrk.Simulation(dim=2, spacing=0.01, grain_contact=float("nan"))


def test_distributed_halo_covers_the_dashpot_reach():
    """The dashpot reads the touching neighbours' filtered velocities: a scene with sand
    needs 0.8 Δx more halo than the filter's five supports (docs/distributed.md)."""
    from mlsrk.distributed import halo_depth
    p = mlsrk.Simulation(dim=2, spacing=0.01).params
    assert halo_depth(p, granular=True) - halo_depth(p) == pytest.approx(0.8 * 0.01, rel=1e-12)
    assert mlsrk.Sand().granular and mlsrk.Sand().to_core().granular
    assert not any(m.granular for m in (mlsrk.Fluid, mlsrk.NeoHookean, mlsrk.Snow, mlsrk.VonMises))
