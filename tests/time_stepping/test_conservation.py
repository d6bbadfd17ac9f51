"""Conservation by construction (issue 12 item 1, docs/design.md §3): with the default
settings (conservative=True) a jittered elastic body tumbling in zero gravity keeps Σ m u
and Σ x × m u to round-off, also with blending (projected) and the pair velocity filter
on; the talk's scheme (conservative=False) does not, which a test pins down as the reason
for the change. The quick version of benchmarks/conservation.py."""
import importlib.util
import pathlib

import numpy as np
import pytest

import mlsrk

_spec = importlib.util.spec_from_file_location(
    "conservation", pathlib.Path(__file__).parents[2] / "benchmarks" / "conservation.py")
conservation = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(conservation)


def clay():
    """A flowing material (the pair filter acts on it, not on NeoHookean rubber) that stays
    elastic here: its yield stress is far above the bodies' stresses."""
    return mlsrk.VonMises(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3,
                          yield_stress=1e4)


@pytest.mark.parametrize("dim,steps", [(2, 400), (3, 60)])
@pytest.mark.parametrize("extra", [{}, {"blending": 1.0, "filter": 0.5}, {"filter": 0.0},
                                   {"regularization": 0.0}])
@pytest.mark.parametrize("material", ["rubber", "clay"])
def test_tumbling_body_keeps_momentum_and_angular_momentum(dim, steps, extra, material):
    body = clay() if material == "clay" else None
    dP, dL, sim = conservation.tumbling_body(dim, steps, material=body, **extra)
    print(dim, extra, dP, dL)
    assert dP < 1e-12 and dL < 1e-12
    assert np.isfinite(sim.positions).all()
    # it did move: spinning at 5 rad/s for this long turns it by a measurable angle
    assert sim.time * 5.0 > 0.01


def test_talks_scheme_drifts_where_the_conservative_one_does_not():
    dP, dL, _ = conservation.tumbling_body(2, 400, conservative=False)
    print(dP, dL)
    assert dP > 1e-8 and dL > 1e-5


def test_filter_leaves_a_rigid_rotation_alone():
    """The pair filter relaxes only what the linear field does not reproduce: a rigidly
    spinning body's velocities do not change in one filtered step beyond the step's own
    (elastic) response, which is the same with the filter off."""
    _, _, a = conservation.tumbling_body(2, 1, material=clay(), filter=0.0, blending=1.0)
    _, _, b = conservation.tumbling_body(2, 1, material=clay(), filter=1.0, blending=1.0)
    ua = a.velocities[np.argsort(a.ids)]
    ub = b.velocities[np.argsort(b.ids)]
    assert np.abs(ua - ub).max() < 1e-9 * np.abs(ua).max()


def checkerboard(material, rate):
    """A checkerboard velocity on a resting lattice (L = 0 in the interior, so only the
    edges' elastic forces see it), 20 steps: (kinetic energy kept, |ΔΣmu|, |ΔL|)."""
    sim = mlsrk.Simulation(dim=2, spacing=0.01, gravity=[0.0, 0.0], walls=None, threads=1,
                           conservative=True, blending=1.0, filter=rate)
    sim.add(mlsrk.Box((0.0, 0.0), (0.1, 0.1)), material)
    ij = np.round(sim.positions / 0.01 - 0.5).astype(int)
    sign = np.where((ij[:, 0] + ij[:, 1]) % 2 == 0, 1.0, -1.0)
    sim.velocities[:] = 0.0
    sim.velocities[:, 0] = 0.01 * sign
    e0, P0 = sim.kinetic_energy(), sim.momentum()
    L0 = float(sim.angular_momentum(origin=np.zeros(2)))
    scale = float((sim.masses * np.abs(sim.velocities[:, 0])).sum())
    for _ in range(20):
        sim.step()
    dP = float(np.abs(sim.momentum() - P0).max()) / scale
    dL = abs(float(sim.angular_momentum(origin=np.zeros(2))) - L0) / (scale * 0.1)
    return sim.kinetic_energy() / e0, dP, dL


def test_filter_damps_a_checkerboard_and_keeps_momentum():
    """What the linear field does not reproduce, it relaxes: the checkerboard on a clay
    lattice keeps KEPT_ON of its kinetic energy with filter = 1 and KEPT_OFF with the filter
    off (measured), while Σ m u and Σ x × m u stay at round-off."""
    kept_on, dP, dL = checkerboard(clay(), 1.0)
    kept_off, _, _ = checkerboard(clay(), 0.0)
    print(kept_on, kept_off, dP, dL)
    assert kept_on < 0.05 and kept_off > 0.2
    assert dP < 1e-12 and dL < 1e-12


def test_filter_leaves_elastic_solids_alone():
    """An elastic solid's own stress holds its particles: the filter skips its pairs (in the
    default scene, filtering the rubber block where the water hits it drove it to
    det F 0.27 and 25 m/s; docs/design.md §3), so rubber's checkerboard decays the same
    with the filter on and off."""
    rubber = mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3)
    assert checkerboard(rubber, 1.0) == checkerboard(rubber, 0.0)
