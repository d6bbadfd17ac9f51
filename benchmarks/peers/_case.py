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


CASES = {DamBreak2D.name: DamBreak2D}


def parse_args(description: str, argv=None, extra=None):
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--case", required=True, choices=sorted(CASES) + ["taylor_green_2d"])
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
