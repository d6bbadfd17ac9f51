"""One simulation over MPI processes: the driver of `Simulation(..., comm=MPI.COMM_WORLD)`
and `mpiexec -n P mlsrk run SCENE` (docs/distributed.md, issue 18).

The C++ core stays MPI-free. Each process runs its own core solver on the particles of
its slab (mlsrk._slabs) plus a **thick halo**: the particles within `halo_passes` kernel
supports of the slab, copied with their whole state before every step. A step's passes
depend on their neighbours one support further each (volume → correction → force →
velocity gradient → velocity filter: docs/distributed.md counts them from
Solver::step), so with that depth the owned particles' step is the single-process one;
the halo rows go stale from the outside in and are dropped after the step. The few
global operations of a step (the momentum projections per connected component, the
Coulomb friction per contact patch, the shifting's U_max) are callbacks of the core's
Partition (cpp/include/mlsrk/time_stepping/partition.hpp), implemented here with allreduces
(mlsrk._components joins the components). The time step is the minimum over the
processes of the core's stable_dt, which is the single-process one exactly.

Between frames every process keeps a full copy of the state (the Simulation's own core
solver, gathered after each advance), so frames, checkpoints and every diagnostic of
Simulation work unchanged, and rank 0 writes the one results file and the checkpoints.
That gather costs one allgather of the whole state per frame: right at 10⁶ particles,
the first thing to replace beyond one machine (docs/distributed.md).

What does not run distributed: the phase field (its spectrum estimate and sub-steps are
global power iterations and neighbour passes per sub-step; refused with a message)."""

from __future__ import annotations

import contextlib
import time

import numpy as np

from . import _core
from ._components import global_components
from ._rows import RowLayout, exchange_rows
from ._slabs import Slabs

__all__ = ["DistributedSolver", "halo_depth", "world"]

#: steps between two rebalancings of the slabs (particle counts follow the flow)
REBALANCE_INTERVAL = 20


def world():
    """MPI.COMM_WORLD when this process was started by mpiexec with more than one process
    and mpi4py imports, else None (a single-process run)."""
    import os
    keys = ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS", "HYDRA_CONTROL_FD",
            "PMI_RANK", "PMIX_RANK", "OMPI_COMM_WORLD_RANK")
    if not any(k in os.environ for k in keys):
        return None
    try:
        from mpi4py import MPI
    except ImportError as e:
        raise RuntimeError("started under mpiexec but mpi4py is missing: pip install "
                           "'mlsrk[mpi]' (mpi4py and an MPI from PyPI)") from e
    comm = MPI.COMM_WORLD
    return comm if comm.Get_size() > 1 else None


def halo_passes(params) -> int:
    """Dependent neighbour passes of one step (docs/distributed.md): the volume (number
    density, 1 support), the correction and pair table (reads the neighbours' volumes: 2),
    the force (reads the neighbours' pair-table rows: 3), the velocity gradient and u^h
    (reads the updated velocities: 4), and the velocity filter (reads the neighbours' L:
    5) when it is on. Shifting (∇C from the volumes, L) and the advection stay within."""
    return 5 if params.filter > 0.0 else 4


def halo_depth(params, granular: bool = False) -> float:
    """Thickness of the halo (m): halo_passes kernel supports 2a, a = kernel_scale Δx, plus
    the neighbour skin's margin (halo_margin), plus, for a scene with grain contacts
    (`granular`: a sand material and grain_contact > 0), the contact reach 0.8 Δx: their
    dashpot reads the touching neighbours' filtered velocities (grain_contact.hpp)."""
    grains = _core.GRAIN_CONTACT_REACH * params.spacing if granular and params.grain_contact > 0.0 else 0.0
    return (halo_passes(params) * 2.0 * params.kernel_scale * params.spacing + halo_margin(params)
            + grains)


def halo_margin(params) -> float:
    """The halo's margin for the steps it is kept (m): the neighbour lists' skin 2a · skin.
    The halo rows stay the same, their state renewed from their owners, until a particle
    has moved half of it since the halo was built; then the particles migrate and the halo
    is rebuilt. Every particle within the passes' depth of an owned one is then still
    among the rows (each of the two moved less than half the margin), and the rows stay
    put between builds, so the core reuses its neighbour lists as on one process."""
    return 2.0 * params.kernel_scale * params.spacing * params.neighbor_skin


class DistributedSolver:
    """Stands in for a Simulation's core solver when it runs over `comm`: the scene is
    built into the full core solver on every process (forwarded to, as for one process),
    and advance()/step() run the distributed steps, gathering the state back after."""

    def __init__(self, solver, comm, make_solver, params, lo, hi, periodic):
        self._global = solver
        self._comm = comm
        self._make_solver = make_solver
        self._params = params
        self._lo, self._hi, self._periodic = list(lo), list(hi), list(periodic)
        self._materials: list = []
        self._colliders = 0
        self._walls = None
        self._phase_enabled = False
        self._local = None
        self._layout = None
        self._n_own = 0
        self._pressure = None
        self._last_dt = float(solver.last_dt)
        self._timings: dict = {}
        self._slabs = None
        self._halo_rows = 0
        self._stepped = False
        self._fingerprint = None
        self._built_x = None  # owned positions when the halo was built (None: build it)
        self._halo_sent: list = []
        self._balanced_at = self._reordered_at = None
        self.stats = {"steps": 0, "halo_builds": 0, "halo_rows": 0, "owned_rows": 0, "halo_bytes": 0,
                      "refresh_bytes": 0, "migrated_rows": 0, "exchange_seconds": 0.0,
                      "step_seconds": 0.0, "cpu_seconds": 0.0, "mpi_cpu_seconds": 0.0,
                      "components_seconds": 0.0, "reduce_seconds": 0.0}

    # ---- scene building: recorded for the per-process solver, forwarded -------------
    def __getattr__(self, name):
        return getattr(self._global, name)

    @property
    def comm(self):
        return self._comm

    def add_material(self, m):
        self._materials.append(m)
        return self._global.add_material(m)

    def _granular(self) -> bool:
        """Whether a material of the scene has grain contacts (halo_depth)."""
        return any(m.granular for m in self._materials)

    def add_collider(self, c):
        self._colliders += 1
        return self._global.add_collider(c)

    def set_walls(self, enabled, contact, friction):
        self._walls = (enabled, contact, friction)
        return self._global.set_walls(enabled, contact, friction)

    def set_phase_field(self, p):
        self._phase_enabled = bool(p.enabled)
        return self._global.set_phase_field(p)

    def set_time(self, t):
        self._pressure = None  # a restored state: the gathered pressure is stale
        self._fingerprint = None
        return self._global.set_time(t)

    def set_steps(self, s):
        self._fingerprint = None
        return self._global.set_steps(s)

    def set_collider(self, k, c):
        self._fingerprint = None
        return self._global.set_collider(k, c)

    def _state_fingerprint(self):
        """A checksum of the full state (every field's words summed with wraparound), to
        tell whether anything changed it since the last gather."""
        g = self._global
        words = []
        for name in self._layout.names:
            b = np.ascontiguousarray(getattr(g, name)).view(np.uint8).reshape(-1)
            words.append(int(b.view(np.uint64).sum()) if b.size % 8 == 0 else int(b.sum(dtype=np.uint64)))
        return (float(g.time), int(g.steps), int(g.size), tuple(words))

    @property
    def pressure(self):
        return self._global.pressure if self._pressure is None else self._pressure

    @property
    def last_dt(self):
        return self._last_dt

    @property
    def step_bound(self):
        return self._global.step_bound

    @step_bound.setter
    def step_bound(self, b):  # a checkpoint's (Simulation.restore_state)
        self._global.step_bound = b
        if self._local is not None:
            self._local.step_bound = b

    @property
    def implicit_stats(self):
        """The implicit solves of the distributed steps (every piece takes the same
        iterations: the solvers' sums are global)."""
        return (self._local if self._local is not None else self._global).implicit_stats

    @property
    def timings(self):
        t = dict(self._global.timings)
        for k, v in self._timings.items():
            t[k] = t.get(k, 0.0) + v
        return t

    def reset_timings(self):
        self.stats = {k: type(v)() for k, v in self.stats.items()}
        self._timings = {}
        self._global.reset_timings()
        if self._local is not None:
            self._local.reset_timings()

    # ---- the distributed run ---------------------------------------------------------
    def _make_local(self):
        s = self._make_solver()
        for m in self._materials:
            s.add_material(m)
        for k in range(self._colliders):
            s.add_collider(self._global.collider(k))
        if self._walls is not None:
            s.set_walls(*self._walls)
        return s

    def _balance(self, x):
        """Recuts the slabs by particle count, along the axis with the smallest halo."""
        current = self._slabs.axis if self._slabs is not None else None
        self._slabs = Slabs.best(self._comm, x, self._lo, self._hi, self._periodic,
                                 halo_depth(self._params, self._granular()), current)

    def _scatter(self):
        """Loads this process's particles of the full state (every process holds it) into
        its core solver: rows [0, n_own) are the owned particles from here on."""
        if self._phase_enabled:
            raise NotImplementedError("the phase field does not run over MPI processes (its "
                                      "spectrum estimate and sub-steps are global); run it on "
                                      "one process")
        if self._local is None:
            self._local = self._make_local()
            self._layout = RowLayout(self._global)
        elif self._fingerprint is not None and self._fingerprint == self._state_fingerprint():
            # Nothing changed the state since the last gather: the processes go on with
            # their rows and slabs (as within one advance() call).
            return
        g = self._global
        x = np.asarray(g.positions)
        self._slabs = None
        self._balance(x)
        mine = np.flatnonzero(self._slabs.owner(x) == self._comm.Get_rank())
        mine = mine[self._cell_order(x[mine])]
        self._layout.write(self._local, self._layout.take_from(g, mine))
        self._n_own = len(mine)
        self._built_x = None  # new rows: migrate and build the halo at the next step
        self._balanced_at = int(g.steps)
        self._stepped = False  # the local solver's pressure rows are not the owned rows
        loc = self._local
        loc.set_time(g.time)
        loc.set_steps(g.steps)
        loc.step_bound = g.step_bound  # implicit steps grow from it (Solver::stable_dt)
        for k in range(self._colliders):
            loc.set_collider(k, g.collider(k))

    def _cell_order(self, x):
        """Rows in cell order (memory locality; the core does not reorder a piece)."""
        if len(x) == 0:
            return np.arange(0)
        cell = 2.0 * self._params.kernel_scale * self._params.spacing
        key = np.floor((x - x.min(axis=0)) / cell).astype(np.int64)
        return np.lexsort(tuple(key[:, k] for k in range(key.shape[1])))

    def _migrate(self):
        """Drops the halo, sends the particles that left the slab to its owner and appends
        those that arrived; the slabs are recut by particle count when REBALANCE_INTERVAL
        steps have passed since the last cut, the owned rows put in cell order when
        reorder_interval steps have passed since the last reorder."""
        lay, comm, rank, loc = self._layout, self._comm, self._comm.Get_rank(), self._local
        steps = int(loc.steps)
        x = np.asarray(loc.positions[:self._n_own])
        if self._balanced_at is None or steps - self._balanced_at >= REBALANCE_INTERVAL:
            self._balance(x)
            self._balanced_at = steps
        dest = self._slabs.owner(x)
        blocks = [lay.pack_from(loc, np.flatnonzero(dest == r)) if r != rank else
                  np.empty((0, lay.width)) for r in range(comm.Get_size())]
        with self._in_mpi():
            arrived = exchange_rows(comm, blocks)
        self.stats["migrated_rows"] += len(arrived)
        keep = np.flatnonzero(dest == rank)
        reorder = self._params.reorder_interval
        if reorder > 0 and (self._reordered_at is None or steps - self._reordered_at >= reorder):
            keep = keep[self._cell_order(x[keep])]
            self._reordered_at = steps
        else:
            keep = _fill_holes(keep, len(x))
        loc.select_particles(keep)
        lay.append(loc, arrived)
        self._n_own = len(keep) + len(arrived)

    def _build_halo(self):
        """Copies to every process the particles within the halo depth of its slab (rows
        [n_own, ...) of its core solver) and sets the partition callbacks."""
        from mpi4py import MPI
        lay, comm, rank, loc = self._layout, self._comm, self._comm.Get_rank(), self._local
        depth = halo_depth(self._params, self._granular())
        n_own = self._n_own
        x = np.asarray(loc.positions[:n_own])
        rows = [np.flatnonzero(self._slabs.halo_mask(x, r, depth)) if r != rank else
                np.empty(0, np.int64) for r in range(comm.Get_size())]
        exported = np.unique(np.concatenate(rows)).astype(np.int64)
        blocks = [lay.pack_from(loc, r) for r in rows]
        with self._in_mpi():
            halo = exchange_rows(comm, blocks)
        self.stats["halo_bytes"] += halo.nbytes
        n_halo = len(halo)
        lay.append(loc, halo)
        ids = np.array(loc.ids, dtype=np.int64)
        shared = np.concatenate([exported, np.arange(n_own, n_own + n_halo)]).astype(np.int64)

        # Wall seconds inside the core's callbacks (the waits for the slowest process included)
        def reduce_sum(a):
            t = time.perf_counter()
            with self._in_mpi():
                comm.Allreduce(MPI.IN_PLACE, a, op=MPI.SUM)
            self.stats["reduce_seconds"] += time.perf_counter() - t

        def reduce_max(a):
            t = time.perf_counter()
            with self._in_mpi():
                comm.Allreduce(MPI.IN_PLACE, a, op=MPI.MAX)
            self.stats["reduce_seconds"] += time.perf_counter() - t

        def components(labels, count):
            t = time.perf_counter()
            with self._in_mpi():
                out = global_components(comm, labels, count, ids, shared, sent)
            self.stats["components_seconds"] += time.perf_counter() - t
            return out

        sent = [np.asarray(r, dtype=np.int64) for r in rows]

        def refresh(a):
            # The implicit solve's iterates (implicit_step.hpp): the halo rows take their
            # owners' current values, sent in the order the halo was built.
            with self._in_mpi():
                got = exchange_rows(comm, [a[r] for r in sent])
            a[n_own:n_own + n_halo] = got
            self.stats["refresh_bytes"] += got.nbytes

        self._local.set_partition(n_own, reduce_sum, reduce_max, components, refresh)
        self._halo_rows = n_halo
        self._halo_sent = sent
        self._built_x = np.array(loc.positions[:n_own])  # (x may point at the storage before the append)
        self.stats["halo_builds"] += 1
        self.stats["halo_rows"] += n_halo
        self.stats["owned_rows"] += n_own

    def _halo_kept(self) -> bool:
        """Whether the halo rows can stay (halo_margin): no particle of any process has
        moved half the margin since the halo was built (minimum image on periodic axes)."""
        from mpi4py import MPI
        if self._built_x is None:
            return False
        d = np.asarray(self._local.positions[:self._n_own]) - self._built_x
        for k, periodic in enumerate(self._periodic):
            if periodic:
                length = self._hi[k] - self._lo[k]
                d[:, k] -= length * np.round(d[:, k] / length)
        moved = float(np.sqrt(np.max(np.einsum("ij,ij->i", d, d), initial=0.0)))
        with self._in_mpi():
            moved = self._comm.allreduce(moved, op=MPI.MAX)
        return moved < 0.5 * halo_margin(self._params)

    def _refresh_halo(self):
        """The kept halo rows take their owners' current state (the same rows, in place:
        the core's neighbour lists stay valid)."""
        lay, loc = self._layout, self._local
        blocks = [lay.pack_from(loc, r) for r in self._halo_sent]
        with self._in_mpi():
            halo = exchange_rows(self._comm, blocks)
        lay.write_rows(loc, self._n_own, halo)
        self.stats["halo_bytes"] += halo.nbytes
        self.stats["halo_rows"] += len(halo)
        self.stats["owned_rows"] += self._n_own

    def _collective(self, fn):
        """Runs fn() on every process; a DivergenceError on any stops all of them with the
        messages of every process that raised (naming global particle ids)."""
        err = None
        try:
            out = fn()
        except _core.DivergenceError as e:
            err, out = str(e), None
        with self._in_mpi():
            errors = [e for e in self._comm.allgather(err) if e]
        if errors:
            raise _core.DivergenceError(errors[0] if len(set(errors)) == 1 else
                                        " | ".join(f"process {r}: {e}" for r, e in
                                                   enumerate(self._comm.allgather(err)) if e))
        return out

    def _stable_dt(self) -> float:
        """The single-process stable_dt: the halo rows are exact at the step's start, so the
        minimum over processes of min(owned + halo) is the global minimum."""
        from mpi4py import MPI
        dt = float(self._local.stable_dt())
        with self._in_mpi():
            return self._comm.allreduce(dt, op=MPI.MIN)

    def _check_dt(self, dt):
        """The core's runaway check for the global Δt. It depends on Δt and the materials
        only, so every process decides alike without a message; when it fails, the error
        names the particles of the process holding the fastest one."""
        try:
            self._local.check_time_step(dt)
            return
        except _core.DivergenceError as e:
            err = str(e)
        u = np.asarray(self._local.velocities[:self._n_own])
        fastest = float(np.max(np.linalg.norm(u, axis=1), initial=0.0))
        with self._in_mpi():
            got = self._comm.allgather((fastest, err))
        raise _core.DivergenceError(max(got)[1])

    @contextlib.contextmanager
    def _in_mpi(self):
        """Counts the CPU time spent in MPI calls (MPICH polls while it waits for the other
        processes): the benchmark's work per process is the step's CPU time less this."""
        c0 = time.process_time()
        try:
            yield
        finally:
            self.stats["mpi_cpu_seconds"] += time.process_time() - c0

    def _one_step(self, dt: float | None, until: float | None = None) -> float:
        import time as _t
        c0 = time.process_time()
        t0 = _t.perf_counter()
        if self._halo_kept():
            self._refresh_halo()
        else:
            self._migrate()
            self._build_halo()
        t1 = _t.perf_counter()
        bound = None
        if dt is None:
            dt = bound = self._stable_dt()
            self._check_dt(dt)
            now = float(self._local.time)
            if until is not None and now + dt * (1.0 + 1e-9) >= until:
                dt = until - now
        # As Solver::advance: the bound the step was under, not the landed Δt (the implicit
        # step grows from it, the blending's share follows it).
        taken = self._collective(lambda: self._local.step(dt, bound if bound is not None else 0.0))
        t2 = _t.perf_counter()
        self.stats["exchange_seconds"] += t1 - t0
        self.stats["step_seconds"] += t2 - t1
        self.stats["cpu_seconds"] += time.process_time() - c0
        self.stats["steps"] += 1
        self._stepped = True
        self._last_dt = float(taken)
        return float(taken)

    def _gather(self):
        """The full state on every process, in id order (frames, checkpoints, diagnostics
        read it as on one process), and the pressure of the last step."""
        from mpi4py import MPI
        lay, comm = self._layout, self._comm
        n_own = self._n_own
        if self._stepped:
            p = np.array(self._local.pressure[:n_own])
        else:
            p = np.full(n_own, np.nan)
        rows = np.concatenate([lay.pack_from(self._local, np.arange(n_own)), p[:, None]], axis=1)
        width = rows.shape[1]
        counts = np.array(comm.allgather(rows.size), dtype=np.int64)
        out = np.empty((int(counts.sum()) // width, width))
        displ = np.concatenate([[0], np.cumsum(counts)[:-1]])
        comm.Allgatherv(np.ascontiguousarray(rows), [out, (counts, displ), MPI.DOUBLE])
        ids = out[:, lay.slices["ids"].start]
        order = np.argsort(ids, kind="stable")
        out = out[order]
        g, loc = self._global, self._local
        lay.write_packed(g, out[:, :-1])
        g.set_time(loc.time)
        g.set_steps(loc.steps)
        g.step_bound = loc.step_bound
        for k in range(self._colliders):
            g.set_collider(k, loc.collider(k))
        if self._stepped:
            self._pressure = np.ascontiguousarray(out[:, -1])
        self._fingerprint = self._state_fingerprint()
        for k, v in dict(loc.timings).items():
            self._timings[k] = self._timings.get(k, 0.0) + v
        loc.reset_timings()

    def step(self, dt: float = 0.0) -> float:
        self._scatter()
        taken = self._one_step(dt if dt > 0.0 else None)
        self._gather()
        return taken

    def advance(self, until: float) -> int:
        """Adaptive steps until `until`, as Solver::advance (the last step lands on it)."""
        self._scatter()
        taken = 0
        while self._local.time < until * (1.0 - 1e-12) - 1e-15:
            self._one_step(None, until)
            taken += 1
        if self._local.time < until:
            self._local.set_time(until)
        self._gather()
        return taken


def _fill_holes(keep: np.ndarray, n: int) -> np.ndarray:
    """The kept rows (sorted, of n) as a row selection that moves only the kept rows from
    the tail into the holes the departed ones leave (rows[k] ≥ k: the core selects in place
    and copies only those rows; the order changes only there)."""
    m = len(keep)
    if m == n:
        return keep
    rows = np.arange(m)
    kept = np.zeros(n, dtype=bool)
    kept[keep] = True
    holes = np.flatnonzero(~kept[:m])          # departed rows among the first m
    tail = np.flatnonzero(kept[m:]) + m        # kept rows past the first m
    rows[holes] = tail                         # as many as holes
    return rows
