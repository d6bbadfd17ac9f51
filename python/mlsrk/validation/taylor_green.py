"""2D Taylor–Green vortex on the periodic unit square against the analytic solution
(U = 1, ρ = 1, ν = 1/Re):

    u = −e^{bt} cos 2πx sin 2πy,  v = e^{bt} sin 2πx cos 2πy,
    p = −¼ e^{2bt} (cos 4πx + cos 4πy),  b = −8π²/Re.

Errors are the L1 (mean over particles) and L∞ (max) norms of |u_i − u(x_i, t)|, divided
by the analytic maximum speed e^{bt}; the decay is the fitted rate of the kinetic energy
(analytic: 2b) and the maximum speed against e^{bt}.

Setup decisions (measured in benchmarks/taylor_green.py):
- Pressure. The fluid has tension=True, so the analytic p (which is negative in places)
  is set exactly through F: J = (1 + γ p/K)^{−1/γ}, F = J^{1/d} I. No background pressure
  is needed for tension, and one does not help: with nodal integration a uniform pressure
  is not force-free on a disordered particle set (Σ_j ∇N_i(x_j) V_j ≠ 0), so p0 only adds
  noise (p0 = 1 doubles the error at t = 0.5, p0 = 5 diverges). `background_pressure`
  is kept as an option for that experiment.
- Particle shifting (Simulation(shifting=β)) is on by default, β = 8. Without it the
  particles that pass the hyperbolic stagnation points (¼, ¼), ... are stretched apart
  along one axis and squeezed along the other; once the stretch exceeds the kernel
  support (t ≈ 0.13 at a = Δx) the moment matrices degenerate and the run diverges (so it
  does at β ≤ 1); a wider kernel (a = 1.5Δx, 2Δx) only postpones this, with errors of
  20–50% at t = 1. At 32 cells L1(t = 2) is 0.128, 0.048, 0.028 for β = 2, 4, 8; larger
  β reaches the core's stability cap on the per-step shift (0.4 a²) and gains little
  (β = 32: 0.027).
- Blending α_b = 1 (off) by default: the blend u ← α u + (1 − α) u^h damps the vortex
  like a viscosity ν_num ≈ (1 − α) a²/(6 Δt) ∝ Δx, which at α = 0.98 and 32 cells is
  ~30% of the physical ν. volume_correction = 0: the kernel-sum volume estimate is noisy
  on a disordered particle set and with c = 10 U a 1% volume error is a pressure error
  of 1 ρU², twice the vortex's pressure amplitude. γ barely matters (|J − 1| < 0.5%).
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import Box, DivergenceError, Fluid, Simulation


def taylor_green_velocity(x: np.ndarray, t: float, re: float) -> np.ndarray:
    """Analytic velocity (n, 2) at points x (n, 2) and time t (U = 1, unit box)."""
    b = -8.0 * math.pi ** 2 / re
    X, Y = 2.0 * math.pi * x[:, 0], 2.0 * math.pi * x[:, 1]
    return math.exp(b * t) * np.stack([-np.cos(X) * np.sin(Y), np.sin(X) * np.cos(Y)], axis=1)


def taylor_green_pressure(x: np.ndarray, t: float, re: float) -> np.ndarray:
    b = -8.0 * math.pi ** 2 / re
    return -0.25 * math.exp(2.0 * b * t) * (np.cos(4.0 * math.pi * x[:, 0]) +
                                            np.cos(4.0 * math.pi * x[:, 1]))


def taylor_green(cells: int = 32, t_end: float = 2.0, re: float = 100.0, *,
                 sound_speed_factor: float = 10.0, gamma: float = 7.0,
                 volume_correction: float = 0.0, background_pressure: float = 0.0,
                 blending: float = 1.0, shifting: float = 8.0, output_interval: float = 0.1,
                 threads: int | None = None, **sim_options) -> dict:
    """Runs the vortex with `cells`² particles to `t_end` (s) at Reynolds number `re`.

    sound_speed_factor: c/U (K = ρc²). gamma, volume_correction: the fluid's EOS exponent
    and volume relaxation. background_pressure: p0 (Pa) added to the initial analytic p;
    the error grows with it, most with the default number-density pressure (32², t = 2:
    L1 0.034 / 0.164 / 0.436 at p0 = 0 / 1 / 5 ρU², benchmarks/RESULTS.md).
    blending, shifting and `sim_options` go to Simulation. Samples every
    `output_interval` s. Returns a dict with the histories (t, max speed, kinetic energy,
    L1, L∞, analytic values), the errors at t = 1 and t = 2 (when reached), the fitted
    kinetic-energy decay rate, particles, steps and wall seconds; error is the L1 error
    at t_end. A run whose speed grows past 3 U has diverged: it stops there, with
    diverged=True and the errors NaN."""
    if int(cells) < 8:
        raise ValueError(f"cells must be >= 8, got {cells!r}")
    cells = int(cells)
    U, rho = 1.0, 1.0
    b = -8.0 * math.pi ** 2 / re
    c = sound_speed_factor * U
    fluid = Fluid(density=rho, bulk_modulus=rho * c * c, viscosity=rho * U / re, gamma=gamma,
                  volume_correction=volume_correction, tension=True)
    sim = Simulation(dim=2, spacing=1.0 / cells, domain=((0.0, 0.0), (1.0, 1.0)),
                     periodic=(True, True), gravity=(0.0, 0.0), walls=None, blending=blending,
                     shifting=shifting, threads=threads, **sim_options)
    sim.add(Box((0.0, 0.0), (1.0, 1.0)), fluid, velocity=lambda x: taylor_green_velocity(x, 0.0, re))
    x = sim.positions
    p = background_pressure + taylor_green_pressure(x, 0.0, re)
    arg = 1.0 + gamma * p / fluid.bulk_modulus
    if np.any(arg <= 0.0):
        raise ValueError("the initial pressure is below the EOS's cavitation limit −K/γ: "
                         "raise sound_speed_factor or background_pressure")
    J = arg ** (-1.0 / gamma)
    sim.F[:] = np.sqrt(J)[:, None, None] * np.eye(2)

    hist = {k: [] for k in ("t", "max_speed", "max_speed_exact", "kinetic_energy",
                            "kinetic_energy_exact", "l1", "linf")}

    def sample():
        t = sim.time
        u = sim.velocities
        e = np.linalg.norm(u - taylor_green_velocity(sim.positions, t, re), axis=1) / math.exp(b * t)
        hist["t"].append(t)
        hist["max_speed"].append(float(np.linalg.norm(u, axis=1).max()))
        hist["max_speed_exact"].append(math.exp(b * t))
        hist["kinetic_energy"].append(sim.kinetic_energy())
        hist["kinetic_energy_exact"].append(0.25 * rho * math.exp(2.0 * b * t))  # ½ρ∫|u|² on [0,1]²
        hist["l1"].append(float(e.mean()))
        hist["linf"].append(float(e.max()))

    n_out = max(1, int(round(t_end / output_interval)))
    times = [t_end * (k + 1) / n_out for k in range(n_out)]
    diverged_at = None
    sample()
    wall = time.perf_counter()
    try:
        for t in times:
            while sim.time < t * (1.0 - 1e-12):
                dt = sim.stable_dt()
                if sim.time + dt * (1.0 + 1e-9) >= t:
                    dt = t - sim.time
                sim.step(dt)
                # Speeds only decay in this flow; 3 U means the run has blown up (stop
                # before the time step collapses).
                if np.abs(sim.velocities).max() > 3.0 * U:
                    raise DivergenceError(f"speed above 3 U at t = {sim.time:.4f}")
            sample()
    except DivergenceError:
        diverged_at = sim.time
    wall = time.perf_counter() - wall

    def at(name, t_want):
        for t, v in zip(hist["t"], hist[name]):
            if abs(t - t_want) < 1e-9:
                return v
        return float("nan")

    tt = np.array(hist["t"])
    ke = np.array(hist["kinetic_energy"])
    # Least-squares slope of log KE: the decay rate, 2b analytically.
    rate = float(np.polyfit(tt, np.log(ke), 1)[0]) if len(tt) > 2 and diverged_at is None else float("nan")
    nan = float("nan")
    return {
        "case": "taylor_green", "dim": 2, "cells": cells, "re": re,
        "particles": sim.num_particles, "steps": sim.steps, "threads": sim.threads,
        "wall_seconds": wall,
        "error_metric": f"L1 |u - u_exact| / max|u_exact| at t={t_end:g}",
        "error": nan if diverged_at is not None else hist["l1"][-1],
        "linf_error": nan if diverged_at is not None else hist["linf"][-1],
        "l1_t1": at("l1", 1.0), "linf_t1": at("linf", 1.0),
        "l1_t2": at("l1", 2.0), "linf_t2": at("linf", 2.0),
        "max_speed_ratio_t_end": nan if diverged_at is not None else
        hist["max_speed"][-1] / hist["max_speed_exact"][-1],
        "kinetic_energy_ratio_t_end": nan if diverged_at is not None else
        hist["kinetic_energy"][-1] / hist["kinetic_energy_exact"][-1],
        "decay_rate": rate, "decay_rate_exact": 2.0 * b,
        "diverged": diverged_at is not None, "diverged_at": diverged_at,
        "settings": {"sound_speed_factor": sound_speed_factor, "gamma": gamma,
                     "volume_correction": volume_correction,
                     "background_pressure": background_pressure, "blending": blending,
                     "shifting": shifting, "kernel_scale": sim.params.kernel_scale,
                     "regularization": sim.params.regularization, "cfl": sim.params.cfl},
        **hist, "timings": sim.timings,
    }
