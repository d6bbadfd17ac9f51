"""What every driver shares: the physical setup of each case, its error measure, and the
record format. Each driver in this folder is run by benchmarks/run.py as its own process
(`python benchmarks/peers/DRIVER.py --case ... --resolution N --threads T`), so a crash or
a JIT cache in one code cannot touch another; it prints its record as one line
`RECORD {json}` on stdout, or exits with MISSING (3) and a message when its code is not
installed."""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

MISSING = 3  # exit code: the peer is not installed here

G = 9.81


class DamBreak2D:
    """Martin & Moyce (1952), n² = 2: a water column a wide and 2a high at the left wall of a
    tank 5a long and 2.5a high (the same numbers as mlsrk.validation.dam_break).
    Resolution N = particles across the column width, so Δx = a/N and the column holds
    N × 2N particles. Weakly compressible codes use the sound speed 10× the largest
    free-fall speed, c = 10√(2g·2a), and the Tait EOS p = K/γ((ρ/ρ0)^γ − 1), γ = 7,
    K = ρ0c². Front Z = (max x + Δx/2)/a at T = t√(2g/a) = 0, 0.05, …, 3; error = rms of
    Z − Z_ref at the Martin & Moyce times with 0 < T ≤ 3."""

    name = "dam_break_2d"
    dim = 2
    a = 0.1
    length = 5.0 * a
    height = 2.5 * a
    rho0 = 1000.0
    gamma = 7.0
    t_end_T = 3.0
    dT_out = 0.05

    @classmethod
    def sound_speed(cls) -> float:
        return 10.0 * np.sqrt(2.0 * G * 2.0 * cls.a)

    @classmethod
    def bulk_modulus(cls) -> float:
        return cls.rho0 * cls.sound_speed() ** 2

    @classmethod
    def t_scale(cls) -> float:
        """Physical seconds per unit of T."""
        return np.sqrt(cls.a / (2.0 * G))

    @classmethod
    def T_out(cls) -> np.ndarray:
        return np.linspace(0.0, cls.t_end_T, int(round(cls.t_end_T / cls.dT_out)) + 1)

    @classmethod
    def front(cls, x: np.ndarray, dx: float) -> float:
        return float((np.max(x[:, 0]) + 0.5 * dx) / cls.a)

    @classmethod
    def error(cls, T, Z) -> dict:
        from mlsrk.validation.reference import martin_moyce
        T, Z = np.asarray(T, float), np.asarray(Z, float)
        T_ref, Z_ref = martin_moyce()
        sel = (T_ref > 0) & (T_ref <= cls.t_end_T + 1e-9)
        ok = np.all(np.isfinite(Z))
        diff = np.interp(T_ref[sel], T, Z) - Z_ref[sel] if ok else np.full(sel.sum(), np.nan)
        return {"error_metric": "rms(Z - Z_ref) over Martin & Moyce 1952 points, 0<T<=3",
                "error": float(np.sqrt(np.mean(diff ** 2))), "max_error": float(np.max(np.abs(diff))),
                "T": T.tolist(), "Z": Z.tolist(),
                "T_ref": T_ref[sel].tolist(), "Z_ref": Z_ref[sel].tolist()}


class DamBreak3D(DamBreak2D):
    """The same dam break in 3D (as mlsrk.validation.dam_break(3, ...)): the tank 5a long
    (x), a deep (y) and 2.5a high (z), the column a × a × 2a at x = 0, slip walls on all
    sides; N × N × 2N particles. The front is measured on the mid-plane: max x over the
    particles with |y − a/2| < Δx, plus Δx/2; the same error against Martin & Moyce."""

    name = "dam_break_3d"
    dim = 3
    depth = DamBreak2D.a

    @classmethod
    def front(cls, x: np.ndarray, dx: float) -> float:
        mid = np.abs(x[:, 1] - 0.5 * cls.depth) < dx
        return float((np.max(x[mid, 0]) + 0.5 * dx) / cls.a)


class TaylorGreen2D:
    """Taylor–Green vortex on the periodic unit square, U = 1, ρ = 1, Re = 100 (ν = 0.01):
    u = −e^{bt} cos 2πx sin 2πy, v = e^{bt} sin 2πx cos 2πy, b = −8π²/Re. Resolution N =
    particles per side (N² on the lattice (i + ½)/N). c = 10U for weakly compressible codes.
    Error at t = 1: the L1 norm over particles of the vector difference |u_i − u(x_i, t)|
    divided by the analytic maximum speed e^{bt}, exactly as mlsrk.validation.taylor_green
    computes its l1 (tests/test_bench_peers.py checks the two agree)."""

    name = "taylor_green_2d"
    dim = 2
    re = 100.0
    t_end = 1.0

    @classmethod
    def velocity(cls, x: np.ndarray, t: float) -> np.ndarray:
        b = -8.0 * np.pi ** 2 / cls.re
        X, Y = 2.0 * np.pi * x[:, 0], 2.0 * np.pi * x[:, 1]
        return np.exp(b * t) * np.stack([-np.cos(X) * np.sin(Y), np.sin(X) * np.cos(Y)], axis=1)

    @classmethod
    def error(cls, x: np.ndarray, u: np.ndarray, t: float) -> dict:
        b = -8.0 * np.pi ** 2 / cls.re
        ue = cls.velocity(x, t)
        e = np.linalg.norm(u - ue, axis=1) / np.exp(b * t)
        return {"error_metric": "L1 |u - u_exact| / max|u_exact| at t=1 (Re=100)",
                "error": float(e.mean()) if np.all(np.isfinite(u)) else float("nan"),
                "linf_error": float(e.max()),
                "rms_rel_error": float(np.sqrt(np.mean(np.sum((u - ue) ** 2, 1)) / np.mean(np.sum(ue ** 2, 1)))),
                "max_speed_ratio": float(np.linalg.norm(u, axis=1).max() / np.exp(b * t))}


class OscillatingPlate2D:
    """Gray, Monaghan & Swift (2001) cantilever: L = 0.2 m, H = 0.02 m, ρ = 1000 kg/m³,
    E = 2 MPa, ν = 0.3975, clamped over L/4 left of x = 0, released with the first bending
    mode's velocity v_y = V_f c0 f(x), V_f = 0.05, c0 = √(E/(3(1−2ν)ρ)). Resolution n =
    particles through the thickness (Δx = H/n, rows at (i + ½)Δx across H, the same lattice
    as mlsrk.validation.oscillating_plate). The tip's mean y is sampled every 2 ms to
    t = 0.65 s; period T = 2(t_last − t_first)/(crossings − 1) from the zero crossings
    (linear interpolation), as in mlsrk. Error: |T − T_thin| / T_thin, T_thin = 0.2541 s;
    also against the SPH reference 0.284 s and the plane-strain FE 0.2550 s."""

    name = "oscillating_plate_2d"
    dim = 2
    L, H, rho, E, nu = 0.2, 0.02, 1000.0, 2.0e6, 0.3975
    KL = 1.875
    v_f = 0.05
    t_end = 0.65
    sample_interval = 0.002

    @classmethod
    def c0(cls) -> float:
        return float(np.sqrt(cls.E / (3.0 * (1.0 - 2.0 * cls.nu) * cls.rho)))

    @classmethod
    def mode_shape(cls, x: np.ndarray) -> np.ndarray:
        KL, k = cls.KL, cls.KL / cls.L
        M, N = np.sin(KL) + np.sinh(KL), np.cos(KL) + np.cosh(KL)
        Q = 2.0 * (np.cos(KL) * np.sinh(KL) - np.sin(KL) * np.cosh(KL))
        f = (M * (np.cos(k * x) - np.cosh(k * x)) - N * (np.sin(k * x) - np.sinh(k * x))) / Q
        return np.where(x > 0.0, f, 0.0)

    @classmethod
    def thin_plate_period(cls) -> float:
        k = cls.KL / cls.L
        return float(2 * np.pi / np.sqrt(cls.E * cls.H ** 2 * k ** 4 / (12 * cls.rho * (1 - cls.nu ** 2))))

    @staticmethod
    def zero_crossings(t, y) -> list:
        out = []
        for i in range(1, len(y) - 1):
            if y[i] == 0.0 or (y[i] > 0.0) != (y[i + 1] > 0.0):
                out.append(float(t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])))
        return out

    @classmethod
    def error(cls, t, y) -> dict:
        t, y = np.asarray(t, float), np.asarray(y, float)
        zc = cls.zero_crossings(t, y) if np.all(np.isfinite(y)) else []
        period = 2.0 * (zc[-1] - zc[0]) / (len(zc) - 1) if len(zc) >= 2 else float("nan")
        T_thin, T_sph, T_fe = cls.thin_plate_period(), 0.284, 0.2550
        bounds = [0.0] + zc
        peaks = [float(np.max(np.abs(y[(t >= a) & (t <= b)]))) for a, b in zip(bounds[:-1], bounds[1:])]
        return {"error_metric": "|T - T_thin_plate| / T_thin_plate",
                "error": abs(period - T_thin) / T_thin, "period": period,
                "period_thin_plate": T_thin, "period_sph": T_sph, "period_fe": T_fe,
                "error_vs_sph": (period - T_sph) / T_sph, "error_vs_fe": (period - T_fe) / T_fe,
                "zero_crossings": zc, "peak_amplitudes": peaks, "t": t.tolist(), "tip_y": y.tolist()}


CASES = {DamBreak2D.name: DamBreak2D, DamBreak3D.name: DamBreak3D, TaylorGreen2D.name: TaylorGreen2D,
         OscillatingPlate2D.name: OscillatingPlate2D}


def parse_args(description: str, argv=None, extra=None):
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--case", required=True, choices=sorted(CASES))
    ap.add_argument("--resolution", type=int, required=True,
                    help="particles across the case's reference length (dam break: column width a)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--method", default=None)
    ap.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                    help="code-specific option, repeatable")
    if extra:
        extra(ap)
    args = ap.parse_args(argv)
    opts = {}
    for kv in args.option:
        k, v = kv.split("=", 1)
        try:
            v = json.loads(v)
        except json.JSONDecodeError:
            pass
        opts[k] = v
    args.options = opts
    return args


def set_thread_env(threads: int) -> None:
    """Caps OpenMP and BLAS pools; must run before the peer is imported."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = str(threads)
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


def emit(record: dict) -> None:
    record.setdefault("loadavg_end", list(os.getloadavg()))
    print("RECORD " + json.dumps(record), flush=True)


def missing(message: str):
    print("MISSING " + message, file=sys.stderr, flush=True)
    sys.exit(MISSING)
