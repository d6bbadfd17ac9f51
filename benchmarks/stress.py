"""Stability stress tests (issue 7 item 4): scenes built to break the solver, each run to
a fixed simulated time (or step count) while watching for non-finite state, energy gain
and runaway speeds. A failure must be an mlsrk.DivergenceError naming the step and the
particle ids, never a silent NaN: every completed step is checked for finite positions,
velocities and F here, independently of the core's own check.

Cases (2D unless the record says dim = 3):
  jitter_cluster  resting water column and resting rubber block, lattice jittered by
                  0.45 Δx, or with a cluster of 8 particles within 1e-6 Δx of one point
  collision       two Neo-Hookean disks approaching at a fraction of their sound speed c
  stiffness       stiff block (E = 1e8 Pa) on a soft one (E = 1e4 Pa) and the reverse
  rest_column     resting water column and rubber block for 10^5 steps
  cfl_sweep       per material, a block dropped on the floor (a collapsing column for
                  the fluid) at cfl = 0.2 ... 8: largest factor that stays stable
  far_particle    one particle 1e4 Δx (and 1e7 Δx) away from a block, or thrown at 1e3 m/s

Writes benchmarks/out/stress.json (one record per run) and prints one table per case.

    python benchmarks/stress.py [--quick] [--cases collision,cfl_sweep] [--column-steps 100000]
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

import mlsrk  # noqa: E402
from _common import commit, write_json  # noqa: E402

G = 9.81
CFL_FACTORS = (0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.6, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0)
CLEAR_ERROR = re.compile(r"step \d+.*ids \d+", re.S)


# ---- driving and watching a run ----------------------------------------------------------
def total_energy(sim) -> float:
    """Kinetic + stored (elastic or EOS) + gravitational energy (J, per unit depth in 2D).
    NaN when a particle is inverted (J <= 0), which the next step turns into a divergence."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return sim.kinetic_energy() + sim.elastic_energy() + sim.gravitational_energy()


def state_finite(sim) -> bool:
    return bool(np.isfinite(sim.positions).all() and np.isfinite(sim.velocities).all()
                and np.isfinite(sim.F).all())


class Outcome:
    """What a driven run did: steps, wall time, and how it ended (None = reached the end;
    otherwise the DivergenceError's message). silent_nan is set when a step returned
    normally with non-finite state (a core bug: it must raise instead)."""

    def __init__(self):
        self.steps = 0
        self.wall = 0.0
        self.error = None
        self.error_step = None
        self.silent_nan_step = None
        self.stopped = None  # set by a watcher (e.g. "runaway")

    @property
    def finite(self) -> bool:
        return self.error is None and self.silent_nan_step is None

    @property
    def clear_error(self) -> bool | None:
        return None if self.error is None else bool(CLEAR_ERROR.search(self.error))

    def failure(self) -> str:
        if self.silent_nan_step is not None:
            return f"SILENT NaN at step {self.silent_nan_step}"
        if self.error is not None:
            return f"DivergenceError at step {self.error_step}"
        return self.stopped or ""


def drive(sim, *, until=None, steps=None, dt=None, watch=None, every=10, max_steps=None) -> Outcome:
    """Steps `sim` to time `until` or for `steps` steps. dt: None (the core's adaptive
    step) or a function of sim giving the step to take. watch(sim) is called every
    `every` steps and at the end; it may return a string to stop the run (a runaway the
    core has no reason to flag, e.g. with a prescribed dt)."""
    out = Outcome()
    s0 = sim.steps
    t0 = time.perf_counter()
    try:
        while True:
            if steps is not None and sim.steps - s0 >= steps:
                break
            if until is not None and sim.time >= until * (1 - 1e-9):
                break
            if max_steps is not None and sim.steps - s0 >= max_steps:
                out.stopped = f"step cap {max_steps} at t = {sim.time:.3g} s"
                break
            if dt is None:
                h = None
                if until is not None:  # land on `until` like Simulation.advance
                    d = sim.stable_dt()
                    if sim.time + d * (1 + 1e-9) >= until:
                        h = until - sim.time
                sim.step(h)
            else:
                d = dt(sim)
                sim.step(min(d, until - sim.time) if until is not None else d)
            if not state_finite(sim):
                out.silent_nan_step = sim.steps
                break
            if watch is not None and (sim.steps - s0) % every == 0:
                why = watch(sim)
                if why:
                    out.stopped = why
                    break
    except mlsrk.DivergenceError as e:
        out.error = str(e)
        m = re.search(r"step (\d+)", out.error)
        out.error_step = int(m.group(1)) if m else None
    out.wall = time.perf_counter() - t0
    out.steps = sim.steps - s0
    if watch is not None and out.finite and not out.stopped:
        why = watch(sim)
        if why:
            out.stopped = why
    return out


class EnergyWatch:
    """Tracks E_max − E0 and the largest speed; flags a runaway when the energy gain
    exceeds `gain_limit` · scale or a speed exceeds `speed_limit`."""

    def __init__(self, sim, scale, gain_limit=None, speed_limit=None):
        self.E0 = total_energy(sim)
        self.scale = scale
        self.gain = 0.0
        self.umax = float(np.linalg.norm(sim.velocities, axis=1).max())
        self.gain_limit, self.speed_limit = gain_limit, speed_limit

    def __call__(self, sim):
        E = total_energy(sim)
        if np.isfinite(E):
            self.gain = max(self.gain, (E - self.E0) / self.scale)
        u = float(np.linalg.norm(sim.velocities, axis=1).max())
        self.umax = max(self.umax, u)
        if self.gain_limit is not None and self.gain > self.gain_limit:
            return f"runaway: energy gain {self.gain:.3g} at step {sim.steps}"
        if self.speed_limit is not None and u > self.speed_limit:
            return f"runaway: speed {u:.3g} m/s at step {sim.steps}"
        return None


def record(case, variant, sim, out: Outcome, metric, value, **extra) -> dict:
    r = {"case": case, "variant": variant, "code": "mlsrk", "dim": sim.dim,
         "particles": int(sim.num_particles), "steps": int(out.steps), "threads": sim.threads,
         "wall_seconds": out.wall, "error_metric": metric, "error": _num(value),
         "finite": out.finite, "failure": out.failure(), "divergence_message": out.error,
         "clear_error": out.clear_error, "silent_nan": out.silent_nan_step is not None,
         "simulated_seconds": float(sim.time)}
    r.update({k: _num(v) for k, v in extra.items()})
    return r


def _num(v):
    if isinstance(v, (np.floating, np.integer)):
        v = v.item()
    if isinstance(v, float) and not np.isfinite(v):
        return None
    return v


def start_volume(sim) -> float:
    """Σ V0 det F: the volume of the initial state (a hydrostatic start is compressed);
    sim.volumes is only refreshed by the first step."""
    return float(np.sum(sim.rest_volumes * np.linalg.det(sim.F)))


def _sorted(sim, a):
    return a[np.argsort(sim.ids)]


# ---- 1. jittered and clustered particles ------------------------------------------------
def water(dim, dx, H=0.2, W=0.1):
    c = 10 * np.sqrt(2 * G * H)
    return mlsrk.Fluid(density=1000.0, bulk_modulus=1000.0 * c * c), c


RUBBER = mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3)


def cluster_positions(x, dx, count, seed=5):
    """Moves the `count` particles nearest the body's center onto (within 1e-6 Δx of) the
    nearest one: a clump of nearly coincident particles next to a hole."""
    c0 = x.mean(axis=0)
    k = int(np.argmin(np.linalg.norm(x - c0, axis=1)))
    near = np.argsort(np.linalg.norm(x - x[k], axis=1), kind="stable")[:count]
    x = x.copy()
    x[near] = x[k] + 1e-6 * dx * np.random.default_rng(seed).standard_normal((count, x.shape[1]))
    return x


def jitter_scene(body, dim, dx, jitter=0.0, cluster=0):
    """A resting body: `water` fills a column W × 2W with walls (hydrostatic start),
    `rubber` is a 2W × W block on the floor of a wider box."""
    if body == "water":
        W, H = 0.1, 0.2
        lo, hi = (0.0,) * dim, (W,) * (dim - 1) + (3 * H,)
        box = mlsrk.Box(lo, (W,) * (dim - 1) + (H,))
        mat, _ = water(dim, dx, H, W)
    else:
        W, H = 0.2, 0.1
        lo, hi = (0.0,) * dim, (0.4,) * (dim - 1) + (0.3,)
        box = mlsrk.Box((0.1,) * (dim - 1) + (0.0,), (0.1 + W,) * (dim - 1) + (H,))
        mat = RUBBER
    sim = mlsrk.Simulation(dim=dim, spacing=dx, domain=(lo, hi), threads=1)
    x, V = mlsrk.sample(box, dx, jitter=jitter, seed=3)
    if cluster:
        x = cluster_positions(x, dx, cluster)
    sim.add_particles(x, V, mat)
    sim.set_hydrostatic()
    return sim, H


def run_jitter(body, dim, dx, jitter, cluster, until):
    sim, H = jitter_scene(body, dim, dx, jitter, cluster)
    V0 = start_volume(sim)
    w = EnergyWatch(sim, sim.masses.sum() * G * H)
    out = drive(sim, until=until, watch=w)
    drift = sim.volumes.sum() / V0 - 1 if out.finite else float("nan")
    variant = f"{body} jitter {jitter:g}dx" + (f" cluster {cluster}" if cluster else "")
    return record("jitter_cluster", variant, sim, out, "volume drift", drift,
                  energy_gain_over_MgH=w.gain, max_speed_over_sqrt_gH=w.umax / np.sqrt(G * H),
                  jitter=jitter, cluster=cluster)


# ---- 2. colliding elastic bodies ----------------------------------------------------------
def collision_scene(frac, dim=2, dx=0.005, R=0.05, mat=RUBBER, blending=0.98):
    """Two disks (balls) of radius R, 2Δx apart, approaching each other at ±frac·c; no
    gravity, no walls: momentum is conserved exactly by the internal forces."""
    v = frac * mat.sound_speed
    sim = mlsrk.Simulation(dim=dim, spacing=dx, domain=None, gravity=(0.0,) * dim,
                           blending=blending, threads=1)
    ca = np.array([-R - dx] + [0.0] * (dim - 1))
    sim.add(mlsrk.Sphere(tuple(ca), R), mat, velocity=[v] + [0.0] * (dim - 1))
    sim.add(mlsrk.Sphere(tuple(-ca), R), mat, velocity=[-v] + [0.0] * (dim - 1))
    return sim, v


def run_collision(frac, dim=2, dx=0.005, R=0.05, transits=10):
    sim, v = collision_scene(frac, dim, dx, R)
    until = 2 * dx / v + transits * 2 * R / RUBBER.sound_speed
    P0, M = sim.momentum(), sim.masses.sum()
    E0 = sim.kinetic_energy() + sim.elastic_energy()
    state = {"dP": 0.0, "E": 1.0, "Jmin": 1.0}

    def watch(s):
        state["dP"] = max(state["dP"], float(np.abs(s.momentum() - P0).max() / (M * v)))
        with np.errstate(invalid="ignore", divide="ignore"):
            E = (s.kinetic_energy() + s.elastic_energy()) / E0
        if np.isfinite(E):
            state["E"] = max(state["E"], E)
        state["Jmin"] = min(state["Jmin"], float(np.linalg.det(s.F).min()))

    out = drive(sim, until=until, watch=watch, every=5)
    return record("collision", f"{frac:g} c each", sim, out, "momentum drift |dP|/(M v)", state["dP"],
                  speed=v, sound_speed=RUBBER.sound_speed, speed_over_c=frac,
                  max_energy_over_E0=state["E"], min_J=state["Jmin"])


# ---- 3. stiffness ratio 10^4 -----------------------------------------------------------
def stiffness_scene(stiff_on_top=True, dx=0.005, E_soft=1e4, ratio=1e4, Hb=0.05):
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (0.3, 0.3)), threads=1)
    soft = mlsrk.NeoHookean(density=1000.0, youngs_modulus=E_soft, poisson_ratio=0.3)
    stiff = mlsrk.NeoHookean(density=1000.0, youngs_modulus=E_soft * ratio, poisson_ratio=0.3)
    lower, upper = (soft, stiff) if stiff_on_top else (stiff, soft)
    a = sim.add(mlsrk.Box((0.1, 0.0), (0.2, Hb)), lower)
    b = sim.add(mlsrk.Box((0.1, Hb), (0.2, 2 * Hb)), upper)
    return sim, a, b, soft, stiff


def soft_sag_estimate(stiff_on_top, soft, Hb=0.05, rho=1000.0):
    """Static shortening of the soft block, laterally free, plane strain
    (E' = E/(1 − ν²)): its own weight gives ρgH²/2E', a block on top ρgH·H/E'."""
    Ep = soft.youngs_modulus / (1 - soft.poisson_ratio ** 2)
    own = rho * G * Hb ** 2 / (2 * Ep)
    return own + (rho * G * Hb * Hb / Ep if stiff_on_top else 0.0)


def run_stiffness(stiff_on_top, dx=0.005, until=0.2):
    sim, a, b, soft, stiff = stiffness_scene(stiff_on_top, dx)
    soft_ids, stiff_ids = (a.ids, b.ids) if stiff_on_top else (b.ids, a.ids)
    x0 = sim.positions[np.argsort(sim.ids)].copy()
    w = EnergyWatch(sim, sim.masses.sum() * G * 0.1)
    shortening, strain = [], [0.0]
    is_stiff = np.zeros(sim.num_particles, bool)
    is_stiff[stiff_ids] = True

    def watch(s):
        w(s)
        x = _sorted(s, s.positions)
        # top of the soft block moves down by its shortening (its bottom rests on the floor
        # when it is below; when it is on top, the stiff block below barely moves)
        top = soft_ids[x0[soft_ids, 1] > x0[soft_ids, 1].max() - 0.5 * dx]
        bot = soft_ids[x0[soft_ids, 1] < x0[soft_ids, 1].min() + 0.5 * dx]
        shortening.append(float(-(x[top, 1] - x0[top, 1]).mean() + (x[bot, 1] - x0[bot, 1]).mean()))
        F = _sorted(s, s.F)[is_stiff]
        strain.append(float(np.abs(F - np.eye(2)).max()))

    out = drive(sim, until=until, watch=watch, every=20)
    est = soft_sag_estimate(stiff_on_top, soft)
    mean_short = float(np.mean(shortening[len(shortening) // 2:])) if shortening else float("nan")
    Jsoft = np.linalg.det(_sorted(sim, sim.F)[~is_stiff]).min()
    name = "stiff (1e8 Pa) on soft (1e4 Pa)" if stiff_on_top else "soft (1e4 Pa) on stiff (1e8 Pa)"
    return record("stiffness", name, sim, out, "soft shortening / static estimate",
                  mean_short / est, soft_shortening_m=mean_short, static_estimate_m=est,
                  energy_gain_over_MgH=w.gain, max_stiff_strain=max(strain),
                  stiff_strain_estimate=1000 * G * 0.1 / stiff.youngs_modulus, min_J_soft=float(Jsoft))


# ---- 4. long resting column -----------------------------------------------------------
def rest_scene(body, cells):
    if body == "water":
        H, W = 0.2, 0.1
        dx = W / cells
        mat, _ = water(2, dx, H, W)
        sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (W, 3 * H)), threads=1)
        sim.add(mlsrk.Box((0, 0), (W, H)), mat)
        sim.set_hydrostatic()
        return sim, H
    dx = 0.2 / cells
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (0.4, 0.4)), threads=1)
    sim.add(mlsrk.Box((0.1, 0.0), (0.3, 0.1)), RUBBER)
    return sim, 0.1


def run_rest(body, cells, steps):
    sim, H = rest_scene(body, cells)
    x0 = sim.positions[np.argsort(sim.ids)].copy()
    V0 = start_volume(sim)
    w = EnergyWatch(sim, sim.masses.sum() * G * H)
    speeds = []

    def watch(s):
        w(s)
        speeds.append(float(np.linalg.norm(s.velocities, axis=1).max()))

    out = drive(sim, steps=steps, watch=watch, every=100)
    drift = np.abs(_sorted(sim, sim.positions) - x0).max() / sim.spacing
    tenth = max(1, len(speeds) // 10)
    return record("rest_column", f"{body} {sim.num_particles} particles", sim, out,
                  "max drift (spacings)", float(drift), volume_drift=sim.volumes.sum() / V0 - 1,
                  energy_gain_over_MgH=w.gain,
                  max_speed_first_tenth=max(speeds[:tenth]), max_speed_last_tenth=max(speeds[-tenth:]),
                  speed_scale_sqrt_gH=float(np.sqrt(G * H)))


# ---- 5. CFL factor sweep ----------------------------------------------------------------
def cfl_materials():
    fluid, _ = water(2, 0.01, H=0.1)
    return {"Fluid": fluid, "NeoHookean": RUBBER, "Snow": mlsrk.Snow(), "Sand": mlsrk.Sand(),
            "VonMises": mlsrk.VonMises()}


def cfl_scene(name, mat, dx=0.01, cfl=1.0):
    """A 0.1 × 0.1 block dropped from 2 cm onto the floor (the fluid: a square column
    released at rest, which collapses), in a 0.3 × 0.3 box."""
    sim = mlsrk.Simulation(dim=2, spacing=dx, domain=((0, 0), (0.3, 0.3)), cfl=min(cfl, 1.0), threads=1)
    y0 = 0.0 if name == "Fluid" else 0.02
    sim.add(mlsrk.Box((0.1, y0), (0.2, y0 + 0.1)), mat)
    sim.set_hydrostatic()
    return sim, y0 + 0.1


def cfl_dt(cfl, c):
    """The core's adaptive step (Solver::stable_dt) with the Courant factor `cfl`, which
    Simulation only accepts in (0, 1]: min(dt_max, 0.25 √(Δx/g), cfl Δx/(c + |u|_max))."""
    def dt(sim):
        u = float(np.linalg.norm(sim.velocities, axis=1).max())
        h = sim.spacing
        return min(sim.params.dt_max, 0.25 * np.sqrt(h / G), cfl * h / (c + u))
    return dt


def run_cfl(name, mat, cfl, dx=0.01, until=0.2):
    sim, top = cfl_scene(name, mat, dx, cfl)
    c = mat.sound_speed  # the core's c_max for a one-material scene
    # stable: no energy gain beyond 5% of M g h_top, no speed beyond twice the free-fall speed
    vmax = 2 * np.sqrt(2 * G * top)
    w = EnergyWatch(sim, sim.masses.sum() * G * top, gain_limit=0.05, speed_limit=vmax)
    nominal = until / cfl_dt(cfl, c)(sim)
    out = drive(sim, until=until, dt=cfl_dt(cfl, c), watch=w, every=5, max_steps=int(20 * nominal) + 100)
    stable = out.finite and not out.stopped
    return record("cfl_sweep", f"{name} cfl {cfl:g}", sim, out, "energy gain / (M g h)", w.gain,
                  material=name, cfl=cfl, stable=stable, max_speed=w.umax, speed_limit=vmax,
                  sound_speed=c)


def largest_stable(recs):
    """Largest factor below the first unstable one (and whether a larger one passed again)."""
    best, failed, later = None, False, []
    for r in sorted(recs, key=lambda r: r["cfl"]):
        if not r["stable"]:
            failed = True
        elif not failed:
            best = r["cfl"]
        else:
            later.append(r["cfl"])
    return best, later


# ---- 6. a particle far from all others --------------------------------------------------
def far_scene(dim, extra=None, velocity=None, dx=None):
    dx = dx or (0.01 if dim == 2 else 0.02)
    sim = mlsrk.Simulation(dim=dim, spacing=dx, domain=None, threads=1)
    sim.add_collider(mlsrk.Plane((0.0,) * dim, (0.0,) * (dim - 1) + (1.0,)), contact="slip")
    sim.add(mlsrk.Box((0.0,) * dim, (0.1,) * dim), RUBBER)
    if extra is not None:
        sim.add_particles(np.array([extra], float), dx ** dim, RUBBER,
                          velocity=[velocity if velocity is not None else [0.0] * dim])
    return sim


FAR_VARIANTS = {
    # name: (position as multiples of (Δx, ..., Δx) or metres, velocity m/s)
    "far 1e4 dx": (lambda dim, dx: [1e4 * dx] + [0.0] * (dim - 2) + [0.5 * dx], None),
    "far 1e7 dx": (lambda dim, dx: [-1e7 * dx] + [1e7 * dx] * (dim - 2) + [0.5 * dx], None),
    "thrown 1e3 m/s": (lambda dim, dx: [0.1 + 4 * dx] + [0.05] * (dim - 2) + [0.2],
                       lambda dim: [1000.0] + [0.0] * (dim - 1)),
}


def run_far(dim, until):
    dx = 0.01 if dim == 2 else 0.02
    base = far_scene(dim, dx=dx)
    ob = drive(base, until=until)
    xb = _sorted(base, base.positions).copy()
    recs = [record("far_particle", "baseline block", base, ob, "block deviation (spacings)", 0.0,
                   seconds_per_step=ob.wall / max(ob.steps, 1), step_time_ratio=1.0)]
    n = base.num_particles
    for name, (pos, vel) in FAR_VARIANTS.items():
        p0 = np.array(pos(dim, dx))
        v0 = np.array(vel(dim)) if vel else np.zeros(dim)
        sim = far_scene(dim, p0, v0, dx)
        out = drive(sim, until=until)
        x = _sorted(sim, sim.positions)
        u = _sorted(sim, sim.velocities)
        dev = np.abs(x[:n] - xb).max() / dx if out.finite else float("nan")
        if vel:  # ballistic flight: x0 + v t + g t²/2 (it never gets near the floor)
            t = sim.time
            ref = p0 + v0 * t + 0.5 * np.asarray(sim.gravity) * t * t
        else:    # resting on the floor plane
            ref = p0
        err = np.abs(x[n] - ref).max() / dx if out.finite else float("nan")
        recs.append(record("far_particle", name, sim, out, "lone particle error vs reference (spacings)", err,
                           block_deviation_spacings=dev, lone_speed=float(np.linalg.norm(u[n])),
                           seconds_per_step=out.wall / max(out.steps, 1),
                           step_time_ratio=(out.wall / max(out.steps, 1)) / (ob.wall / max(ob.steps, 1))))
    return recs


# ---- the benchmark ----------------------------------------------------------------------
def _fmt(v, spec=".3g"):
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "NO"
    if isinstance(v, float):
        return format(v, spec)
    return str(v)


def print_table(title, recs, cols):
    print(f"\n{title}")
    heads = ["variant", "dim", "n", "steps", "wall s", "finite"] + [c[0] for c in cols] + ["failure"]
    rows = [[r["variant"], r["dim"], r["particles"], r["steps"], _fmt(r["wall_seconds"], ".2f"),
             _fmt(r["finite"])] + [_fmt(r.get(k)) for _, k in cols] + [r["failure"] or "—"] for r in recs]
    widths = [max(len(str(h)), *(len(str(row[i])) for row in rows)) for i, h in enumerate(heads)]
    line = lambda cells: "| " + " | ".join(str(c).ljust(w) for c, w in zip(cells, widths)) + " |"  # noqa: E731
    print(line(heads))
    print("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    for row in rows:
        print(line(row))
    sys.stdout.flush()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="small sizes and times (a smoke run)")
    ap.add_argument("--cases", default="jitter_cluster,collision,stiffness,rest_column,cfl_sweep,far_particle")
    ap.add_argument("--column-steps", type=int, default=100000)
    ap.add_argument("--out", default="stress.json")
    args = ap.parse_args(argv)
    mlsrk.set_num_threads(1)
    q = args.quick
    cases = args.cases.split(",")
    rev = commit()
    records = []
    t_start = time.perf_counter()

    def add(recs):
        for r in recs:
            r["commit"] = rev
        records.extend(recs)
        return recs

    if "jitter_cluster" in cases:
        recs = []
        for dim, dx, until in ([(2, 0.01, 0.2)] if q else [(2, 0.005, 0.5), (3, 0.02, 0.2)]):
            for body in ("water", "rubber"):
                for jitter, cluster in ((0.0, 0), (0.45, 0), (0.0, 8), (0.45, 8)):
                    recs.append(run_jitter(body, dim, dx, jitter, cluster, until))
        print_table("1. jittered / clustered particles (resting bodies)", add(recs),
                    [("volume drift", "error"), ("E gain/MgH", "energy_gain_over_MgH"),
                     ("max ‖u‖/sqrt(gH)", "max_speed_over_sqrt_gH")])

    if "collision" in cases:
        recs = [run_collision(f, 2, 0.01 if q else 0.005) for f in (0.05, 0.1, 0.2, 0.3, 0.5, 1.0)]
        if not q:
            recs += [run_collision(f, 3, 0.0125, transits=4) for f in (0.1, 0.5)]
        print_table("2. colliding Neo-Hookean disks (c = %.2f m/s)" % RUBBER.sound_speed, add(recs),
                    [("‖dP‖/(Mv)", "error"), ("max E/E0", "max_energy_over_E0"), ("min J", "min_J")])

    if "stiffness" in cases:
        recs = [run_stiffness(top, 0.01 if q else 0.005, 0.05 if q else 0.2) for top in (True, False)]
        print_table("3. stiffness ratio 1e4 between two blocks in contact", add(recs),
                    [("shortening/est", "error"), ("est (m)", "static_estimate_m"),
                     ("E gain/MgH", "energy_gain_over_MgH"), ("max stiff ‖F-I‖", "max_stiff_strain"),
                     ("min J soft", "min_J_soft")])

    if "rest_column" in cases:
        steps = 2000 if q else args.column_steps
        recs = [run_rest("water", 10 if q else 20, steps), run_rest("rubber", 10 if q else 20, steps)]
        print_table(f"4. resting bodies for {steps} steps", add(recs),
                    [("drift (dx)", "error"), ("volume drift", "volume_drift"),
                     ("E gain/MgH", "energy_gain_over_MgH"), ("‖u‖ first 10%", "max_speed_first_tenth"),
                     ("‖u‖ last 10%", "max_speed_last_tenth")])

    if "cfl_sweep" in cases:
        recs = []
        mats = cfl_materials()
        summary = []
        for dx in ((0.01,) if q else (0.01, 0.005)):
            for name, mat in mats.items():
                mine = []
                for cfl in CFL_FACTORS:
                    mine.append(run_cfl(name, mat, cfl, dx))
                    mine[-1]["spacing"] = dx
                recs += mine
                best, later = largest_stable(mine)
                summary.append((name, dx, best, later, mine))
        add(recs)
        print("\n5. CFL factor sweep (block dropped 2 cm / fluid column collapse, 0.2 s simulated;"
              " stable = finite, energy gain <= 5% M g h, |u| <= 2 sqrt(2 g h))")
        print("| material | dx | " + " | ".join(f"{c:g}" for c in CFL_FACTORS) + " | largest stable |")
        print("|---|---|" + "---|" * len(CFL_FACTORS) + "---|")
        for name, dx, best, later, mine in summary:
            marks = []
            for r in mine:
                if r["stable"]:
                    marks.append("ok")
                elif r["silent_nan"]:
                    marks.append("NaN!")
                elif r["divergence_message"]:
                    marks.append("DE" if r["clear_error"] else "DE?")
                else:
                    marks.append("run")
            extra = f" (also ok at {', '.join(f'{c:g}' for c in later)})" if later else ""
            print(f"| {name} | {dx:g} | " + " | ".join(marks) + f" | {_fmt(best)}{extra} |")
            for r in mine:
                r["largest_stable_cfl"] = best
        print("ok: stable; DE: DivergenceError naming step and ids; run: finite runaway "
              "(energy or speed limit; dt is prescribed, so the core's dt-collapse check is off)")
        sys.stdout.flush()

    if "far_particle" in cases:
        recs = []
        for dim, until in ((2, 0.01 if q else 0.05), (3, 0.005 if q else 0.02)):
            recs += run_far(dim, until)
        print_table("6. a lone particle far from the others (rubber block on a floor plane)", add(recs),
                    [("lone err (dx)", "error"), ("block dev (dx)", "block_deviation_spacings"),
                     ("lone ‖u‖", "lone_speed"), ("s/step ratio", "step_time_ratio")])

    silent = [r for r in records if r["silent_nan"]]
    unclear = [r for r in records if r["clear_error"] is False]
    print(f"\n{len(records)} runs in {time.perf_counter() - t_start:.0f} s; silent NaN: {len(silent)}; "
          f"DivergenceError without step and ids: {len(unclear)}")
    print("wrote", write_json(args.out, records))
    return records


if __name__ == "__main__":
    main()
