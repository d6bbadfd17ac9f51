"""Oscillating cantilever plate (Gray, Monaghan & Swift 2001 setup): L = 0.2 m, H = 0.02 m,
ρ = 1000 kg/m³, E = 2 MPa, ν = 0.3975, clamped at its left end and released with the
first bending mode's velocity v_y = V_f c0 f(x) (f(L) = 1). The period of the tip's
vertical displacement is compared with

- thin-plate theory, ω² = E H² k⁴ / (12 ρ (1 − ν²)), T = 0.2541 s (the error metric);
- the SPH codes' 0.284 s at V_f = 0.05 (Adepu & Ramachandran; reference CSV);
- a plane-strain finite-element modal analysis of the same 2D plate (`plate_fe_period`,
  an independent implementation: 9-node quadrilaterals, consistent mass), 0.2550 s. This
  is the small-amplitude period of the continuum mlsrk discretizes (2D Neo-Hookean is
  plane strain): thin-plate theory misses its shear flexibility (+0.4%); plane stress
  would give 0.2785 s, close to the SPH value.

Clamp (our choice, after the SPH setups' "fixed region of about L/4"): kinematic particles
of the plate's material and lattice fill x in [−L/4, 0) over the plate's thickness and stay
at rest, so the plate's root at x = 0 is built in. The support is only 2a ≈ 2Δx deep, so
the rest of the clamp merely holds still.

Blending defaults to α_b = 0.995, between two failure modes (benchmarks/oscillating_plate.py):
- u ← α u + (1 − α) u^h is not dissipative for the bending mode: its velocity is convex
  (u·∇²u > 0) and the MLS interpolant's leading error is +(a²/6)∇²u, so u^h is larger
  than u; one full replacement (α = 0) raises the kinetic energy by 3e-4 at 3 particles
  through the thickness (1e-4 at 5, 3e-5 at 9). At the talk's α = 0.98 the plate gains
  3–5% energy in two periods at n = 3–5 (24% at cfl = 0.1: more steps, more blends).
- Without blending (α = 1), nodal integration's zero-energy (checkerboard) modes grow at
  n ≥ 7 under the large V_f = 0.05 motion: the energy rises 3% (n = 7), 5% (n = 9) in
  two periods while the tip amplitude falls 4%, 11%.
At 0.995 the energy stays within 0.5% (n = 5) to −1.1% (n = 9) and the amplitude within 0.5%.

The period comes from the tip's zero crossings after t = 0 (linear interpolation between
samples): T = 2 (t_last − t_first)/(crossings − 1), over t_end ≥ 1.5 periods.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import Box, NeoHookean, Simulation, sample as sample_shape
from .reference import load_csv

L_PLATE, H_PLATE, RHO, E_MOD, NU = 0.2, 0.02, 1000.0, 2.0e6, 0.3975
KL = 1.875

#: Plane-strain FE period (s) of the clamped plate: plate_fe_period(nx=60, ny=6) = 0.25504;
#: 40×4 gives 0.25490, 20×2 0.25429, so 0.2550 is converged to ~0.05%.
FE_PERIOD = 0.2550


def bulk_sound_speed(E: float = E_MOD, nu: float = NU, rho: float = RHO) -> float:
    """c0 = √(E / (3 (1 − 2ν) ρ)), the reference's velocity scale (57.03 m/s)."""
    return math.sqrt(E / (3.0 * (1.0 - 2.0 * nu) * rho))


def mode_shape(x: np.ndarray, length: float = L_PLATE) -> np.ndarray:
    """First cantilever mode f(x) normalized to f(L) = 1 (zero for x < 0)."""
    k = KL / length
    M = math.sin(KL) + math.sinh(KL)
    N = math.cos(KL) + math.cosh(KL)
    Q = 2.0 * (math.cos(KL) * math.sinh(KL) - math.sin(KL) * math.cosh(KL))
    f = (M * (np.cos(k * x) - np.cosh(k * x)) - N * (np.sin(k * x) - np.sinh(k * x))) / Q
    return np.where(x > 0.0, f, 0.0)


def thin_plate_period(length: float = L_PLATE, thickness: float = H_PLATE, E: float = E_MOD,
                      nu: float = NU, rho: float = RHO) -> float:
    """T = 2π/ω, ω² = E H² k⁴ / (12 ρ (1 − ν²)), k = 1.875/L (0.2541 s for the plate)."""
    k = KL / length
    return 2.0 * math.pi / math.sqrt(E * thickness ** 2 * k ** 4 / (12.0 * rho * (1.0 - nu ** 2)))


def plate_fe_period(nx: int = 20, ny: int = 2, *, length: float = L_PLATE,
                    thickness: float = H_PLATE, E: float = E_MOD, nu: float = NU,
                    rho: float = RHO, plane: str = "strain") -> float:
    """Lowest-mode period (s) of the 2D linear-elastic plate clamped at x = 0, from
    nx × ny biquadratic (9-node) elements with 3×3 Gauss quadrature and consistent mass,
    "strain" or "stress" plane. Dense linear algebra: nx = 60, ny = 6 takes ~20 s."""
    if plane == "strain":
        lam, mu = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    elif plane == "stress":
        lam, mu = E * nu / (1 - nu ** 2), E / (2 * (1 + nu))
    else:
        raise ValueError(f"plane must be 'strain' or 'stress', got {plane!r}")
    D = np.array([[lam + 2 * mu, lam, 0.0], [lam, lam + 2 * mu, 0.0], [0.0, 0.0, mu]])
    NX, NY = 2 * nx + 1, 2 * ny + 1
    ndof = 2 * NX * NY
    hx, hy = length / nx, thickness / ny
    g, w = np.polynomial.legendre.leggauss(3)

    def lagrange2(s):  # quadratic Lagrange functions on nodes −1, 0, 1 and derivatives
        return np.array([s * (s - 1) / 2, 1 - s * s, s * (s + 1) / 2]), np.array([s - 0.5, -2 * s, s + 0.5])

    # Element matrices are the same for every element (uniform mesh).
    Ke, Me = np.zeros((18, 18)), np.zeros((18, 18))
    for gi, wi in zip(g, w):
        for gj, wj in zip(g, w):
            Nx, dNx = lagrange2(gi)
            Ny, dNy = lagrange2(gj)
            N = np.outer(Nx, Ny).ravel()
            dx_, dy_ = np.outer(dNx, Ny).ravel() * 2 / hx, np.outer(Nx, dNy).ravel() * 2 / hy
            B = np.zeros((3, 18))
            B[0, 0::2], B[1, 1::2], B[2, 0::2], B[2, 1::2] = dx_, dy_, dy_, dx_
            Nm = np.zeros((2, 18))
            Nm[0, 0::2], Nm[1, 1::2] = N, N
            dA = wi * wj * hx * hy / 4
            Ke += B.T @ D @ B * dA
            Me += rho * Nm.T @ Nm * dA
    K, M = np.zeros((ndof, ndof)), np.zeros((ndof, ndof))
    for ex in range(nx):
        for ey in range(ny):
            nodes = [(2 * ex + a) * NY + 2 * ey + b for a in range(3) for b in range(3)]
            dofs = np.array([[2 * n, 2 * n + 1] for n in nodes]).ravel()
            K[np.ix_(dofs, dofs)] += Ke
            M[np.ix_(dofs, dofs)] += Me
    free = np.arange(2 * NY, ndof)  # nodes of the column x = 0 are clamped
    K, M = K[np.ix_(free, free)], M[np.ix_(free, free)]
    Linv = np.linalg.inv(np.linalg.cholesky(M))
    lam_min = np.linalg.eigvalsh(Linv @ K @ Linv.T)[0]
    return 2.0 * math.pi / math.sqrt(lam_min)


def sph_period(v_f: float) -> float:
    """The SPH (CTVF) period of the reference CSV at the nearest tabulated V_f."""
    d = load_csv("oscillating_plate_periods.csv")
    k = int(np.argmin(np.abs(d["V_f"] - v_f)))
    return float(d["T_CTVF_s"][k])


def _zero_crossings(t: np.ndarray, y: np.ndarray) -> list:
    out = []
    for i in range(1, len(y) - 1):
        if y[i] == 0.0 or (y[i] > 0.0) != (y[i + 1] > 0.0):
            out.append(float(t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])))
    return out


def oscillating_plate(cells_through_thickness: int = 5, *, v_f: float = 0.05,
                      t_end: float = 0.65, clamp_length: float = 0.25 * L_PLATE,
                      sample_interval: float = 0.002, blending: float = 0.995,
                      threads: int | None = None, formulation: str = "updated",
                      **sim_options) -> dict:
    """Runs the plate with `cells_through_thickness` particles across H (Δx = H/n) to
    `t_end` (s), sampling the tip every `sample_interval` s. v_f: V_f of the initial
    velocity. clamp_length: depth of the kinematic clamp left of x = 0 (m). blending: α_b
    (see above). formulation: of the plate and its clamp, as in Simulation.add ("updated"
    or "lagrangian"). `sim_options` go to Simulation (kernel_scale, cfl, hourglass, ...).

    Returns a dict with the tip history (t, tip_y), zero crossings, the period and its
    relative errors against thin-plate theory (error), the SPH value and the plane-strain
    FE value, the peak amplitudes, the energy ratio E(t_end)/E(0), the J range over the
    run, particles, steps and wall seconds."""
    n = int(cells_through_thickness)
    if n < 2:
        raise ValueError(f"cells_through_thickness must be >= 2, got {cells_through_thickness!r}")
    L, H = L_PLATE, H_PLATE
    dx = H / n
    c0 = bulk_sound_speed()
    material = NeoHookean(density=RHO, youngs_modulus=E_MOD, poisson_ratio=NU)
    sim = Simulation(dim=2, spacing=dx, domain=None, gravity=(0.0, 0.0), walls=None,
                     blending=blending, threads=threads, **sim_options)
    # One lattice (corner at (0, −H/2)) for plate and clamp, so they join without a seam.
    origin = (0.0, -0.5 * H)
    xp, Vp = sample_shape(Box((0.0, -0.5 * H), (L, 0.5 * H)), dx, origin=origin)
    xc, Vc = sample_shape(Box((-clamp_length, -0.5 * H), (0.0, 0.5 * H)), dx, origin=origin)
    keep = xc[:, 0] < 0.0
    plate = sim.add_particles(xp, Vp, material, formulation=formulation,
                              velocity=lambda x: np.stack([np.zeros(len(x)), v_f * c0 * mode_shape(x[:, 0])], 1))
    sim.add_particles(xc[keep], Vc[keep], material, kinematic=True, formulation=formulation)
    tip = xp[:, 0] > L - dx
    tip_ids = plate.ids[tip]
    y_rest = float(xp[tip, 1].mean())
    where = np.empty(sim.num_particles, dtype=np.int64)

    def tip_y():
        where[sim.ids] = np.arange(sim.num_particles)
        return float(sim.positions[where[tip_ids], 1].mean()) - y_rest

    energy0 = sim.kinetic_energy() + sim.elastic_energy()
    ts, ys = [0.0], [0.0]
    J_min, J_max = 1.0, 1.0
    n_out = int(round(t_end / sample_interval))
    wall = time.perf_counter()
    for k in range(1, n_out + 1):
        sim.advance(k * t_end / n_out)
        ts.append(sim.time)
        ys.append(tip_y())
        J = np.linalg.det(sim.F)
        J_min, J_max = min(J_min, float(J.min())), max(J_max, float(J.max()))
    wall = time.perf_counter() - wall
    energy1 = sim.kinetic_energy() + sim.elastic_energy()
    t_arr, y_arr = np.array(ts), np.array(ys)
    zc = _zero_crossings(t_arr, y_arr)
    nan = float("nan")
    period = 2.0 * (zc[-1] - zc[0]) / (len(zc) - 1) if len(zc) >= 2 else nan
    periods_measured = (zc[-1] - zc[0]) / period if len(zc) >= 2 else 0.0
    # Peak amplitudes between successive crossings (the first from t = 0).
    bounds = [0.0] + zc
    peaks = [float(np.max(np.abs(y_arr[(t_arr >= a) & (t_arr <= b)])))
             for a, b in zip(bounds[:-1], bounds[1:])]
    T_thin, T_sph = thin_plate_period(), sph_period(v_f)
    return {
        "case": "oscillating_plate", "dim": 2, "cells_through_thickness": n, "v_f": v_f,
        "particles": sim.num_particles, "steps": sim.steps, "threads": sim.threads,
        "wall_seconds": wall,
        "error_metric": "|T - T_thin_plate| / T_thin_plate",
        "error": abs(period - T_thin) / T_thin,
        "period": period, "periods_measured": periods_measured,
        "period_thin_plate": T_thin, "period_sph": T_sph, "period_fe": FE_PERIOD,
        "error_vs_sph": (period - T_sph) / T_sph, "error_vs_fe": (period - FE_PERIOD) / FE_PERIOD,
        "zero_crossings": zc, "peak_amplitudes": peaks,
        "energy_ratio": energy1 / energy0, "J_min": J_min, "J_max": J_max,
        "clamp_length": clamp_length,
        "formulation": formulation,
        "settings": {"kernel_scale": sim.params.kernel_scale, "hourglass": sim.params.hourglass, "blending": sim.params.blending,
                     "regularization": sim.params.regularization, "cfl": sim.params.cfl},
        "t": ts, "tip_y": ys, "timings": sim.timings,
    }
