"""SPlisHSPlasH (pip install pysplishsplash) in 2D (its sim2D mode) or 3D, WCSPH (Becker &
Teschner 2007) or DFSPH (Bender & Koschier 2015), on a generated scene matching the case.

Scene: particle radius r = Δx/2, the column sampled as N × 2N (× N) particles with centres
Δx/2 from the case's walls, the tank a static inverted UnitBox wall with the Bender et al.
(2019) volume-map boundary (SPlisHSPlasH's default).

In 3D that boundary over-counts near its surface: a particle Δx/2 from a flat mesh wall
gets about 2.5 ρ0 at rest (ρ0 at about 1.2Δx; SPlisHSPlasH's own DamBreakModel starts
the fluid 2Δx from its walls), 3.1–3.2 ρ0 on edges and corners, which threw the column
to the far wall within T < 0.15. So in 3D the mesh box is one Δx larger on every side
than the case's tank (`--option wall_offset=…`, in Δx): no particle then starts above
1.1 ρ0, the fluid starts 3r from the mesh as in SPlisHSPlasH's 2D DamBreak, it settles
onto the case's walls (x, y, z ≥ −0.005a), and the front is measured from x = 0 as before.
Its volume map counts cells over the grid SPlisHSPlasH builds, the box padded by 8
supports a side; sized on the box alone (as in 2D) it had 3 cells across the padded
depth at N = 6, and boundary volumes well past one support from the walls. The 2D scene
keeps both as they were (there the boundary adds nothing at Δx/2).

WCSPH uses the same Tait EOS as mlsrk (stiffness K/γ, exponent 7, c = 10 v_ff) with the
step capped at cfl·Δx/c; DFSPH is incompressible (divergence-free + density solver, max
density error 0.1 %), its step from SPlisHSPlasH's own CFL. Both use SPlisHSPlasH's
standard viscosity at ν = 1e-4 m²/s (Re = √(ga)·a/ν ≈ 1000; its 2D scene's 0.01 would
make Re ≈ 10 at a = 0.1 m), set in the material's "Standard viscosity" block (a bare
"viscosity" key is ignored and left SPlisHSPlasH's default 0.01 in runs before this).

Scale: by default the scene is the Froude-similar problem 10× larger (a = 1 m, c and
times × √10, ν × 10^1.5), which leaves Z(T) of an inviscid flow unchanged. At a = 0.1 m
SPlisHSPlasH 2.19 misbehaved here: DFSPH particles left the tank at N ≥ 20, and the WCSPH
front stayed at the wall until T ≈ 0.5 (`--option scale=1` reproduces both). Run through its Python API with a time-step callback: the
clock runs from the end of the first step to the end of the last (scaled by
steps/(steps−1)), so the boundary volume map and scene loading are outside it, and the
time spent in the callback is subtracted.

    python benchmarks/peers/splishsplash.py --case dam_break_2d --resolution 20 --method wcsph
"""

from __future__ import annotations

import glob
import json
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

from _case import CASES, G, emit, missing, parse_args, set_thread_env  # noqa: E402

METHODS = {"wcsph": 0, "dfsph": 4}


def system_gl_dispatch() -> str | None:
    """The system libGLdispatch that must be preloaded (the wheel's copy segfaults here)."""
    for pattern in ("/usr/lib/x86_64-linux-gnu/libGLdispatch.so.0", "/usr/lib/*/libGLdispatch.so.0",
                    "/usr/lib64/libGLdispatch.so.0"):
        hits = glob.glob(pattern)
        if hits:
            return hits[0]
    return None


# SPlisHSPlasH 2.19 pads a volume map's grid by 8 kernel supports around the mesh on every
# side (its log: "Domain - min/max"), so mapResolution counts cells over that padded box.
MAP_PAD_SUPPORTS = 8.0


def scene(case, N: int, method: str, cfl: float, viscosity: float, models: str,
          t_stop: float, map_cell: float = 2.0, wall_offset: float = 1.0) -> dict:
    """wall_offset (3D only): the tank's mesh walls sit this many Δx outside the case's
    walls (see the module docstring); map_cell: volume-map cell size in Δx."""
    a, L, H = case.a, case.length, case.height
    dim = case.dim
    D = getattr(case, "depth", 1.0)  # SPlisHSPlasH is y-up: its z is the case's depth
    dx = a / N
    r = 0.5 * dx
    c = case.sound_speed()
    conf = {"pause": False, "stopAt": t_stop, "sim2D": dim == 2, "particleRadius": r,
            "simulationMethod": METHODS[method], "gravitation": [0, -G, 0],
            "boundaryHandlingMethod": 2, "enablePartioExport": False, "enableVTKExport": False,
            "enableStateExport": False, "enableZSort": False}
    if method == "wcsph":
        conf.update({"cflMethod": 1, "cflFactor": 1.0, "cflMaxTimeStepSize": cfl * dx / c,
                     "WCSPH": {"stiffness": case.bulk_modulus() / case.gamma, "exponent": case.gamma}})
    else:
        conf.update({"cflMethod": 1, "cflFactor": 1.0, "cflMaxTimeStepSize": 0.005,
                     "DFSPH": {"minIterations": 2, "maxIterations": 100, "maxError": 0.1,
                               "maxIterationsV": 100, "maxErrorV": 0.1, "enableDivergenceSolver": True}})
    if dim == 2:
        # volume-map cells of one kernel support (4r = 2Δx) over the tank itself
        size = [L, H, 1.0]
        cells = [int(np.ceil(L / (map_cell * dx))), int(np.ceil(H / (map_cell * dx))), 1]
    else:
        # 3D: the walls of the mesh box move out by wall_offset·Δx on every side (the fluid
        # stays on the lattice (i + ½)Δx of the case), and the map's cells are map_cell·Δx
        # (one support at the default) over the grid SPlisHSPlasH really builds: the box
        # plus its padding of 8 supports a side.
        off = wall_offset * dx
        size = [L + 2 * off, H + 2 * off, D + 2 * off]
        pad = 2.0 * MAP_PAD_SUPPORTS * 4.0 * r
        cells = [int(np.ceil((s + pad) / (map_cell * dx))) for s in size]
    zc = 0.0 if dim == 2 else D / 2
    z0, z1 = (-0.5, 0.5) if dim == 2 else (-r, D + r)
    return {
        "Configuration": conf,
        # the viscosity goes in the method's own block: a bare "viscosity" key is ignored
        # (SPlisHSPlasH then runs at its default 0.01 m²/s)
        "Materials": [{"id": "Fluid", "density0": case.rho0, "viscosityMethod": 1,
                       "Standard viscosity": {"viscosity": viscosity}, "vorticityMethod": 0}],
        "RigidBodies": [{"geometryFile": os.path.join(models, "UnitBox.obj"),
                         "translation": [L / 2, H / 2, zc], "scale": size, "isDynamic": False,
                         "isWall": True, "mapInvert": True, "mapThickness": 0.0, "mapResolution": cells}],
        # SPlisHSPlasH samples a block at start + 2r(i + 1): this start/end gives centres
        # (i + ½)Δx, i = 0..N−1 (and 0..2N−1).
        "FluidBlocks": [{"denseMode": 0, "start": [-r, -r, z0], "end": [a + r, 2 * a + r, z1],
                         "translation": [0, 0, 0], "scale": [1, 1, 1]}],
    }


def dam_break(case_name: str, N: int, threads: int, method: str, cfl: float = 0.4, viscosity: float = 1e-4,
              map_cell: float = 2.0, scale: float = 10.0, wall_offset: float = 1.0) -> dict:
    """viscosity: SPlisHSPlasH's standard viscosity, a kinematic ν (m²/s) at the case's
    size; scale: run the Froude-similar problem with every length × scale (times and
    speeds × √scale, ν × scale^1.5), so Z(T) is unchanged."""
    import pysplishsplash as sph
    base_case = CASES[case_name]
    case = type("Scaled", (base_case,), {"a": base_case.a * scale, "length": base_case.length * scale,
                                         "height": base_case.height * scale,
                                         "depth": getattr(base_case, "depth", 0.0) * scale})
    dim = case.dim

    def layout(X):  # SPlisHSPlasH (x, y up, z) -> the case's (x, depth, height) in 3D
        return X[:, :2] if dim == 2 else np.c_[X[:, 0], X[:, 2], X[:, 1]]
    viscosity_run = viscosity * scale ** 1.5
    dx = case.a / N
    ts_ = case.t_scale()
    T_out = case.T_out()
    t_out = T_out * ts_
    models = os.path.join(os.path.dirname(sys.executable), "data", "models")
    if not os.path.exists(os.path.join(models, "UnitBox.obj")):
        missing(f"SPlisHSPlasH's bundled models are not at {models}")
    work = tempfile.mkdtemp(prefix=f"splash_{method}_{N}_")
    spath = os.path.abspath(os.path.join(work, "scene.json"))
    with open(spath, "w") as f:
        sc = scene(case, N, method, cfl, viscosity_run, models, t_out[-1] + 1e-6, map_cell, wall_offset)
        json.dump(sc, f, indent=1)

    base = sph.Exec.SimulatorBase()
    base.init(useGui=False, outputDir=os.path.join(work, "out"), sceneFile=spath)
    t_setup = time.perf_counter()
    base.initSimulation()
    sim = sph.Simulation.getCurrent()
    tm = sph.TimeManager.getCurrent()
    # the default first step (1 ms) is far above the acoustic limit at these resolutions
    tm.setTimeStepSize(min(tm.getTimeStepSize(), sim.getValueFloat(sim.CFL_MAX_TIMESTEPSIZE)))
    state = {"k": 0, "steps": 0, "cb": 0.0, "first": None, "T": [0.0], "Z": [], "dts": []}
    fluid = sim.getFluidModel(0)
    n = fluid.numActiveParticles()
    X = np.asarray(fluid.getFieldBuffer("position"))
    state["Z"].append(case.front(layout(X[:n]), dx))
    state["k"] = 1

    def on_step():
        t0 = time.perf_counter()
        if state["first"] is None:
            state["first"] = t0
        state["steps"] += 1
        t = tm.getTime()
        state["dts"].append(tm.getTimeStepSize())
        if state["k"] < len(t_out) and t >= t_out[state["k"]] - 1e-9:
            x = layout(np.asarray(fluid.getFieldBuffer("position"))[:n])
            state["T"].append(t / ts_)
            state["Z"].append(case.front(x, dx) if np.all(np.isfinite(x)) else float("nan"))
            while state["k"] < len(t_out) and t >= t_out[state["k"]] - 1e-9:
                state["k"] += 1
        state["last"] = time.perf_counter()
        state["cb"] += state["last"] - t0

    base.setTimeStepCB(on_step)
    t_run = time.perf_counter()
    base.runSimulation()
    steps = state["steps"]
    # callbacks after the first one: their cost is inside [first, last]
    wall = (state["last"] - state["first"] - state["cb"]) * steps / max(steps - 1, 1)
    setup = state["first"] - t_setup - wall / steps  # initSimulation + volume map
    base.cleanup()
    rec = {"case": case.name, "code": f"splishsplash_{method}", "method": method.upper(), "dim": dim,
           "resolution": N, "particles": n, "steps": steps, "threads": threads, "wall_seconds": wall,
           "wall_scope": "time steps only (first-callback to last-callback clock x steps/(steps-1), "
                         "minus callback time); excludes scene loading and the boundary volume map",
           "setup_seconds": setup, "dt_units": "of the scaled run (x 1/sqrt(scale) for a = 0.1 m)",
           "dt": float(np.mean(state["dts"])), "dt_min": float(np.min(state["dts"])),
           "dt_max": float(np.max(state["dts"])), "cfl": cfl if method == "wcsph" else "SPlisHSPlasH CFL 1.0",
           "viscosity": viscosity, "scale": scale, "map_cell_dx": map_cell,
           "map_resolution": sc["RigidBodies"][0]["mapResolution"],
           "wall_offset_dx": wall_offset if dim == 3 else 0.0, "precision": "f32 (wheel's Real)",
           "eos": ("Tait p = K/gamma((rho/rho0)^7 - 1)" if method == "wcsph" else "incompressible (DFSPH)"),
           "version": sph_version(), "scene": spath}
    rec.update(case.error(state["T"], state["Z"]))
    return rec


def sph_version() -> str:
    try:
        from importlib.metadata import version
        return version("pysplishsplash")
    except Exception:
        return "unknown"


def main(argv=None):
    args = parse_args(__doc__, argv)
    set_thread_env(args.threads)
    method = (args.method or "wcsph").lower()
    if method not in METHODS:
        sys.exit(f"--method must be one of {sorted(METHODS)}")
    if args.case not in ("dam_break_2d", "dam_break_3d"):
        missing(f"splishsplash driver has no case {args.case}")
    gl = system_gl_dispatch()
    if gl and gl not in os.environ.get("LD_PRELOAD", ""):
        # the preload has to be in place when the process starts: re-exec with it
        env = dict(os.environ, LD_PRELOAD=gl)
        os.execve(sys.executable, [sys.executable] + sys.argv, env)
    try:
        import pysplishsplash  # noqa: F401
    except ImportError as e:
        missing(f"pysplishsplash is not installed ({e}); pip install pysplishsplash")
    emit(dam_break(args.case, args.resolution, args.threads, method, **args.options))


if __name__ == "__main__":
    main()
