"""Linear sloshing in a 2D tank: the first mode's period against the dispersion relation.

A tank L = 1 m wide holds water h = 0.5 m deep (slip walls, c = 10 √(gh) unless --sound-speed, ν = 1e-6
m²/s). The water starts flat and hydrostatic with the potential flow of the first standing
mode, φ = A cos(kx) cosh(ky)/cosh(kh), k = π/L, A = aω/(k tanh kh), so that the surface
rises to η = a cos(kx) sin(ωt) with a = 0.01 m (a k = 0.03: linear). Theory (Lamb 1932,
§227): ω² = g k tanh(kh), T = 1.1818 s. Viscous decay at this ν is ν k² ≈ 1e-5 /s,
nothing over the run: what decays is the scheme's dissipation.

The mode's amplitude is the surface's rise projected on cos(kx) (ModeAmplitude); a damped sine a_0 e^{−γt} sin(ωt + ϕ) + offset is fitted
to it over the whole run (scipy-free: a grid over ω and γ, linear least squares inside).

    python benchmarks/sloshing.py [--spacings 0.02 0.01] [--periods 5] [--sound-speed 10] [--periodic] [--options '{"filter": 0}']
Prints one line per run, writes benchmarks/out/sloshing.json.
"""
import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _common import commit, write_json  # noqa: E402
import mlsrk  # noqa: E402

L, H, A0, G = 1.0, 0.5, 0.01, 9.81
K = np.pi / L
OMEGA = np.sqrt(G * K * np.tanh(K * H))
PERIOD = 2 * np.pi / OMEGA


def build(dx, options, mach_factor=10.0, periodic=False):
    """The tank; periodic: no side walls, 2L wide and periodic along x (the same mode)."""
    c = mach_factor * np.sqrt(G * H)
    width = 2 * L if periodic else L
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (width, 2 * H)), periodic=(periodic, False),
                           walls="slip", **options)
    amp = A0 * OMEGA / (K * np.tanh(K * H))

    def velocity(x):
        u = -amp * K * np.sin(K * x[:, 0]) * np.cosh(K * x[:, 1]) / np.cosh(K * H)
        v = amp * K * np.cos(K * x[:, 0]) * np.sinh(K * x[:, 1]) / np.cosh(K * H)
        return np.c_[u, v]

    sim.add(mlsrk.Box((0, 0), (width, H)), mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c, viscosity=1e-3),
            velocity=velocity)
    sim.set_hydrostatic()
    return sim


class ModeAmplitude:
    """The first mode's amplitude of the free surface: the top particle of each bin two
    spacings wide, its rise since the start, projected on cos(kx) (least squares). The
    columns at the walls are left out (their top particle lags: 5.4 mm of 10 at the rising
    wall at T/4, dx = 0.02)."""

    def __init__(self, sim, dx, periodic=False):
        self.width = 2 * dx
        extent = 2 * L if periodic else L
        self.bins = int(round(extent / self.width))
        self.top0 = self.tops(sim)
        centres = (np.arange(self.bins) + 0.5) * self.width
        self.inner = np.ones(self.bins, bool) if periodic else (centres > self.width) & (centres < L - self.width)
        self.shape = np.cos(K * centres)[self.inner]

    def tops(self, sim):
        x = sim.positions
        b = np.clip((x[:, 0] / self.width).astype(int), 0, self.bins - 1)
        top = np.full(self.bins, -np.inf)
        np.maximum.at(top, b, x[:, 1])
        return top

    def __call__(self, sim):
        eta = (self.tops(sim) - self.top0)[self.inner]
        return float(eta @ self.shape / (self.shape @ self.shape))


def fit_damped_sine(t, eta):
    """(ω, γ, amplitude, residual RMS) of the best a e^{−γt} sin(ωt + ϕ) + offset."""
    best = None
    for omega in np.linspace(0.8 * OMEGA, 1.2 * OMEGA, 801):
        for gamma in np.linspace(0.0, 1.0, 101):
            env = np.exp(-gamma * t)
            M = np.c_[env * np.sin(omega * t), env * np.cos(omega * t), np.ones_like(t)]
            coef, *_ = np.linalg.lstsq(M, eta, rcond=None)
            r = float(np.sqrt(np.mean((M @ coef - eta) ** 2)))
            if best is None or r < best[3]:
                best = (float(omega), float(gamma), float(np.hypot(coef[0], coef[1])), r)
    return best


def run(dx, options, periods, mach_factor=10.0, periodic=False):
    sim = build(dx, dict(options), mach_factor, periodic)
    t0, ts, eta = time.perf_counter(), [], []
    amplitude = ModeAmplitude(sim, dx, periodic)
    samples = int(round(40 * periods))
    for i in range(1, samples + 1):
        sim.advance(i * PERIOD / 40)
        ts.append(sim.time)
        eta.append(amplitude(sim))
    omega, gamma, amp, rms = fit_damped_sine(np.array(ts), np.array(eta))
    return {"spacing": dx, "periods": periods, "period": 2 * np.pi / omega, "theory_period": PERIOD,
            "period_error": 2 * np.pi / omega / PERIOD - 1, "decay_rate": gamma, "fitted_amplitude": amp,
            "amplitude_kept_per_period": float(np.exp(-gamma * PERIOD)), "fit_rms": rms,
            "steps": sim.steps, "wall_seconds": time.perf_counter() - t0, "times": ts, "elevation": eta}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--spacings", type=float, nargs="+", default=[0.02, 0.01])
    ap.add_argument("--periods", type=float, default=5.0)
    ap.add_argument("--options", default="{}", help="mlsrk.Simulation options, as JSON")
    ap.add_argument("--sound-speed", type=float, default=10.0, help="c in units of √(gh)")
    ap.add_argument("--periodic", action="store_true", help="no side walls: 2L wide, periodic along x")
    ap.add_argument("--out", default="sloshing.json")
    args = ap.parse_args(argv)
    options, rev, records = json.loads(args.options), commit(), []
    for dx in args.spacings:
        r = run(dx, options, args.periods, args.sound_speed, args.periodic)
        r.update(options=options, commit=rev, sound_speed=args.sound_speed * np.sqrt(G * H), periodic=args.periodic)
        records.append(r)
        print(f"dx {dx:g} ({int(round(H / dx))} rows), c = {args.sound_speed:g} √(gh), "
              f"{'periodic' if args.periodic else 'walls'}, {options}: period {r['period']:.4f} s against "
              f"{PERIOD:.4f} ({100 * r['period_error']:+.2f} %), amplitude kept per period "
              f"{r['amplitude_kept_per_period']:.3f}, fitted amplitude {r['fitted_amplitude']:.4f} m (a = {A0}), "
              f"fit RMS {r['fit_rms']:.1e} m, {r['steps']} steps, {r['wall_seconds']:.0f} s", flush=True)
    print("wrote", write_json(args.out, records))


if __name__ == "__main__":
    main()
