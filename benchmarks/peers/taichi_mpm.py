"""MLS-MPM (Hu et al. 2018, "A moving least squares material point method") written in
Taichi the way it is commonly written (taichi's mpm88/mpm99): quadratic B-spline weights,
APIC transfers (Jiang et al. 2015), one P2G / grid / G2P kernel per step. The fluid is
weakly compressible with the same Tait EOS as mlsrk, p = K/γ (J^−γ − 1), on the volume
ratio J carried per particle (J ← J(1 + Δt tr C)).

Grid: spacing h = 2Δx (2 particles per cell per axis), walls at grid nodes with slip,
separating conditions (v·n ≥ 0 is kept, v·n < 0 is zeroed). Time step fixed at
Δt = cfl·h/(c + v_ff), v_ff = √(2g·2a), shortened to land on each output time.

    python benchmarks/peers/taichi_mpm.py --case dam_break_2d --resolution 20 --threads 1
    python benchmarks/peers/taichi_mpm.py --case dam_break_3d --resolution 10 --threads 1

The 3D case is the same kernel with dim = 3 (x, depth, height), as taichi's mpm3d.
"""

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

from _case import CASES, G, emit, missing, parse_args, set_thread_env  # noqa: E402


def dam_break(ti, case, N: int, threads: int, cfl: float = 0.4, precision: str = "f32",
              t_end_T: float | None = None) -> dict:
    """The dam break in 2D (x, height) or 3D (x, depth, height), gravity on the last axis.
    t_end_T: stop at that dimensionless time T (default: the case's end) — a throughput run."""
    dim = case.dim
    real = ti.f32 if precision == "f32" else ti.f64
    npreal = np.float32 if precision == "f32" else np.float64
    ti.init(arch=ti.cpu, cpu_max_num_threads=threads, default_fp=real, offline_cache=True,
            log_level=ti.WARN)
    a = case.a
    extent = [case.length, case.height] if dim == 2 else [case.length, case.depth, case.height]
    column = [a, 2 * a] if dim == 2 else [a, case.depth, 2 * a]
    dxp = a / N                      # particle spacing
    h = 2.0 * dxp                    # grid spacing
    if dim == 3 and N % 2:
        raise ValueError(f"3D needs an even N so the depth wall falls on a grid node, got {N}")
    inv_h = 1.0 / h
    pad = 3                          # grid nodes outside the walls
    cells = [int(round(e / h)) for e in extent]
    shape = tuple(c + 2 * pad + 1 for c in cells)
    upper = ti.Vector([pad + c for c in cells])       # wall node index on the high side
    c = case.sound_speed()
    K, gamma, rho0 = case.bulk_modulus(), case.gamma, case.rho0
    p_vol = dxp ** dim
    p_mass = rho0 * p_vol
    v_ff = np.sqrt(2.0 * G * 2.0 * a)
    dt_cfl = cfl * h / (c + v_ff)
    up = dim - 1

    # Column particles on the Δx lattice, centres Δx/2 from the walls; J from hydrostatics.
    idx = np.meshgrid(*[np.arange(int(round(col / dxp))) for col in column], indexing="ij")
    X0 = np.stack([(i.ravel() + 0.5) * dxp for i in idx], axis=1)
    p_hydro = rho0 * G * (2.0 * a - X0[:, up])
    J0 = (1.0 + gamma * p_hydro / K) ** (-1.0 / gamma)
    n = len(X0)

    x = ti.Vector.field(dim, dtype=real, shape=n)
    v = ti.Vector.field(dim, dtype=real, shape=n)
    C = ti.Matrix.field(dim, dim, dtype=real, shape=n)
    J = ti.field(dtype=real, shape=n)
    grid_v = ti.Vector.field(dim, dtype=real, shape=shape)
    grid_m = ti.field(dtype=real, shape=shape)
    shift = pad * h                  # node 0 sits at (−shift, ..., −shift)
    lo = ti.Vector([0.0] * dim)
    hi = ti.Vector(extent)
    neighbourhood = ti.ndrange(*([3] * dim))

    @ti.kernel
    def substep(dt: real):
        for I in ti.grouped(grid_m):
            grid_v[I] = ti.Vector.zero(real, dim)
            grid_m[I] = 0
        for p in x:  # P2G (MLS-MPM: stress folded into the APIC affine matrix)
            Xp = (x[p] + shift) * inv_h
            base = int(Xp - 0.5)
            fx = Xp - base
            w = [0.5 * (1.5 - fx) ** 2, 0.75 - (fx - 1) ** 2, 0.5 * (fx - 0.5) ** 2]
            pressure = K / gamma * (J[p] ** (-gamma) - 1.0)
            # Kirchhoff stress τ = −J p I; MLS-MPM force term −Δt V0 (4/h²) τ
            affine = (dt * p_vol * 4 * inv_h * inv_h * J[p] * pressure) * ti.Matrix.identity(real, dim) \
                + p_mass * C[p]
            for offset in ti.static(ti.grouped(neighbourhood)):
                dpos = (offset - fx) * h
                weight = 1.0
                for d in ti.static(range(dim)):
                    weight *= w[offset[d]][d]
                grid_v[base + offset] += weight * (p_mass * v[p] + affine @ dpos)
                grid_m[base + offset] += weight * p_mass
        for I in ti.grouped(grid_m):  # grid: momentum → velocity, gravity, walls
            if grid_m[I] > 0:
                gv = grid_v[I] / grid_m[I]
                gv[up] -= dt * G
                for d in ti.static(range(dim)):
                    if I[d] <= pad and gv[d] < 0:
                        gv[d] = 0
                    if I[d] >= upper[d] and gv[d] > 0:
                        gv[d] = 0
                grid_v[I] = gv
        for p in x:  # G2P (APIC)
            Xp = (x[p] + shift) * inv_h
            base = int(Xp - 0.5)
            fx = Xp - base
            w = [0.5 * (1.5 - fx) ** 2, 0.75 - (fx - 1) ** 2, 0.5 * (fx - 0.5) ** 2]
            new_v = ti.Vector.zero(real, dim)
            new_C = ti.Matrix.zero(real, dim, dim)
            for offset in ti.static(ti.grouped(neighbourhood)):
                dpos = (offset - fx) * h
                weight = 1.0
                for d in ti.static(range(dim)):
                    weight *= w[offset[d]][d]
                g_v = grid_v[base + offset]
                new_v += weight * g_v
                new_C += 4 * inv_h * inv_h * weight * g_v.outer_product(dpos)
            v[p] = new_v
            C[p] = new_C
            J[p] *= 1 + dt * new_C.trace()
            x[p] = ti.math.clamp(x[p] + dt * new_v, lo, hi)

    def reset():
        x.from_numpy(X0.astype(npreal))
        v.fill(0)
        C.fill(0)
        J.from_numpy(J0.astype(npreal))

    # Warm up: compile every kernel (dt = 0 leaves a resting state unchanged), then reset.
    t0 = time.perf_counter()
    reset()
    substep(0.0)
    _ = x.to_numpy()
    ti.sync()
    jit_seconds = time.perf_counter() - t0
    reset()
    ti.sync()

    T_out = case.T_out()
    if t_end_T is not None:
        T_out = T_out[T_out <= float(t_end_T) + 1e-12]
    ts = case.t_scale()
    Z, steps, t = [], 0, 0.0
    dts = []
    wall = time.perf_counter()
    for k, T in enumerate(T_out):
        if k > 0:
            interval = (T - T_out[k - 1]) * ts
            m = int(np.ceil(interval / dt_cfl - 1e-9))
            dt = interval / m
            dts.append(dt)
            for _ in range(m):
                substep(dt)
            steps += m
            t += interval
        xs = x.to_numpy()
        ti.sync()
        Z.append(case.front(xs, dxp))
    wall = time.perf_counter() - wall
    Jn = J.to_numpy()
    rec = {"case": case.name, "code": "taichi_mpm", "method": "MLS-MPM (APIC, quadratic B-spline)",
           "dim": dim, "resolution": N, "particles": n, "grid": list(shape), "steps": steps,
           "threads": threads, "wall_seconds": wall,
           "wall_scope": "time stepping + reading positions at 61 output times; "
                         "excludes ti.init, JIT compilation (warm-up) and setup",
           "setup_seconds": jit_seconds, "dt": float(np.mean(dts)), "dt_min": float(min(dts)),
           "cfl": cfl, "precision": precision, "eos": "p = K/gamma (J^-gamma - 1), gamma=7",
           "sound_speed": c, "J_range": [float(Jn.min()), float(Jn.max())],
           "version": ".".join(map(str, ti.__version__))}
    rec.update(case.error(T_out, Z))
    return rec


def main(argv=None):
    args = parse_args(__doc__, argv)
    set_thread_env(args.threads)
    try:
        import taichi as ti
    except ImportError as e:
        missing(f"taichi is not installed ({e}); pip install taichi")
    if args.case not in ("dam_break_2d", "dam_break_3d"):
        missing(f"taichi_mpm has no case {args.case}")
    emit(dam_break(ti, CASES[args.case], args.resolution, args.threads, **args.options))


if __name__ == "__main__":
    main()
