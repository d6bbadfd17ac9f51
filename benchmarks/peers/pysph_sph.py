"""PySPH (pip install pysph) cases through its own example applications.

dam_break_2d: pysph.examples.dam_break_2d.DamBreak2D with its `--scheme` (default wcsph:
Monaghan's WCSPH with Tait EOS, artificial viscosity α = 0.1, hg correction, PEC
integrator, adaptive step) adapted to the case: column a × 2a of N × 2N particles with
centres Δx/2 from the walls, tank 5a × 2.5a of 4 layers of fixed wall particles whose
inner layer lies Δx/2 outside the wall (as in the example, where it lies one Δx from the
fluid), c0 = 10√(2g·2a) (the example's own rule), h = 1.3Δx. Two things differ from the
example as shipped: particle mass and h follow the chosen Δx (the example sets them from
its default dx = 0.03 whatever --dx is), and the geometry is ours.

taylor_green_2d: pysph.examples.taylor_green (Re = 100, t = 1) with --scheme edac; the
error is PySPH's own L1 error of the velocity magnitude at t = 1, relative to the
exact decay.

The clock covers solver.solve() only; setup (code generation, C compilation, particle
creation) happens before it. Callback time spent measuring the front is subtracted.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

from _case import CASES, G, emit, missing, parse_args, set_thread_env  # noqa: E402


def pysph_version() -> str:
    try:
        from importlib.metadata import version
        return version("pysph")
    except Exception:
        return "unknown"


def dam_break_2d(N: int, threads: int, scheme: str, hdx: float = 1.3) -> dict:
    from pysph.examples import dam_break_2d as db
    from pysph.base.utils import get_particle_array
    from pysph.tools.geometry import get_2d_tank

    case = CASES["dam_break_2d"]
    a, L, H, rho0 = case.a, case.length, case.height, case.rho0
    dx = a / N
    # the example reads these module globals in create_scheme/consume_user_options
    db.fluid_column_width, db.fluid_column_height = a, 2 * a
    db.container_width, db.container_height = L, H
    db.vref = np.sqrt(2 * G * 2 * a)
    db.co = 10.0 * db.vref
    db.B = db.co ** 2 * rho0 / db.gamma
    db.dx, db.hdx = dx, hdx
    db.h, db.m = hdx * dx, dx * dx * rho0
    ts_ = case.t_scale()
    t_out = case.T_out() * ts_
    state = {"k": 1, "T": [0.0], "Z": [], "cb": 0.0, "steps": 0, "dts": []}

    class Case(db.DamBreak2D):
        def create_particles(self):
            xt, yt = get_2d_tank(dx=dx, length=L + dx, height=H, base_center=[L / 2, -dx / 2],
                                 num_layers=4)
            ix, iy = np.meshgrid(np.arange(N), np.arange(2 * N), indexing="ij")
            xf, yf = (ix.ravel() + 0.5) * dx, (iy.ravel() + 0.5) * dx
            h, m = hdx * dx, dx * dx * rho0
            fluid = get_particle_array(name="fluid", x=xf, y=yf, h=h, m=m, rho=rho0)
            boundary = get_particle_array(name="boundary", x=xt, y=yt, h=h, m=m, rho=rho0)
            self.scheme.setup_properties([fluid, boundary])
            self.kernel_corrections(fluid, boundary)
            state["Z"].append(case.front(np.c_[xf, yf], dx))
            state["n"] = len(xf)
            return [fluid, boundary]

        def post_step(self, solver):
            t0 = time.perf_counter()
            state["steps"] += 1
            state["dts"].append(solver.dt)
            t = solver.t
            if state["k"] < len(t_out) and t >= t_out[state["k"]] - 1e-9:
                fl = self.particles[0]
                x = np.c_[fl.get("x"), fl.get("y")]
                state["T"].append(t / ts_)
                state["Z"].append(case.front(x, dx) if np.all(np.isfinite(x)) else float("nan"))
                while state["k"] < len(t_out) and t >= t_out[state["k"]] - 1e-9:
                    state["k"] += 1
            state["cb"] += time.perf_counter() - t0

    out = tempfile.mkdtemp(prefix=f"pysph_db_{scheme}_{N}_")
    argv = ["--scheme", scheme, "--dx", str(dx), "--hdx", str(hdx), "--tf", str(1.02 * t_out[-1]),
            "--disable-output", "-q", "-d", out]
    if threads > 1:
        argv.append("--openmp")
    app = Case(fname="dam_break_2d_adapted")
    t_setup = time.perf_counter()
    app.setup(argv)
    setup = time.perf_counter() - t_setup
    t0 = time.perf_counter()
    app.solver.solve(show_progress=False)
    wall = time.perf_counter() - t0 - state["cb"]
    if len(state["Z"]) < len(t_out):  # stopped early or left NaN behind: pad so it shows
        state["T"].append(t_out[-1] / ts_)
        state["Z"].append(float("nan"))
    rec = {"case": case.name, "code": f"pysph_{scheme}", "method": f"PySPH {scheme} (examples.dam_break_2d)",
           "dim": 2, "resolution": N, "particles": state["n"], "steps": state["steps"], "threads": threads,
           "wall_seconds": wall, "wall_scope": "solver.solve() minus front-measuring callbacks; "
                                               "excludes code generation/compilation and setup",
           "setup_seconds": setup, "dt": float(np.mean(state["dts"])), "dt_min": float(np.min(state["dts"])),
           "hdx": hdx, "sound_speed": db.co, "precision": "f64",
           "adaptation": "geometry of the case; m and h from the chosen dx",
           "version": pysph_version()}
    rec.update(case.error(state["T"], state["Z"]))
    return rec


def taylor_green_2d(N: int, threads: int, scheme: str, re: float = 100.0, tf: float = 1.0) -> dict:
    from pysph.examples import taylor_green as tg
    out = tempfile.mkdtemp(prefix=f"pysph_tg_{scheme}_{N}_")
    argv = ["--scheme", scheme, "--nx", str(N), "--re", str(re), "--tf", str(tf), "-q", "-d", out,
            "--pfreq", "1000000"]
    if threads > 1:
        argv.append("--openmp")
    app = tg.TaylorGreen(fname="taylor_green")
    t_setup = time.perf_counter()
    app.setup(argv)
    setup = time.perf_counter() - t_setup
    t0 = time.perf_counter()
    app.solver.solve(show_progress=False)
    wall = time.perf_counter() - t0
    fl = app.particles[0]
    x, y, u, v = (fl.get(k) for k in ("x", "y", "u", "v"))
    b = -8.0 * np.pi ** 2 / re
    t = app.solver.t
    ue = -np.exp(b * t) * np.cos(2 * np.pi * x) * np.sin(2 * np.pi * y)
    ve = np.exp(b * t) * np.sin(2 * np.pi * x) * np.cos(2 * np.pi * y)
    err = np.sqrt(np.mean((u - ue) ** 2 + (v - ve) ** 2)) / np.sqrt(np.mean(ue ** 2 + ve ** 2))
    rec = {"case": "taylor_green_2d", "code": f"pysph_{scheme}", "method": f"PySPH {scheme} (examples.taylor_green)",
           "dim": 2, "resolution": N, "particles": int(len(x)), "steps": int(app.solver.count),
           "threads": threads, "wall_seconds": wall,
           "wall_scope": "solver.solve(); excludes code generation/compilation and setup (output every 10^6 steps)",
           "setup_seconds": setup, "dt": float(app.solver.dt), "t_end": float(t),
           "error_metric": "relative rms velocity error at t=1 against the exact decay (Re=100)",
           "error": float(err), "version": pysph_version()}
    return rec


def main(argv=None):
    args = parse_args(__doc__, argv)
    set_thread_env(args.threads)
    try:
        import pysph  # noqa: F401
        import pysph.solver.application  # noqa: F401
    except ImportError as e:
        missing(f"pysph is not installed ({e}); pip install pysph")
    scheme = args.method or ("wcsph" if args.case == "dam_break_2d" else "edac")
    if args.case == "dam_break_2d":
        emit(dam_break_2d(args.resolution, args.threads, scheme, **args.options))
    elif args.case == "taylor_green_2d":
        emit(taylor_green_2d(args.resolution, args.threads, scheme, **args.options))
    else:
        missing(f"pysph driver has no case {args.case}")


if __name__ == "__main__":
    main()
