"""mlsrk.Simulation: scene setup, stepping and state access. Python holds the scene
description; the C++ solver holds the state and runs every loop over particles."""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from . import _core, _overburden, _validate, colliders as _colliders, shapes as _shapes
from . import fields as _fields, materials as _materials, parameters as _parameters
from .parameters import SOLVER_PARAMETERS
from .materials import MODEL_CLASSES, Mixture
from .phase_field import PhaseField

_MATERIAL_TYPES = (*MODEL_CLASSES, Mixture)
#: sim.add(..., formulation=...): shape functions on the current positions ("updated") or
#: on the reference positions ("lagrangian", total_lagrangian.hpp).
FORMULATIONS = ("updated", "lagrangian")

#: advance()/run() refuse to start when reaching `until` would take more time steps than
#: this at the current stable step (a time step collapsed by a mistyped parameter).
MAX_STEPS = 10**8
#: ... or more frames than this (fps far above what anyone can watch or store).
MAX_FRAMES = 10**6
#: ... or a phase field needing more right-hand-side evaluations per time step.
MAX_PHASE_EVALUATIONS = 10**5
# Memory model of _bytes_per_particle (bytes): state at add; total without neighbours, with
# the in-memory copy a checkpoint makes (about the state again); per unit of (4 kernel_scale)^d.
# Fitted to the peak RSS per particle (1532 / 1605 B in 2D and 4201 / 4737 B in 3D at 10⁶ /
# 10⁵ particles, kernel_scale 0.99, benchmarks/out/speed_ratio_session_end.json; 5280 B of
# VmHWM for a 50³ block walled on every side, whose wall images add rows) and to the pair table's share
# (the float32 experiment, benchmarks/RESULTS.md "Memory: where the limit is"): ~0.55
# (4 ks)^d entries per particle at ~60 B each. It overestimates large 3D runs by ~25 %.
_STATE_BYTES = {2: 330, 3: 490}
_BASE_BYTES = {2: 1150 + 330, 3: 3300 + 490}
_NEIGHBOR_BYTES = 35


@dataclass
class ParticleGroup:
    """Particles added by one call of Simulation.add: their ids and material index."""

    ids: np.ndarray
    material_index: int
    name: str = ""
    shape: object = None


@dataclass(frozen=True)
class FrameEvent:
    """What Simulation.run tells its on_frame callback after each frame."""

    index: int | None    # k of t = k/fps; None for `until` off the frame grid
    time: float          # s
    frames_written: int  # frames the output holds (0 without output)
    last: bool


@dataclass
class RunSummary:
    steps: int
    frames: int
    wall_seconds: float
    simulated_seconds: float
    timings: dict = field(default_factory=dict)
    output: str | None = None
    # time_integration="implicit": solves and CG iterations of this run, the largest final
    # relative residual so far (Simulation.implicit_stats); empty for explicit runs.
    implicit: dict = field(default_factory=dict)

    def __str__(self) -> str:
        total = sum(self.timings.values()) or 1.0
        passes = ", ".join(f"{k} {v:.2f} s ({100 * v / total:.0f}%)"
                           for k, v in self.timings.items() if v > 0)
        rate = self.steps / self.wall_seconds if self.wall_seconds > 0 else float("nan")
        out = f" -> {self.output}" if self.output else ""
        # frames: those this run computed (a results file also holds the start frame)
        text = (f"{self.steps} steps, {self.frames} frames computed, {self.simulated_seconds:.4g} s simulated "
                f"in {self.wall_seconds:.2f} s wall ({rate:.0f} steps/s){out}\n  passes: {passes}")
        if self.implicit.get("solves"):
            imp = self.implicit
            text += (f"\n  implicit: {imp['solves']} solves, {imp['total_iterations']} CG iterations "
                     f"({imp['total_iterations'] / imp['solves']:.1f} per step), largest residual "
                     f"{imp['max_residual']:.2g}")
        return text


class Simulation:
    """A particle simulation in 2D or 3D.

    dim: 2 or 3. spacing: particle spacing Δx (m, > 0), used for sampling shapes, the
    kernel scale and the time step. domain: ((lo...), (hi...)) box (m); its walls are
    colliders unless walls=None; without a domain the space is unbounded.
    periodic: d booleans, periodic axes of the domain (no walls there).
    gravity: d numbers (m/s²); default −9.81 along the last axis (y in 2D, z in 3D).
    walls: "separate", "slip", "sticky" or None. wall_friction: Coulomb μ ≥ 0.
    threads: OpenMP threads (default: all cores).
    phase_field: an mlsrk.PhaseField to evolve the concentrations by Cahn–Hilliard (None:
    concentrations stay as prescribed); see also set_phase_field.
    comm: an mpi4py communicator (e.g. MPI.COMM_WORLD) to split the run over its
    processes (mlsrk.distributed, docs/distributed.md): every process builds the same
    scene, each steps the particles of its slab plus a halo, and between advance() calls
    every process holds the full state; rank 0 alone writes results and checkpoints.
    None or a one-process communicator: an ordinary run.

    The solver parameters (keyword arguments, from the core's table, mlsrk.parameters):
    """

    def __init__(self, dim: int = 2, spacing: float = SOLVER_PARAMETERS["spacing"]["default"],
                 domain=None, *, periodic=None, gravity=None, walls: str | None = "separate",
                 wall_friction: float = 0.0, threads: int | None = None,
                 phase_field: PhaseField | None = None, comm=None, **solver):
        if isinstance(dim, (bool, np.bool_)) or dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {dim!r}")
        dim = int(dim)
        self.dim = dim
        unknown = [k for k in solver if k not in SOLVER_PARAMETERS or k == "spacing"]
        if unknown:
            # (its signature lists the solver parameters too: _signature at the end of this file)
            raise _validate.unknown_keyword("Simulation", unknown[0],
                                            _validate.keyword_names(Simulation.__init__))
        p = _parameters.solver_params({"spacing": spacing, **solver})
        self.spacing = p.spacing
        self.fluid_pressure = p.fluid_pressure
        self.params = p

        if periodic is None:
            per = [False] * dim
        else:
            if isinstance(periodic, (str, bytes)) or not hasattr(periodic, "__len__") \
                    or len(periodic) != dim:
                raise ValueError(f"periodic must be {dim} booleans (one per axis), got {periodic!r}")
            per = [_validate.boolean(f"periodic[{k}]", v) for k, v in enumerate(periodic)]
        if walls is not None:
            _validate.choice("walls", walls, tuple(_colliders.CONTACTS))
        if domain is None:
            if any(per):
                raise ValueError("periodic axes need a domain=((lo...), (hi...))")
            lo, hi = [-1e9] * dim, [1e9] * dim
            walls = None
        else:
            if isinstance(domain, (str, bytes)) or not hasattr(domain, "__len__") or len(domain) != 2:
                raise ValueError(f"domain must be ((lo x {dim}), (hi x {dim})), got {domain!r}")
            lo = _validate.vector("domain lo", domain[0], dim)
            hi = _validate.vector("domain hi", domain[1], dim)
            if not np.all(hi > lo):
                raise ValueError(f"domain must be ((lo x {dim}), (hi x {dim})) with hi > lo, got {domain!r}")
            lo, hi = lo.tolist(), hi.tolist()
            a = p.kernel_scale * self.spacing
            for k in range(dim):
                if per[k] and hi[k] - lo[k] < 6 * a:
                    raise ValueError(f"periodic axis {k}: domain length {hi[k] - lo[k]} must be >= 6a = {6 * a}")
        self.domain = (tuple(lo), tuple(hi)) if domain is not None else None
        self.periodic = tuple(per)
        g = [0.0] * (dim - 1) + [-9.81] if gravity is None else \
            _validate.vector("gravity", gravity, dim).tolist()
        self.gravity = tuple(g)
        if threads is not None:
            _core.set_num_threads(_validate.threads("threads", threads))
        self.threads = _core.get_max_threads()

        cls = _core.Solver2d if dim == 2 else _core.Solver3d
        self._solver = cls(p, lo, hi, per, g)
        self.comm = comm if comm is not None and comm.Get_size() > 1 else None
        if self.comm is not None:
            from .distributed import DistributedSolver
            self._solver = DistributedSolver(self._solver, self.comm, lambda: cls(p, lo, hi, per, g),
                                             p, lo, hi, per)
        if walls is None:
            self._solver.set_walls(False, _core.Contact.Separate, 0.0)
        else:
            self._solver.set_walls(True, _colliders.contact_of(walls, "walls"),
                                   _validate.positive("wall_friction", wall_friction, allow_zero=True))
        self.walls = walls
        self.materials: list = []
        self._material_index: dict = {}
        self._colliders: list = []
        self._collider_names: list = []
        self._groups: list = []
        self._scene_checked = False
        self._warned_dt = False
        self.phase_field: PhaseField | None = None
        if phase_field is not None:
            self.set_phase_field(phase_field)

    # ---- scene -----------------------------------------------------------------------
    def _material(self, material) -> int:
        if not isinstance(material, _MATERIAL_TYPES):
            names = ", ".join(t.__name__ for t in _MATERIAL_TYPES)
            raise ValueError(f"material must be an mlsrk material ({names}), got {material!r}")
        if material not in self._material_index:
            if isinstance(material, Mixture):  # phases first: the mixture refers to them
                params = material.to_core([self._material(m) for m in material.phases])
            else:
                params = material.to_core()
            self._material_index[material] = self._solver.add_material(params)
            self.materials.append(material)
        return self._material_index[material]

    def _concentrations_for(self, material, concentration, x) -> np.ndarray | None:
        if concentration is None:
            return None
        if not isinstance(material, Mixture):
            raise ValueError("concentration is only for Mixture materials, got material "
                             f"{type(material).__name__}")
        k = material.num_phases
        c = concentration(x.copy()) if callable(concentration) else concentration
        c = np.asarray(c, dtype=float)
        if c.ndim == 1:
            c = np.broadcast_to(c, (len(x), c.shape[0]))
        if c.shape[0] != len(x):
            raise ValueError(f"concentration must have {len(x)} rows (one per particle), got {c.shape}")
        return np.ascontiguousarray(_materials.concentration_rows(c, k))

    # ---- checks ----------------------------------------------------------------------
    def _group_name(self, name) -> str:
        return f"body {len(self._groups)}" if name is None else str(name)

    def _bytes_per_particle(self) -> int:
        """Estimated memory of one particle once stepping (state, neighbour rows, the pair
        table, work arrays, ghosts): 1500-1650 B in 2D and 4200-5300 B in 3D at kernel_scale
        0.99 (peak RSS per particle), growing with (4 kernel_scale)^d by 35 B;
        plus the copy of the state a checkpoint makes in memory
        (tests/test_memory_model.py checks it against a run's RSS)."""
        nb = (4.0 * self.params.kernel_scale) ** self.dim
        return int(_BASE_BYTES[self.dim] + _NEIGHBOR_BYTES * nb)

    def _check_memory(self, n_new: int, name: str, *, estimate: bool = False) -> None:
        avail = _validate.available_memory()
        if avail is None:
            return
        bpp = self._bytes_per_particle()
        n_old = int(self._solver.size)
        need = n_new * bpp + n_old * (bpp - _STATE_BYTES[self.dim])
        if need > avail:
            about = "about " if estimate else ""
            raise ValueError(
                f"{name}: {about}{n_new} particles at spacing={self.spacing!r}"
                f"{f' (plus {n_old} already added)' if n_old else ''} need about "
                f"{_validate.gigabytes(need)} of memory (~{bpp} B per particle in {self.dim}D at "
                f"kernel_scale {self.params.kernel_scale:g}), more than the "
                f"{_validate.gigabytes(avail)} available; use a larger spacing (a lower "
                f"--resolution) or a smaller body")

    def _check_memory_for_shape(self, shape, name: str) -> None:
        """Before sampling: the particle count of a Box/Sphere/Cylinder is known from its
        size, so that a mistyped spacing is refused before anything is allocated."""
        fill = {_shapes.Box: 1.0, _shapes.Sphere: np.pi / 4 if self.dim == 2 else np.pi / 6,
                _shapes.Cylinder: np.pi / 4}.get(type(shape))
        if fill is None:
            return
        lo, hi = (np.asarray(b, dtype=float) for b in shape.bounds())
        n = float(np.prod(np.maximum((hi - lo) / self.spacing, 0.0))) * fill
        if n > _shapes.MAX_LATTICE_POINTS:
            raise ValueError(f"{name}: spacing={self.spacing!r} gives about {n:.3g} particles in "
                             f"{shape!r}, more than {_shapes.MAX_LATTICE_POINTS}; use a larger "
                             f"spacing")
        self._check_memory(int(0.9 * n), name, estimate=True)

    def _check_inside_domain(self, x: np.ndarray, name: str) -> None:
        """Particles outside the walls would be projected onto them (a body through a wall
        collapses onto it)."""
        if self.domain is None or self.walls is None:
            return
        lo, hi = np.asarray(self.domain[0]), np.asarray(self.domain[1])
        axes = [k for k in range(self.dim) if not self.periodic[k]]
        if not axes:
            return
        out = np.any((x[:, axes] < lo[axes]) | (x[:, axes] > hi[axes]), axis=1)
        if np.any(out):
            i = int(np.flatnonzero(out)[0])
            raise ValueError(f"{name}: {int(out.sum())} of its {len(x)} particles lie outside the "
                             f"domain lo={list(self.domain[0])}, hi={list(self.domain[1])} "
                             f"(e.g. at {np.round(x[i], 6).tolist()}): the walls would crush them "
                             f"onto the boundary; move the body inside the domain or enlarge it")

    def _check_overlap(self, shape, x: np.ndarray, name: str) -> None:
        """A lattice point more than half a spacing inside an earlier body's shape is a
        particle the overlap holds twice (double density); touching bodies are fine."""
        h = self.spacing
        for g in self._groups:
            if g.shape is None:
                continue
            lo, hi = (np.asarray(b, dtype=float) for b in g.shape.bounds())
            near = np.all((x >= lo - h) & (x <= hi + h), axis=1)
            if not np.any(near):
                continue
            q = x[near]
            try:
                deep = g.shape.signed_distance(q) < -0.5 * h
            except NotImplementedError:  # meshes: an inside test only
                deep = g.shape.contains(q) & np.all(
                    [g.shape.contains(q + o) for o in 0.5 * h * np.vstack([np.eye(self.dim),
                                                                          -np.eye(self.dim)])],
                    axis=0)
            k = int(np.count_nonzero(deep))
            if k:
                raise ValueError(f"{name} ({shape!r}) overlaps {g.name} ({g.shape!r}): {k} of its "
                                 f"{len(x)} particles lie inside {g.name}, where the particles "
                                 f"would be doubled (twice the density); make the shapes disjoint, "
                                 f"e.g. mlsrk.Difference(shape, earlier_shape)")

    def _group_of(self, ids: np.ndarray) -> list:
        firsts = np.array([int(g.ids[0]) for g in self._groups])
        return [self._groups[int(np.searchsorted(firsts, i, side="right") - 1)] for i in ids]

    def _check_state(self) -> None:
        """The arrays behind the NumPy views (sim.positions, ...) are the solver's own
        storage: a NaN position, a rest volume or mass <= 0, a material id out of range or
        duplicated ids written through them would corrupt memory or the results in the C++
        core. Checked before every step, advance and run (what the solver itself evolves
        and checks, F, the current volumes and the concentrations, is left to its own
        divergence checks)."""
        s = self._solver
        n = int(s.size)
        if n == 0:
            return
        ids = s.ids

        def where(rows):
            rows = np.asarray(rows)[:5]
            return f"rows {rows.tolist()} (ids {ids[rows].tolist()})"

        for view, label in ((s.positions, "positions"), (s.velocities, "velocities")):
            # The whole-array test first: the per-row one cost 1.4 ms per view at 1e5
            # particles, every step (4 % of a 2D step; serial, so more of a threaded one).
            if np.isfinite(view).all():
                continue
            ok = np.isfinite(view).all(axis=1)
            if not ok.all():
                bad = np.flatnonzero(~ok)
                raise ValueError(f"sim.{label} must be finite: {bad.size} particle(s) hold "
                                 f"non-finite values, at {where(bad)}, e.g. "
                                 f"{view[bad[0]].tolist()} (written through sim.{label}, or "
                                 f"left by a step that diverged)")
        # V is recomputed from V0 det F every step; V0 and m persist.
        for view, label in ((s.rest_volumes, "rest_volumes"), (s.masses, "masses")):
            ok = np.isfinite(view) & (view > 0.0)
            if not ok.all():
                bad = np.flatnonzero(~ok)
                raise ValueError(f"sim.{label} must be finite and > 0: {bad.size} particle(s) "
                                 f"violate it, at {where(bad)}, e.g. {float(view[bad[0]])!r}")
        mat = s.material
        nmat = len(self.materials)
        ok = (mat >= 0) & (mat < nmat)
        if not ok.all():
            bad = np.flatnonzero(~ok)
            raise ValueError(f"sim.material_ids must be in [0, {nmat - 1}] (the simulation has "
                             f"{nmat} materials): {bad.size} particle(s) hold others, at "
                             f"{where(bad)}, e.g. {int(mat[bad[0]])}")
        out = (ids < 0) | (ids >= n)
        if out.any():
            bad = np.flatnonzero(out)
            raise ValueError(f"sim.ids must hold every id 0..{n - 1} once (a permutation): "
                             f"{bad.size} particle(s) hold ids out of range, at {where(bad)}")
        counts = np.bincount(ids, minlength=n)
        if counts.max() > 1:
            dup = int(np.flatnonzero(counts > 1)[0])
            raise ValueError(f"sim.ids must hold every id 0..{n - 1} once (a permutation): id "
                             f"{dup} appears {int(counts[dup])} times, at "
                             f"{where(np.flatnonzero(ids == dup))}")

    def check_scene(self) -> None:
        """The checks run before the first step, callable earlier: bodies inside solid
        colliders (or outside containers) by more than half a spacing, colliders faster
        than the time step resolves, a time step or a phase field that cannot make
        progress. Raises ValueError naming the body and the collider."""
        self._check_ready()
        self._check_state()
        if not self._scene_checked:
            if self._solver.steps == 0:
                self._check_bodies_in_colliders()
            self._check_phase_field_cost()
            self._scene_checked = True
        self._check_collider_speeds()

    def _check_bodies_in_colliders(self) -> None:
        h = self.spacing
        x = self.positions
        ids = self.ids
        for k, (shape, _c, _f, _v, inside) in enumerate(self._colliders):
            shift = np.asarray(self._solver.collider(k).center) - _colliders.reference_point(shape)
            q = x - shift  # the collider may have moved (a checkpoint at step 0)
            d = _colliders.solid_distance(shape, q, inside=inside)
            deep = d < -0.5 * h
            if np.any(deep):
                bad = np.flatnonzero(deep)
                groups = self._group_of(ids[bad])
                g = groups[0]
                cnt = sum(1 for gg in groups if gg is g)
                where = "outside the container" if inside else "inside the solid"
                raise ValueError(f"{g.name}: {cnt} of its {len(g.ids)} particles lie {where} "
                                 f"{self._collider_names[k]} ({shape!r}) by more than half a "
                                 f"spacing (e.g. at {np.round(x[bad[0]], 6).tolist()}); they would be "
                                 f"thrown out at the first step. Leave the obstacle out of the "
                                 f"body, e.g. mlsrk.Difference(body_shape, collider_shape)")

    def _check_collider_speeds(self) -> None:
        moving = [(k, np.linalg.norm(v)) for k, (_s, _c, _f, v, _i) in enumerate(self._colliders)
                  if v is not None and np.linalg.norm(v) > 0]
        if not moving:
            return
        dt = self._solver.stable_dt()
        h = self.spacing
        for k, speed in moving:
            if speed * dt > 0.5 * h:
                raise ValueError(
                    f"{self._collider_names[k]} moves at {speed:g} m/s, {speed * dt / h:.3g} "
                    f"spacings per time step (dt = {dt:.3g} s): faster than the step can resolve "
                    f"(particles would tunnel through it; at most 0.5 spacing per step). Lower "
                    f"its velocity or set dt_max <= {0.5 * h / speed:.3g} s")

    def _check_phase_field_cost(self) -> None:
        """The explicit phase-field limit estimated from the parameters, Δt_E ≈ safety ·
        min(a⁴/(L κ), a²/(L A)) (within a factor 1.4 of the core's spectral estimate on a
        lattice; the core's own estimate would rebuild the neighbourhoods, which moves the
        state of volume-corrected fluids), against the time step."""
        pf = self.phase_field
        if pf is None:
            return
        a = self.params.kernel_scale * self.spacing
        L = pf.mobility
        euler = pf.safety * min(a ** 4 / (L * pf.kappa), a ** 2 / (L * pf.barrier))
        dt = float(self._solver.stable_dt())
        reach = dt / euler if euler > 0 else math.inf
        if pf.integrator == "euler" or reach <= 0.25:
            evals = reach
        else:  # RKL2: up to 64 stages per super-step of reach (s^2 + s - 2)/4
            evals = 64.0 * math.ceil(reach / 1039.5) if reach > 1039.5 else 64.0
        if not evals <= MAX_PHASE_EVALUATIONS:
            raise ValueError(
                f"the phase field (mobility={pf.mobility!r}, kappa={pf.kappa!r}, barrier="
                f"{pf.barrier!r}, integrator={pf.integrator!r}) needs about {evals:.3g} "
                f"evaluations per time step (its explicit limit is about {euler:.3g} s, the "
                f"step {dt:.3g} s), more than {MAX_PHASE_EVALUATIONS:g}: it would not finish. "
                f"Lower the mobility or kappa"
                + (", or use integrator='rkl2'" if pf.integrator == "euler" else ""))

    def _check_until(self, until, name: str = "until") -> float:
        """`until` is a finite time after the current one that the steps can reach."""
        t0 = self.time
        u = _validate.number(name, until, f"(s) >= the current time {t0:g}")
        if u < t0:
            raise ValueError(f"{name} must be >= the current time {t0!r} s, got {until!r} "
                             f"(the simulation cannot go back in time)")
        if u == t0:
            return u
        dt = float(self._solver.stable_dt())
        steps = (u - t0) / dt if dt > 0.0 else math.inf
        if steps > MAX_STEPS:
            raise ValueError(
                f"{name}={until!r} s is {steps:.3g} time steps of {dt:.3g} s away, more than "
                f"MAX_STEPS={MAX_STEPS:.0e} (it would not finish): {self._fastest_material()}")
        if not (t0 + dt > t0):
            raise ValueError(f"the time step {dt:.3g} s is below the round-off of the current "
                             f"time {t0:g} s: time would not advance ({self._fastest_material()})")
        return u

    def _fastest_material(self) -> str:
        mats = [(m.sound_speed, i, m) for i, m in enumerate(self.materials)
                if hasattr(m, "sound_speed")]
        if not mats:
            return "check spacing and dt_max"
        c, i, m = max(mats, key=lambda t: t[0])
        keys = {k: getattr(m, k) for k in ("density", "bulk_modulus", "youngs_modulus")
                if hasattr(m, k)}
        args = ", ".join(f"{k}={v!r}" for k, v in keys.items())
        return (f"material {i} ({type(m).__name__}({args})) has sound speed {c:.3g} m/s, which "
                f"sets the step cfl*spacing/c; check its density and stiffness")

    @_validate.checked_keywords
    def add(self, shape, material, *, velocity=None, jitter: float = 0.0, seed: int = 0,
            kinematic: bool = False, concentration=None, name: str | None = None,
            formulation: str = "updated") -> ParticleGroup:
        """Fills `shape` (mlsrk.Box, Sphere, Cylinder, ...) with particles on the lattice of
        side `spacing` (jittered by up to jitter·spacing per axis) of `material`, with
        initial `velocity` (d numbers, or a function of positions (n, d) -> (n, d)).
        kinematic=True makes the particles move with their initial velocity forever (a
        clamp when zero, a driver otherwise) while still carrying stress.
        concentration (Mixture materials only): k phase fractions (Σ = 1), one vector for
        all particles or a function of positions (n, d) -> (n, k); default: pure phase 0.
        The initial concentrations set each particle's rest density (F_r = I at start).
        name: how errors refer to this body (default "body K", K counted from 0).
        formulation: "updated" (the default: shape functions and neighbours on the current
        positions, every material) or "lagrangian" (total-Lagrangian: shape functions,
        neighbours and forces from the positions at which the particles were added, F from
        the current positions, f_i = −Σ_j V0_j P_j ∇_X N_i(X_j) with P the first Piola
        stress; docs/design.md §12). A body stretched far beyond its kernel support keeps
        every neighbour it started with: a strip pulled to 3× stays whole with the analytic
        stress, where "updated" tears it apart by 1.2× (benchmarks/RESULTS.md). Zero-energy
        modes are held by the solver parameter `hourglass` (default 10). Allowed only for
        mlsrk.NeoHookean (not mixtures, not plastic or fluid materials: those need their
        neighbours to change), with time_integration="explicit" and in one process; the
        particles of one material added with it form one reference body (clamps of that
        material added with it bond to it); no topology change (it cannot tear or merge),
        and its stress acts only within that body: other bodies and walls reach it through
        their own stress and the contact conditions, so two Lagrangian bodies pass through
        each other.

        Refused: a shape reaching through a wall of the domain (particles outside it), a
        shape overlapping an earlier body by more than half a spacing (the overlap would
        hold particles twice: use mlsrk.Difference), and more particles than the
        machine's memory holds (checked before sampling)."""
        if not isinstance(shape, _shapes.Shape):
            raise ValueError(f"shape must be an mlsrk shape (Box, Sphere, Cylinder, Union, "
                             f"Intersection, Difference, Mesh), got {shape!r}")
        if getattr(shape, "dim", self.dim) != self.dim:
            raise ValueError(f"shape is {shape.dim}D but the simulation is {self.dim}D")
        name = self._group_name(name)
        self._check_memory_for_shape(shape, name)
        x, V = _shapes.sample(shape, self.spacing, jitter=jitter, seed=seed)
        if len(x) == 0:
            raise ValueError(f"shape {shape!r} holds no lattice point at spacing {self.spacing}")
        self._check_overlap(shape, x, name)
        return self.add_particles(x, V, material, velocity=velocity, kinematic=kinematic,
                                  concentration=concentration, name=name, _shape=shape,
                                  formulation=formulation)

    @_validate.checked_keywords
    def add_particles(self, positions, volumes, material, *, velocity=None,
                      kinematic: bool = False, concentration=None,
                      name: str | None = None, _shape=None,
                      formulation: str = "updated") -> ParticleGroup:
        """Adds particles at given positions (n, d) with volumes (n,) or one number (m^d);
        concentration and formulation as in add()."""
        if self._solver.steps > 0:
            raise ValueError("particles can only be added before the first step")
        name = self._group_name(name)
        x = _validate.points("positions", positions, self.dim)
        V = _validate.volumes("volumes", volumes, len(x))
        if len(x) == 0:
            raise ValueError(f"{name}: positions must hold at least one particle, got shape {x.shape}")
        if velocity is None:
            u = np.zeros_like(x)
        elif callable(velocity):
            u = np.asarray(velocity(x.copy()), dtype=float)
            if u.shape != x.shape or not np.all(np.isfinite(u)):
                raise ValueError(f"velocity (a function) must return finite values of shape "
                                 f"{x.shape}, got shape {u.shape}")
        else:
            try:
                arr = None if isinstance(velocity, (str, bytes)) else np.asarray(velocity, dtype=float)
            except (TypeError, ValueError):
                arr = None
            if arr is not None and arr.ndim == 2:  # one velocity per particle
                u = np.asarray(arr, dtype=float)
                if u.shape != x.shape or not np.all(np.isfinite(u)):
                    raise ValueError(f"velocity must be {self.dim} finite numbers or an array of "
                                     f"shape {x.shape} (one row per particle), got an array of "
                                     f"shape {u.shape}")
                u = u.copy()
            else:
                u = np.broadcast_to(_validate.vector("velocity", velocity, self.dim), x.shape).copy()
        kinematic = _validate.boolean("kinematic", kinematic)
        lagrangian = self._lagrangian(formulation, material)
        self._check_inside_domain(x, name)
        self._check_memory(len(x), name)
        c = self._concentrations_for(material, concentration, x)
        k = self._material(material)
        first = self._solver.size
        self._solver.add_particles(x, V, np.ascontiguousarray(u), k, bool(kinematic), c, lagrangian)
        group = ParticleGroup(np.arange(first, first + len(x)), k, name, _shape)
        self._groups.append(group)
        self._scene_checked = False
        return group

    def _lagrangian(self, formulation, material) -> bool:
        """Whether `formulation` (validated) asks for the total-Lagrangian formulation, and
        whether this scene allows it (total_lagrangian.hpp)."""
        _validate.choice("formulation", formulation, FORMULATIONS)
        if formulation != "lagrangian":
            return False
        if not isinstance(material, _materials.MODEL_CLASSES) or material.flows:
            elastic = ", ".join(c.__name__ for c in _materials.MODEL_CLASSES if not c.flows)
            raise ValueError(f"formulation='lagrangian' is for elastic solids: material must be "
                             f"a law that keeps its shape ({elastic}), got "
                             f"{type(material).__name__} (use formulation='updated' for it)")
        if self.params.time_integration == "implicit":
            raise ValueError("formulation='lagrangian' needs time_integration='explicit', got "
                             "time_integration='implicit'")
        if self.comm is not None:
            raise ValueError("formulation='lagrangian' runs in one process: Simulation(comm=...) "
                             f"has {self.comm.Get_size()}")
        return True

    def set_hydrostatic(self, group=None) -> None:
        """Starts fluid particles (of `group`, a list of groups, or all) in hydrostatic
        equilibrium under gravity: p = p_s + ρ|g|(h_top − h) with h the height against
        gravity, h_top half a spacing above the group's highest particle, and p_s the
        weight per area of the fluid lying on it (layered fluids: oil on water; any fluid
        group counts, contiguous in its column, the median over the group's columns;
        _overburden.py). J follows from the equation of state (with
        fluid_pressure="number_density" the group is compressed along gravity instead, and
        a layer moves down with the compressed one under it; the core's hydrostatic.hpp).
        Saves the acoustic transient of a column released from p = 0. Call it once every
        layer is added."""
        if not np.any(np.asarray(self.gravity)):
            return
        if group is None:
            groups = list(self._groups)
        elif isinstance(group, ParticleGroup):
            groups = [group]
        else:
            groups = list(group)
        for g in groups:
            if not isinstance(g, ParticleGroup):
                raise TypeError(f"set_hydrostatic: group must be a ParticleGroup (from sim.add), "
                                f"a list of them, or None, got a list holding {type(g).__name__}")
            if not any(g is h for h in self._groups):
                raise ValueError(f"set_hydrostatic: group {g.name!r} belongs to another Simulation")

        def fluid(g):
            m = self.materials[g.material_index]
            return isinstance(m, MODEL_CLASSES) and m.fluid

        fluid_groups = [g for g in self._groups if fluid(g)]
        targets = [g for g in groups if fluid(g)]
        if not targets:
            return
        s = self._solver
        where = np.empty(self.num_particles, dtype=np.int64)
        where[self.ids] = np.arange(self.num_particles)
        rows_of = {id(g): where[g.ids] for g in fluid_groups}
        cols = _overburden.Columns(s.positions, self.gravity, self.spacing)
        density = np.array([m.density if isinstance(m, MODEL_CLASSES) and m.fluid else 0.0
                            for m in self.materials])
        weight = density[s.material] * float(np.linalg.norm(self.gravity)) * s.rest_volumes / self.spacing ** (self.dim - 1)
        up = -np.asarray(self.gravity, dtype=float) / np.linalg.norm(self.gravity)
        moved = np.zeros(self.num_particles)  # along up, per row: the compression of the groups done
        done = np.zeros(0, dtype=np.int64)
        # Bottom first, so that a layer follows the compression of the one beneath it.
        for g in sorted(targets, key=lambda g: cols.height[rows_of[id(g)]].min()):
            rows = rows_of[id(g)]
            others = np.concatenate([rows_of[id(o)] for o in fluid_groups if o is not g] or
                                    [np.zeros(0, dtype=np.int64)])
            p_s = _overburden.surface_pressure(cols, rows, others, weight)
            shift = _overburden.settling(cols, rows, done, moved)
            if shift != 0.0:
                s.positions[rows] += shift * up
            before = s.positions[rows] @ up
            s.set_hydrostatic(rows, g.material_index, list(self.gravity), p_s)
            moved[rows] = s.positions[rows] @ up - before + shift
            done = np.concatenate([done, rows])

    @_validate.checked_keywords
    def add_collider(self, shape, *, contact: str = "slip", friction: float = 0.0, velocity=None,
                     inside: bool = False, name: str | None = None) -> int:
        """Adds an obstacle: mlsrk.Plane, or an mlsrk Box/Sphere/Cylinder (solid inside, or a
        container holding the particles with inside=True). contact: "sticky", "slip" or
        "separate"; friction: Coulomb μ ≥ 0; velocity: prescribed translation (m/s).
        name: how errors refer to it (default "collider K"). Before the first step a body
        lying inside a solid collider (or outside a container) by more than half a spacing
        is refused, and so is a collider moving more than half a spacing per time step."""
        if velocity is not None:
            velocity = tuple(_validate.vector("velocity", velocity, self.dim).tolist())
        inside = _validate.boolean("inside", inside)
        c = _colliders.to_core(shape, self.dim, contact=contact, friction=friction,
                               velocity=velocity, inside=inside)
        self._colliders.append((shape, contact, friction, velocity, inside))
        self._collider_names.append(f"collider {len(self._collider_names)}" if name is None else str(name))
        self._scene_checked = False
        return self._solver.add_collider(c)

    def set_phase_field(self, phase_field: PhaseField | None) -> None:
        """Turns Cahn–Hilliard evolution of the concentrations on (an mlsrk.PhaseField) or
        off (None). Without it no phase-field pass runs (sim.timings["phase_field"] stays 0)."""
        if phase_field is not None and not isinstance(phase_field, PhaseField):
            raise ValueError(f"phase_field must be an mlsrk.PhaseField or None, got {phase_field!r}")
        self.phase_field = phase_field
        self._phase_synced = False

    def _sync_phase_field(self):
        # The phase count is known once the mixtures are in: apply before the first use.
        if getattr(self, "_phase_synced", True):
            return
        pf = self.phase_field
        if pf is None:
            self._solver.set_phase_field(_core.PhaseFieldParams())
        else:
            mixed = max([m.num_phases for m in self.materials if isinstance(m, Mixture)], default=1)
            k = pf.phases if pf.phases is not None else max(2, mixed)
            if k < mixed:
                raise ValueError(f"PhaseField phases={k} is fewer than the {mixed} phases of the "
                                 "scene's Mixture materials")
            kept = self._solver.phase_field_laplacian_radius
            self._solver.set_phase_field(pf.to_core(k))
            self._solver.phase_field_laplacian_radius = kept
        self._phase_synced = True

    def _phase_count(self) -> int:
        if self.phase_field is None:
            return 0
        self._sync_phase_field()
        return self._solver.phase_field_params.phases

    def phase_field_energy(self) -> float:
        """Discrete Cahn–Hilliard free energy E_h of the current state (J, per unit depth in
        2D): Σ_i w_i Σ_k f(c_ik) + κ/2 Σ_j V_j Σ_k |∇c_k(x_j)|² (+ the stabilization term)."""
        self._require_phase_field()
        return self._solver.phase_field_energy()

    def phase_field_totals(self) -> np.ndarray:
        """(k,) Σ_i V0_i c_ik, the amounts of each phase (m^d, rest volume) the phase field
        conserves."""
        self._require_phase_field()
        return np.array(self._solver.phase_field_total()[:self._phase_count()])

    def phase_field_stats(self) -> dict:
        """euler_dt: the explicit stability limit on the current particles (s);
        evaluations: right-hand-side evaluations of the last step (the cost; 1 per Euler
        substep, s per RKL2 stage count); clipped: concentration amount (m^d) moved by the
        bound enforcement so far (given back conservatively); clipped_updates: how many
        particle updates were clipped."""
        self._require_phase_field()
        return {"euler_dt": self._solver.phase_field_dt(),
                "evaluations": int(self._solver.phase_field_evaluations),
                "clipped": float(self._solver.phase_field_clipped),
                "clipped_updates": int(self._solver.phase_field_clipped_count)}

    def _require_phase_field(self):
        if self.phase_field is None:
            raise ValueError("this simulation has no phase field: pass phase_field=mlsrk.PhaseField(...)")
        self._check_ready()

    # ---- stepping --------------------------------------------------------------------
    def _check_ready(self):
        if self._solver.size == 0:
            raise ValueError("the simulation has no particles: call sim.add(...) first")
        self._sync_phase_field()

    def stable_dt(self) -> float:
        return self._solver.stable_dt()

    def step(self, dt: float | None = None) -> float:
        """One time step (adaptive when dt is None). Returns the step taken (s).

        An explicit dt above stable_dt() (the CFL, viscosity and gravity limits) warns
        (MlsrkWarning, once per simulation): the explicit scheme then gains energy, and a
        prescribed dt skips the core's runaway check."""
        self.check_scene()
        if dt is not None:
            dt = _validate.positive("dt", dt)
            if not self.time + dt > self.time:
                raise ValueError(f"dt={dt!r} is below the round-off of the current time "
                                 f"{self.time!r} s: the step would not advance time")
            stable = float(self._solver.stable_dt())
            if dt > stable * (1.0 + 1e-9) and not self._warned_dt:
                self._warned_dt = True
                _validate.warn(f"step(dt={dt!r}) is {dt / stable:.3g} times the stable time step "
                               f"{stable:.3g} s (CFL, viscosity, gravity): the explicit scheme "
                               f"gains energy and blows up, and a prescribed dt skips the "
                               f"runaway check; call step() for adaptive steps")
        return self._solver.step(0.0 if dt is None else dt)

    def advance(self, until: float) -> int:
        """Adaptive steps until time `until` (s), landing on it. Returns steps taken.
        `until` must be finite and not before the current time; a time step too small to
        reach it in MAX_STEPS steps is refused before the first step."""
        self.check_scene()
        until = self._check_until(until)
        return self._solver.advance(until)

    def frame_times(self, until: float, fps: float) -> list:
        """(k, t) of the frames run(until, fps) writes after the current time: frame k at
        t = k/fps exactly (k counted from t = 0, whatever the current time, so that a run
        resumed from a checkpoint makes the same advance() calls as one never stopped),
        then `until` itself (k = None) when it is not on that grid. Checks until and fps
        (at most MAX_FRAMES frames)."""
        fps = _validate.positive("fps", fps)
        until = self._check_until(until)
        t0 = self.time
        if not until > t0:
            raise ValueError(f"until must be after the current time {t0!r} s, got {until!r}")
        first = int(math.floor(t0 * fps + 1e-9)) + 1
        last = int(math.floor(until * fps + 1e-9))
        if last - first + 1 > MAX_FRAMES:
            raise ValueError(f"fps={fps!r} from t = {t0:g} s to until={until!r} s makes "
                             f"{last - first + 1} frames, more than MAX_FRAMES={MAX_FRAMES}; "
                             f"lower fps")
        out = [(k, k / fps) for k in range(first, last + 1)]
        if (last / fps) < until * (1.0 - 1e-12) and (not out or out[-1][1] < until):
            out.append((None, until))
        return out

    @_validate.checked_keywords
    def run(self, until: float, *, fps: float = 30.0, output=None, progress: bool | str = True,
            fields=None, on_frame=None, attributes: dict | None = None) -> RunSummary:
        """Runs to time `until` (s), writing a frame at each time of frame_times(until, fps)
        (k/fps, counted from t = 0) to `output` if given. The one run loop: the command
        line's runner (checkpoints, resume) runs through it.

        output: None, the path of a new HDF5 results file (written with a frame at the
        current time first; its attributes are describe() plus `attributes`), or an open
        mlsrk.output.FrameWriter (e.g. FrameWriter.reopen of a run being resumed: frames
        are appended, a frame at the current time first only if it holds none); run()
        closes it. Frames are flushed as they are written.
        on_frame: called as on_frame(sim, event) after each frame of frame_times, event a
        FrameEvent (grid index k or None, time, frames written so far, last or not), e.g.
        to save checkpoints. progress: show a progress bar (a string labels it).

        Everything is checked before `output` is touched (until after the current time,
        fps, field names, frame and step counts, the output folder); an existing file is
        replaced only once the new one holds its first frame, and a file another process
        is writing is refused (see mlsrk.output.FrameWriter)."""
        from .output import FrameWriter, check_disk_space

        writer = output if isinstance(output, FrameWriter) else None
        try:
            self.check_scene()
            times = self.frame_times(until, fps)
            fields = self._check_fields(fields)
        except BaseException:
            if writer is not None:
                writer.close()  # run() closes the writer it is given, whatever happens
            raise
        t0 = self.time
        if output is not None and writer is None and self.is_root:
            check_disk_space(output, self.frame_bytes(fields) * (len(times) + 1))
            writer = FrameWriter(output, self.dim, attributes={**self.describe(),
                                                               **(attributes or {})})
        bar = None
        steps0, wall0 = self.steps, _time.perf_counter()
        implicit0 = self.implicit_stats
        self._solver.reset_timings()
        try:
            if writer is not None and writer.num_frames == 0:
                try:
                    self._write_frame(writer, fields)
                except BaseException:
                    writer.abort()
                    writer = None
                    raise
            if progress and self.is_root:
                import sys
                from tqdm import tqdm
                # Not a terminal (a log file): an update every 30 s, not a line per frame.
                tty = hasattr(sys.stderr, "isatty") and sys.stderr.isatty()
                bar = tqdm(total=len(times), unit="frame", leave=True, mininterval=0.1 if tty else 30.0,
                           desc=progress if isinstance(progress, str) else "mlsrk",
                           bar_format="{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} "
                                      "frames [{elapsed}<{remaining}{postfix}]")
            for i, (k, t) in enumerate(times):
                self._solver.advance(t)
                failed = None
                try:
                    if writer is not None:
                        self._write_frame(writer, fields)
                    if on_frame is not None:
                        on_frame(self, FrameEvent(k, self.time, 0 if writer is None else
                                                  writer.num_frames, i == len(times) - 1))
                except BaseException as e:
                    failed = e
                if self.comm is not None and self.comm.allreduce(int(failed is not None)):
                    # rank 0 writes: a write that failed there stops every process (the
                    # others would wait for it in the next step)
                    if failed is None:
                        raise RuntimeError("another MPI process stopped writing the run's "
                                           "files (its error is the one to read)")
                if failed is not None:
                    raise failed
                if bar is not None:
                    bar.set_postfix_str(f"t={self.time:.3f}s, {self.steps - steps0} steps", refresh=False)
                    bar.update(1)
        except BaseException:
            if bar is not None:
                bar.close()
            if writer is not None:
                try:
                    writer.close()
                except OSError:
                    pass  # the error that stopped the run is the one to report
            raise
        if bar is not None:
            bar.close()
        path = None
        if writer is not None:
            path = writer.path
            writer.close()
        implicit = {}
        if self.params.time_integration == "implicit":
            now = self.implicit_stats
            implicit = {"solves": now["solves"] - implicit0["solves"],
                        "total_iterations": now["total_iterations"] - implicit0["total_iterations"],
                        "max_residual": now["max_residual"]}
        return RunSummary(self.steps - steps0, len(times), _time.perf_counter() - wall0,
                          self.time - t0, self.timings, path, implicit)

    @property
    def is_root(self) -> bool:
        """True on the process that writes files: rank 0 of `comm`, or the only one."""
        return self.comm is None or self.comm.Get_rank() == 0

    def field_names(self) -> list:
        """Names of the per-particle fields a results file of this simulation can hold
        (the core's field table, mlsrk.fields: plastic_J with a plastic material,
        concentration with a mixture or a phase field)."""
        held = {"always": True, "plastic": self._solver.has_plastic,
                "mixture": self._solver.has_mixture or self.phase_field is not None}
        return [f["frame_name"] for f in _fields.CORE_FIELDS if f["frame_name"] and held[f["when"]]]

    def _check_fields(self, fields):
        if fields is None:
            return None
        if isinstance(fields, str) or not hasattr(fields, "__iter__"):
            raise ValueError(f"fields must be a list of field names, got {fields!r}")
        fields = list(fields)
        known = self.field_names()
        bad = [f for f in fields if f not in known]
        if bad:
            raise ValueError(f"fields: unknown field {bad[0]!r}; this simulation has "
                             f"{', '.join(known)}")
        return fields

    def frame_bytes(self, fields=None) -> int:
        """Estimated bytes of one frame of a results file (points, cells and the fields,
        vectors stored with 3 components), for disk-space checks."""
        fields = self._check_fields(fields)
        comps = {"scalar": 1, "vector": 3, "matrix": 9, "phases": _materials.MAX_PHASES}
        size = {f["frame_name"]: comps[f["shape"]] * np.dtype(f["dtype"]).itemsize / 8
                for f in _fields.CORE_FIELDS if f["frame_name"]}
        names = self.field_names() if fields is None else fields
        per = 8 * (3 + 2 + sum(size.get(n, 1) for n in names))
        return int(per * self.num_particles + 512)

    def frame_fields(self, fields=None) -> dict:
        """Per-particle fields in id order, as written to results files."""
        fields = self._check_fields(fields)
        if self.num_particles and len(self._solver.pressure) != self.num_particles:
            # The core computes σ and p only in a step's stress pass, so before the first
            # step they were zeros (a hydrostatic column showed p = 0 at frame 0): compute
            # them from the initial state (the next step recomputes the same, bit for bit).
            self._check_ready()
            self._solver.compute_forces()
        order = np.argsort(self.ids, kind="stable")
        source = {f["frame_name"]: f["name"] for f in _fields.CORE_FIELDS if f["frame_name"]}
        names = self.field_names() if fields is None else fields
        return {k: np.ascontiguousarray(getattr(self, source[k])[order]) for k in names}

    def _write_frame(self, writer, fields):
        order = np.argsort(self.ids, kind="stable")
        writer.write_frame(self.time, np.ascontiguousarray(self.positions[order]),
                           self.frame_fields(fields))

    def show(self, *, color=None, width: int = 640, **options):
        """A picture of the current state (a PIL image; Jupyter displays it): see
        mlsrk.show. Writes nothing."""
        from .show import show
        return show(self, color=color, width=width, **options)

    def describe(self) -> dict:
        return {
            "dim": self.dim, "spacing": self.spacing, "domain": self.domain,
            "periodic": self.periodic, "gravity": self.gravity,
            **_parameters.describe(self.params),
            "phase_field": None if self.phase_field is None else self.phase_field.describe(),
            "walls": self.walls, "materials": [m.describe() for m in self.materials],
            "colliders": [_colliders.describe(s, contact=c, friction=f, velocity=v, inside=i)
                          for s, c, f, v, i in self._colliders],
            "particles": int(self._solver.size), "mlsrk_version": __import__("mlsrk").__version__,
        }

    # ---- checkpoints -----------------------------------------------------------------
    def state(self) -> dict:
        """A copy of the whole evolving state (what a checkpoint holds; the scene
        description is rebuilt from the scene): time, steps, the phase field's stability
        estimate, the bound of the last step (implicit steps grow from it), every state field of the core's table in storage order (mlsrk.fields;
        the order decides summation order, so keeping it makes a restart bit-identical at
        the same thread count) and the colliders' centres."""
        s = self._solver
        n_col = len(self._colliders)
        return {
            "time": float(s.time), "steps": int(s.steps),
            "phase_field_laplacian_radius": float(s.phase_field_laplacian_radius),
            "step_bound": float(s.step_bound),
            "particles": {name: np.array(getattr(s, name)) for name in _fields.STATE_FIELDS},
            "collider_centers": np.array([np.asarray(s.collider(k).center) for k in range(n_col)],
                                         dtype=np.float64).reshape(n_col, self.dim),
        }

    def set_state(self, state: dict, check=None) -> None:
        """Restores a state() of a simulation built from the same scene. Every array's
        shape and dtype is checked first (ValueError naming it), then check(particles)
        runs if given (checkpoint.load_checkpoint checks the values there): on any error
        nothing changes."""
        s = self._solver
        parts = state["particles"]
        for name in _fields.STATE_FIELDS:
            view = getattr(s, name)
            d = parts.get(name)
            if d is None:
                raise ValueError(f"state: particles/{name} is missing")
            if d.shape != view.shape or d.dtype != view.dtype:
                raise ValueError(f"particles/{name} has shape {d.shape} {d.dtype}, the "
                                 f"simulation {view.shape} {view.dtype}")
        centers = np.asarray(state["collider_centers"])
        if centers.ndim != 2 or len(centers) != len(self._colliders) or \
                (len(centers) and centers.shape[1] != self.dim) or not np.all(np.isfinite(centers)):
            raise ValueError(f"state has {len(centers)} colliders of shape {centers.shape}, the "
                             f"simulation {len(self._colliders)}")
        t, radius = float(state["time"]), float(state["phase_field_laplacian_radius"])
        # A state saved before it existed has none: the implicit steps then start again
        # from the explicit limit.
        bound = float(state.get("step_bound", 0.0))
        if not math.isfinite(t) or not math.isfinite(radius) or not (math.isfinite(bound) and bound >= 0):
            raise ValueError(f"state: time {t!r}, phase_field_laplacian_radius {radius!r}, "
                             f"step_bound {bound!r} (finite, step_bound >= 0)")
        if check is not None:
            check(parts)
        for name in _fields.STATE_FIELDS:
            getattr(s, name)[...] = parts[name]
        for k, c in enumerate(centers):
            col = s.collider(k)
            col.center = c
            s.set_collider(k, col)
        s.set_time(t)
        s.set_steps(int(state["steps"]))
        self._sync_phase_field()
        s.phase_field_laplacian_radius = radius
        s.step_bound = bound
        self._scene_checked = False

    def save_checkpoint(self, path, meta: dict | None = None) -> str:
        """Saves the evolving state (state(): every particle array, time, steps, collider
        positions) to HDF5 `path`; see mlsrk.checkpoint."""
        from .checkpoint import save_checkpoint
        return save_checkpoint(self, path, meta)

    def load_checkpoint(self, path) -> dict:
        """Restores a state saved by save_checkpoint into this simulation, which must be
        built from the same scene; continuing then gives the same bits as never stopping
        (same thread count). Returns the saved meta."""
        from .checkpoint import load_checkpoint
        return load_checkpoint(self, path)

    # ---- state (NumPy views in storage order; see `ids`) ------------------------------
    # positions, velocities, F, ... : one view property per field of the core's table,
    # added after the class (_add_field_views); those below need more than a view.
    @property
    def num_particles(self) -> int:
        return self._solver.size

    @property
    def num_phases(self) -> int:
        """Largest phase count among the scene's Mixture materials and its phase field (1
        without either)."""
        return max([m.num_phases for m in self.materials if isinstance(m, Mixture)] +
                   [self._phase_count()], default=1)

    @property
    def concentrations(self) -> np.ndarray:
        """(n, k) view of the phase concentrations (k = num_phases; particles of a material
        with fewer phases have zeros beyond theirs, unmixed particles (1, 0, ...)).
        Prescribed unless the simulation has a phase_field, which evolves them every step.
        Write through set_concentrations, which checks Σ c = 1."""
        return self._solver.concentrations[:, :self.num_phases]

    def set_concentrations(self, values, material=None) -> None:
        """Prescribes the concentrations of the particles of Mixture materials (all, or of
        `material`): values is a function of positions (m, d) -> (m, k) or an array (m, k)
        in storage order for those particles (k phases of their mixture, rows summing
        to 1). Takes effect at the next step: parameters are re-mixed and the rest density
        change enters F_r."""
        targets = [m for m in self.materials if isinstance(m, Mixture)]
        if material is not None:
            if material not in targets:
                raise ValueError(f"material {material!r} is not a Mixture of this simulation")
            targets = [material]
        if not targets:
            raise ValueError("set_concentrations needs a Mixture material in the simulation")
        ids = self.material_ids
        view = self._solver.concentrations
        for m in targets:
            sel = np.flatnonzero(ids == self._material_index[m])
            c = values(self.positions[sel].copy()) if callable(values) else values
            c = np.asarray(c, dtype=float)
            if c.ndim == 1:
                c = np.broadcast_to(c, (len(sel), c.shape[0]))
            if c.shape[0] != len(sel):
                raise ValueError(f"concentrations must have {len(sel)} rows (particles of the "
                                 f"mixture), got {c.shape}")
            view[sel] = _materials.concentration_rows(c, m.num_phases, name="concentrations")

    @property
    def material_ids(self) -> np.ndarray:
        """(n,) the material index of each particle (the core's `material` view)."""
        return self._solver.material

    @property
    def J(self) -> np.ndarray:
        """(n,) det F, the volume ratio to the rest volume (a copy)."""
        return np.linalg.det(self.F)

    @property
    def pressure(self) -> np.ndarray:
        """(n,) −tr(σ)/d of the last step (Pa); zeros before the first step (set_hydrostatic
        sets the state, the stress pass of the first step computes the pressure)."""
        p = self._solver.pressure
        return p if len(p) == self.num_particles else np.zeros(self.num_particles)

    @property
    def time(self) -> float:
        return self._solver.time

    @property
    def steps(self) -> int:
        return self._solver.steps

    @property
    def last_dt(self) -> float:
        return self._solver.last_dt

    @property
    def timings(self) -> dict:
        """Wall seconds spent in each pass since the last reset (run() resets)."""
        return dict(self._solver.timings)

    def reset_timings(self) -> None:
        self._solver.reset_timings()

    @property
    def implicit_stats(self) -> dict:
        """The implicit step's conjugate gradients (time_integration="implicit"):
        iterations and relative residual of the last step, total_iterations and solves
        since the simulation began, max_residual the largest final residual of any step."""
        return dict(self._solver.implicit_stats)

    def collider_position(self, k: int) -> np.ndarray:
        return np.asarray(self._solver.collider(k).center)

    # ---- diagnostics -----------------------------------------------------------------
    def internal_forces(self) -> np.ndarray:
        """f_i = −Σ_j σ_j ∇N_i(x_j) V_j at the current state (copy, storage order); for the
        particles added with formulation="lagrangian", −Σ_j V0_j P_j ∇_X N_i(X_j) and the
        hourglass control instead (docs/design.md §12)."""
        self._check_ready()
        self._solver.compute_forces()
        return np.array(self._solver.force)

    def kinetic_energy(self) -> float:
        return float(0.5 * np.sum(self.masses * np.sum(self.velocities ** 2, axis=1)))

    def momentum(self) -> np.ndarray:
        return np.sum(self.masses[:, None] * self.velocities, axis=0)

    def angular_momentum(self, origin=None) -> np.ndarray:
        """Σ m x × u about origin (a scalar in 2D)."""
        x = self.positions - (0.0 if origin is None else np.asarray(origin))
        mu = self.masses[:, None] * self.velocities
        if self.dim == 2:
            return np.array(np.sum(x[:, 0] * mu[:, 1] - x[:, 1] * mu[:, 0]))
        return np.sum(np.cross(x, mu), axis=0)

    def elastic_energy(self) -> float:
        """Σ V0 ψ(F_e) with each particle's (mixed) parameters: Neo-Hookean ψ = μ/2 (tr FᵀF −
        d) − μ log J + λ/2 log² J; fluid ψ = K/γ [(J^{1−γ} − 1)/(γ − 1) + J − 1] (the EOS's
        potential); Snow fixed-corotated with hardening, Sand/VonMises μ‖ε‖² + λ/2 tr²ε on
        the Hencky strain of F_e (the core's energy.hpp and material.hpp)."""
        return float(self._solver.elastic_energy())

    def gravitational_energy(self) -> float:
        return float(-np.sum(self.masses * (self.positions @ np.asarray(self.gravity))))


def _add_field_views():
    """A read-only property per state field of the core's table (mlsrk.fields): a NumPy
    view into the solver's storage, in storage order (see `ids`)."""
    dims = {"scalar": "(n,)", "vector": "(n, d)", "matrix": "(n, d, d)", "phases": "(n, k)"}
    for f in _fields.CORE_FIELDS:
        if not f["checkpoint"] or hasattr(Simulation, f["name"]):
            continue
        unit = f" ({f['unit']})" if f["unit"] not in ("", "1") else ""
        doc = f"{dims[f['shape']]} {f['doc']}{unit}; a view in storage order (see ids)."
        setattr(Simulation, f["name"], property(
            lambda self, name=f["name"]: getattr(self._solver, name), doc=doc))


_add_field_views()


def _signature():
    """Simulation's signature with every solver parameter as a keyword argument."""
    import inspect

    sig = inspect.signature(Simulation.__init__)
    params = [q for q in sig.parameters.values() if q.kind != q.VAR_KEYWORD]
    params += [inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=row["default"])
               for name, row in SOLVER_PARAMETERS.items() if name != "spacing"]
    return sig.replace(parameters=params)


Simulation.__init__.__signature__ = _signature()
Simulation.__doc__ += "".join(
    f"\n    {name}: {row['doc']} ({row['unit'] + ', ' if row['unit'] else ''}{row['range']}; "
    f"default {row['default']!r})." for name, row in SOLVER_PARAMETERS.items() if name != "spacing")
