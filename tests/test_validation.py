"""Quick versions of the validation cases (full sweeps: benchmarks/taylor_green.py and
benchmarks/oscillating_plate.py), and the particle shifting they rely on."""

import math

import numpy as np
import pytest

import mlsrk
from mlsrk.validation import oscillating_plate, taylor_green
from mlsrk.validation.poiseuille import poiseuille, poiseuille_velocity
from mlsrk.validation.oscillating_plate import FE_PERIOD, plate_fe_period, thin_plate_period


def test_taylor_green_follows_the_analytic_vortex():
    """32² particles to t = 1 (~2 s). Measured at the validation's defaults (α_b = 1,
    shifting β = 8, γ = 7, no volume correction, the pair filter 0.3): L1 = 0.025,
    L∞ = 0.075 (of the analytic max speed 0.454), KE 5 % below exp(2bt) and the KE decay
    rate 3.7 % fast (filter 0, before the rate form's dead band: L1 0.031). Tolerances:
    L1 < 0.04, L∞ < 0.12, KE within 10%, rate within 5%. L∞ moves by
    ~15% under round-off-level changes (the particle disorder is chaotic), hence the
    margin. Without shifting the run diverges at t ≈ 0.13, and the talk's α_b = 0.98
    damps the vortex to L1 = 0.12, so either would fail."""
    r = taylor_green(32, t_end=1.0, threads=1)
    print(f"L1={r['l1_t1']:.4f} Linf={r['linf_t1']:.4f} KE/KE_exact={r['kinetic_energy_ratio_t_end']:.4f} "
          f"rate/exact={r['decay_rate'] / r['decay_rate_exact']:.4f} steps={r['steps']} "
          f"wall={r['wall_seconds']:.1f}s")
    assert not r["diverged"]
    assert r["l1_t1"] < 0.04 and r["linf_t1"] < 0.12
    assert abs(r["kinetic_energy_ratio_t_end"] - 1.0) < 0.10
    assert abs(r["decay_rate"] / r["decay_rate_exact"] - 1.0) < 0.05


def test_taylor_green_with_the_rate_form_pressure_is_accurate():
    """The README's advice for flows without a free surface at rest: fluid_pressure =
    "galerkin" (the pair filter on). 32² to t = 1 (~1.5 s). Measured: L1 = 0.00715 (the
    number-density default: 0.025), L∞ = 0.0184, KE 1.6 % above exp(2bt), decay rate 0.8 %
    slow; at 64² and t = 2 L1 0.0035 against the default's 0.039 (benchmarks/RESULTS.md,
    "Taylor–Green at 64², t = 2"). Tolerances: L1 and L∞ about 1.3×, KE within 3 %, rate
    within 2 %."""
    r = taylor_green(32, t_end=1.0, threads=1, fluid_pressure="galerkin")
    print(f"L1={r['l1_t1']:.5f} Linf={r['linf_t1']:.4f} KE/KE_exact={r['kinetic_energy_ratio_t_end']:.4f} "
          f"rate/exact={r['decay_rate'] / r['decay_rate_exact']:.4f}")
    assert not r["diverged"]
    assert r["l1_t1"] < 0.0093 and r["linf_t1"] < 0.024
    assert abs(r["kinetic_energy_ratio_t_end"] - 1.0) < 0.03
    assert abs(r["decay_rate"] / r["decay_rate_exact"] - 1.0) < 0.02


@pytest.mark.parametrize("blending", [0.98, 1.0])
def test_poiseuille_start_up_follows_the_series_solution_and_converges(blending):
    """Morris et al. (1997)'s start-up of plane Poiseuille flow (Re = 1.25, sticky walls)
    to t = 5 s at 10, 20 and 40 rows across the gap (~7 s each). Measured, in units of
    u_max, at the default blending 0.98: L2 0.0222 / 0.0120 / 0.0060, the centre 3.3 /
    1.7 / 0.9 % slow (the blending's numerical viscosity, (1 − α_b) a²/(6 Δt_wave), ~4 %
    of ν at 10 rows: first order), the first rows 4.3 / 2.1 / 1.0 % slow; without blending
    L2 0.0098 / 0.0031 / 0.0014, zigzag 0.0041 / 0.0011 / 0.0004. Tolerances about 1.25×
    those. Before the sticky images' shear was continued through the wall (docs/design.md
    §6) the first rows ran 47 / 35 / 26 % fast (L2 0.046 / 0.016 / 0.0068); with the
    fluid's first rows pinned to the walls L2 was 0.099 / 0.041 / 0.017."""
    got = {rows: poiseuille(rows, threads=1, blending=blending) for rows in (10, 20, 40)}
    for rows, r in got.items():
        print(f"{rows} rows: L2 {r['l2']:.4f} Linf {r['linf']:.4f} centre {r['centre']:.4f} "
              f"zigzag {r['zigzag']:.4f} first row {r['first_row']:.3f} steps {r['steps']}")
    l2 = [got[k]["l2"] for k in (10, 20, 40)]
    if blending < 1.0:
        assert all(a < b for a, b in zip(l2, [0.028, 0.015, 0.0075]))
        for rows, slow in ((10, 0.041), (20, 0.022), (40, 0.011)):
            assert 1.0 - slow < got[rows]["centre"] < 1.0
            assert abs(got[rows]["first_row"] - 1.0) < 1.25 * slow
        assert l2[2] < 0.6 * l2[1] and l2[1] < 0.65 * l2[0]  # first order: the blending
    else:
        assert all(a < b for a, b in zip(l2, [0.0125, 0.004, 0.0018]))
        assert all(abs(got[rows]["centre"] - 1.0) < tol for rows, tol in ((10, 0.009), (20, 0.004), (40, 0.002)))
        assert all(got[rows]["zigzag"] < tol for rows, tol in ((10, 0.006), (20, 0.0015), (40, 0.0006)))
        assert l2[2] < 0.55 * l2[1] and l2[1] < 0.4 * l2[0]


def test_plane_couette_flow_stays_linear():
    """Quick version of benchmarks/couette.py: a 10-row layer (ν = 0.01 m²/s) between a
    sticky floor and a sticky plate at U = 0.1 m/s, c = 10 m/s, from rest to 48 h²/ν. The
    profile is U y/h: measured RMS 0.012 % of U over the rows, worst row 0.020 % (before the
    rate form's dead band of number_density.hpp: 0.12 / 0.23 %, an odd–even zigzag that
    kept growing)."""
    import os
    import sys
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))
    from couette import run
    r = run(10.0, {}, times=(48.0,))[-1]
    print(f"Couette: RMS {100 * r['rms_error']:.4f} % of U, worst row {100 * r['worst_row_error']:.4f} %")
    assert r["rms_error"] < 3e-4 and r["worst_row_error"] < 5e-4


def _floating_block():
    import os
    import sys
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))
    import floating_block
    return floating_block


def test_floating_block_started_in_balance_stays_at_archimedes_draft():
    """Quick version of benchmarks/floating_block.py: a 500 kg/m³ block (0.16 × 0.08 m)
    started at its Archimedes draft of 0.040 m in water stays there (measured 0.0398 m at
    1–4 s)."""
    fb = _floating_block()
    r = fb.run(0.01, fb.EXPECTED, {"threads": 2}, 1.0)[-1]
    assert r["draft"] == pytest.approx(fb.EXPECTED, rel=0.01)


@pytest.mark.xfail(strict=True, reason="a band of rest states around the draft (issue 12; "
                   "benchmarks/RESULTS.md, 'A floating block'): from the surface it is at 0.034 m after 1 s and stops at 0.035 m")
def test_floating_block_settles_to_archimedes_draft_from_the_surface():
    fb = _floating_block()
    r = fb.run(0.01, 0.0, {"threads": 2}, 1.0)[-1]
    assert r["draft"] == pytest.approx(fb.EXPECTED, rel=0.03)


def test_sloshing_period_against_the_dispersion_relation():
    """Quick version of benchmarks/sloshing.py: the first standing mode of water 0.5 m deep
    in a 1 m tank (25 rows, slip walls, c = 10 √(gh)), three periods. Theory ω² = gk tanh kh,
    T = 1.1818 s. Measured: period −2.6 % (the same at 50 rows: the scheme's, not the
    resolution's), 0.80 of the amplitude kept per period (0.87 at 50 rows)."""
    import os
    import sys
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))
    import sloshing
    r = sloshing.run(0.02, {"threads": 2}, 3.0)
    print(f"sloshing: period {100 * r['period_error']:+.2f} %, kept per period {r['amplitude_kept_per_period']:.3f}")
    assert abs(r["period_error"]) < 0.035
    assert 0.75 < r["amplitude_kept_per_period"] <= 1.0
    assert r["fitted_amplitude"] == pytest.approx(sloshing.A0, rel=0.05)


def test_poiseuille_series_solution():
    """The reference itself: zero at the walls at every t, zero everywhere at t = 0, the
    steady parabola FL²/(8ν) at the centre once the transient has decayed."""
    y = np.linspace(0.0, 0.1, 11)
    assert np.abs(poiseuille_velocity(y[[0, -1]], 1.0, 0.1, 1e-3, 0.01)).max() < 1e-15
    assert np.abs(poiseuille_velocity(y, 0.0, 0.1, 1e-3, 0.01)).max() < 1e-6 * 0.0125
    steady = poiseuille_velocity(np.array([0.05]), 100.0, 0.1, 1e-3, 0.01)[0]
    assert abs(steady - 0.01 * 0.1 ** 2 / (8e-3)) < 1e-12


@pytest.mark.parametrize("kwargs,name", [({"rows": 2}, "rows"), ({"rows": 10.5}, "rows"),
                                         ({"viscosity": -1.0}, "viscosity"), ({"t_end": float("nan")}, "t_end"),
                                         ({"force": 0.0}, "force"), ({"output_interval": 0.0}, "output_interval")])
def test_poiseuille_rejects_bad_input_by_name(kwargs, name):
    with pytest.raises(ValueError, match=name):
        poiseuille(**{"rows": 10, **kwargs})


def test_oscillating_plate_period_converges_toward_the_plane_strain_value():
    """3 and 5 particles through the thickness, 2.3 periods each (~13 s together).
    Measured: T = 0.2828 s (n = 3) and 0.2681 s (n = 5); 7 and 9 give 0.2635 s, and the
    linearized operator's lowest eigen-period converges at order ~1.4 to ~0.256 s, against
    the plane-strain FE period 0.2550 s and thin-plate theory 0.2541 s (the SPH codes
    report 0.284 s). Tolerances: the period must drop with resolution and lie within 8% of
    the FE value at n = 5 (5.1% measured; plane stress, a loose clamp or a halved
    stiffness are off by > 9%). With α_b = 0.995 the energy must stay within 2% (+1.2%
    at n = 3, mostly time-stepping error at cfl = 0.4; +0.5% at n = 5), the tip amplitude
    within 3% (0.2% measured), and J in [0.9, 1.1] (|J − 1| < 5% measured; a fractured
    or hourglassing plate leaves that range)."""
    periods = {}
    for n in (3, 5):
        r = oscillating_plate(n, threads=1)
        pk = r["peak_amplitudes"]
        print(f"n={n}: T={r['period']:.4f} s ({r['error_vs_fe']:+.2%} vs FE, {r['error_vs_sph']:+.2%} vs SPH) "
              f"periods={r['periods_measured']:.2f} E1/E0={r['energy_ratio']:.4f} peaks={np.round(pk, 4)} "
              f"J=[{r['J_min']:.3f}, {r['J_max']:.3f}] wall={r['wall_seconds']:.1f}s")
        assert r["periods_measured"] >= 1.5
        assert abs(r["energy_ratio"] - 1.0) < 0.02
        assert abs(pk[-1] / pk[0] - 1.0) < 0.03
        assert 0.9 < r["J_min"] and r["J_max"] < 1.1
        periods[n] = r["period"]
    assert FE_PERIOD < periods[5] < periods[3]
    assert abs(periods[5] - FE_PERIOD) / FE_PERIOD < 0.08


def test_plate_fe_reference_agrees_with_thin_plate_theory():
    """The FE reference is an independent implementation: at H/L = 0.1 shear flexibility
    lengthens the period by ~0.4% over thin-plate theory (Timoshenko), so 20×2 elements
    must be within 1% of it, and within 0.5% of the converged 60×6 value FE_PERIOD."""
    T = plate_fe_period(20, 2)
    assert abs(T - thin_plate_period()) / thin_plate_period() < 0.01
    assert abs(T - FE_PERIOD) / FE_PERIOD < 0.005


def _min_periodic_distance(x, box=1.0):
    d = x[:, None, :] - x[None, :, :]
    d -= box * np.round(d / box)
    r = np.sqrt((d ** 2).sum(-1))
    np.fill_diagonal(r, np.inf)
    return r.min(axis=1)


@pytest.mark.parametrize("shifting", [0.0, 8.0])
def test_shifting_evens_out_a_jittered_fluid(shifting):
    """A jittered (±0.2Δx) periodic fluid translating uniformly: with β = 0 the particles
    keep their disorder exactly (uniform flow, no forces); with β = 8 shifting must
    spread them apart, the smallest nearest-neighbor distance going from 0.64Δx to above
    0.9Δx (0.99 measured) within 0.5 s, while the mean flow (momentum) is unchanged to
    1e-3. (At ±0.35Δx the free-surface gate, which reads one-sided neighborhoods, also
    sees the disorder and holds most particles back: 0.37 -> 0.47Δx.)"""
    n = 20
    dx = 1.0 / n
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (1, 1)), periodic=(True, True),
                           gravity=(0, 0), walls=None, blending=1.0, shifting=shifting, threads=1)
    fluid = mlsrk.Fluid(density=1.0, bulk_modulus=100.0, tension=True)
    sim.add(mlsrk.Box((0, 0), (1, 1)), fluid, velocity=(1.0, 0.5), jitter=0.2, seed=3)
    d0 = _min_periodic_distance(sim.positions).min() / dx
    sim.advance(0.5)
    d1 = _min_periodic_distance(sim.positions).min() / dx
    mean_u = sim.momentum() / sim.masses.sum()
    print(f"shifting={shifting}: min NN distance {d0:.3f} -> {d1:.3f} dx, mean u {mean_u}")
    assert np.allclose(mean_u, [1.0, 0.5], atol=1e-3)
    if shifting == 0.0:
        assert math.isclose(d1, d0, rel_tol=1e-6, abs_tol=1e-9)
    else:
        assert d0 < 0.7 and d1 > 0.9


def test_shifting_is_validated():
    with pytest.raises(ValueError, match="shifting"):
        mlsrk.Simulation(dim=2, shifting=-1.0)
