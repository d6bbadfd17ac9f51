"""One simulation over MPI processes (mlsrk.distributed, docs/distributed.md, issue 18):
a run on 2 and 3 processes equals the single-process run to round-off (≤ 1e-12 of the
domain in positions; not bit for bit, because the global sums of a step, per connected
component and per contact patch, add the processes' partial sums in another order), the
command line runs and resumes under mpiexec, and divergence errors name global ids.

Every run is a subprocess (`mpiexec -n P python tests/_mpi_case.py ...`, one thread per
process). Skipped with a message only where mpi4py or mpiexec is missing or cannot start
two processes."""

import ast
import functools
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
CASE = os.path.join(HERE, "_mpi_case.py")
ENV = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONWARNINGS": "ignore"}
TOL = 1e-12


def _mpiexec():
    return shutil.which("mpiexec", path=os.path.dirname(sys.executable) + os.pathsep +
                        os.environ.get("PATH", ""))


@functools.lru_cache(maxsize=None)
def _mpi_problem():
    """None when `mpiexec -n 2` starts two mpi4py processes here, else why not."""
    try:
        import mpi4py  # noqa: F401
    except ImportError:
        return "mpi4py is not installed (pip install 'mlsrk[mpi]')"
    exe = _mpiexec()
    if exe is None:
        return "no mpiexec (pip install 'mlsrk[mpi]' brings MPICH's)"
    code = ("from mpi4py import MPI; c = MPI.COMM_WORLD; n = c.allreduce(1)\n"
            "if c.Get_rank() == 0: print(n)")
    why = None
    for _ in range(3):  # a loaded machine may fail one start: try again before skipping
        try:
            r = subprocess.run([exe, "-n", "2", sys.executable, "-c", code], env=ENV,
                               capture_output=True, text=True, timeout=60)
        except (OSError, subprocess.TimeoutExpired) as e:
            why = f"mpiexec -n 2 does not start: {e}"
            continue
        if r.returncode == 0 and r.stdout.split() == ["2"]:
            return None
        why = f"mpiexec -n 2 does not start two processes: {r.stdout!r} {r.stderr[-500:]!r}"
    return why


@pytest.fixture
def mpi():
    why = _mpi_problem()
    if why:
        pytest.skip(why)
    return _mpiexec()


def _run(args, procs=None, mpiexec=None, cwd=None, check=True):
    cmd = [sys.executable, *args]
    if procs:
        cmd = [mpiexec, "-n", str(procs), *cmd]
    r = subprocess.run(cmd, env=ENV, capture_output=True, text=True, timeout=300, cwd=cwd)
    if check and r.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout[-3000:]}\n"
                             f"{r.stderr[-3000:]}")
    return r


# (scene, resolution, until, overrides): about 200 steps each; the sand also on slip walls
# with Coulomb friction (the friction's per-patch sums are global)
CASES = [
    ("dam_break_2d", 1.0, 0.028, ()),
    ("dam_break_3d", 0.75, 0.075, ()),
    ("sand_column_collapse", 1.0, 0.075, ()),
    ("sand_column_collapse", 1.0, 0.075, ("domain.walls=slip", "domain.wall_friction=0.4")),
]


@functools.lru_cache(maxsize=None)
def _reference(tmp, scene, resolution, until, overrides):
    out = os.path.join(tmp, f"ref_{scene}_{len(overrides)}.npz")
    _run([CASE, scene, str(resolution), str(until), out, *overrides])
    return dict(np.load(out))


@pytest.mark.parametrize("procs", [2, 3])
@pytest.mark.parametrize("scene,resolution,until,overrides", CASES)
def test_processes_give_the_single_process_answer(mpi, tmp_path_factory, scene, resolution,
                                                  until, overrides, procs):
    tmp = str(tmp_path_factory.getbasetemp())
    ref = _reference(tmp, scene, resolution, until, overrides)
    out = os.path.join(tmp, f"{scene}_{len(overrides)}_{procs}.npz")
    _run([CASE, scene, str(resolution), str(until), out, "mpi", *overrides], procs, mpi)
    got = dict(np.load(out))
    extent = np.ptp(ref["positions"], axis=0).max()
    dx = np.abs(got["positions"] - ref["positions"]).max() / extent
    du = np.abs(got["velocities"] - ref["velocities"]).max() / np.abs(ref["velocities"]).max()
    print(f"{scene} {' '.join(overrides)} on {procs} processes: {int(ref['steps'])} steps, {len(ref['ids'])} "
          f"particles, max |dx| / extent = {dx:.2e}, max |du| / max |u| = {du:.2e}, "
          f"bit-identical: {np.array_equal(got['positions'], ref['positions'])}; {got['stats']}")
    assert int(got["steps"]) == int(ref["steps"]) >= 150
    assert np.array_equal(got["ids"], ref["ids"])
    assert dx <= TOL
    # The halo is kept (its rows renewed in place) until a particle has moved half the
    # skin: measured 5-11 builds in about 200 steps; every step before.
    stats = ast.literal_eval(str(got["stats"]))
    assert stats["halo_builds"] <= 0.1 * stats["steps"]
    assert du <= 1e-10
    assert np.abs(got["F"] - ref["F"]).max() <= 1e-10  # the gathered state is the whole state
    assert np.allclose(got["pressure"], ref["pressure"], rtol=1e-9,
                       atol=1e-9 * np.abs(ref["pressure"]).max())


# Implicit steps (time_integration="implicit"): the CG / BiCGSTAB sums and row maxima are
# global, and the operator's halo rows are refreshed from their owners every iteration.
# The elastic block matches to round-off. The dam break's implicit fluid amplifies
# round-off itself, more with the pair filter (which relaxes toward the velocity gradient
# the solve returns): on one process, positions scaled by 1 + 1e-15 end 4.6e-8 of the
# extent (velocities 1.1e-6 of max |u|) away after the same 144 steps (9.6e-10 / 1.7e-8
# with filter 0); over 2 / 3 processes: 4.6e-8 / 7.3e-9 and 1.1e-6 / 1.8e-7 (1.5e-9 /
# 7.4e-10 and 2.6e-8 / 1.3e-8 with filter 0). Tolerances about 3× those.
IMPLICIT_CASES = [
    ("dam_break_2d", 1.0, 0.25, 2e-7, 3e-6),
    ("elastic_block_drop", 1.0, 0.35, 1e-13, 1e-12),
]


@pytest.mark.parametrize("procs", [2, 3])
@pytest.mark.parametrize("scene,resolution,until,tol_x,tol_u", IMPLICIT_CASES)
def test_implicit_steps_over_processes_give_the_single_process_answer(mpi, tmp_path_factory, scene,
                                                                        resolution, until, tol_x, tol_u,
                                                                        procs):
    tmp = str(tmp_path_factory.getbasetemp())
    overrides = ("time_integration=implicit",)
    ref = _reference(tmp, scene, resolution, until, overrides)
    out = os.path.join(tmp, f"{scene}_implicit_{procs}.npz")
    _run([CASE, scene, str(resolution), str(until), out, "mpi", *overrides], procs, mpi)
    got = dict(np.load(out))
    dx = np.abs(got["positions"] - ref["positions"]).max() / np.ptp(ref["positions"], axis=0).max()
    du = np.abs(got["velocities"] - ref["velocities"]).max() / np.abs(ref["velocities"]).max()
    print(f"{scene} implicit on {procs} processes: {int(ref['steps'])} steps, max |dx| / extent = {dx:.2e}, "
          f"max |du| / max |u| = {du:.2e}; {got['stats']}")
    assert int(got["steps"]) == int(ref["steps"]) >= 140
    assert np.array_equal(got["ids"], ref["ids"])
    assert dx <= tol_x and du <= tol_u


def test_threads_inside_each_process(mpi, tmp_path_factory):
    """2 processes of 2 OpenMP threads each (every loop threaded) give the one-process,
    one-thread answer to round-off: the global sums run outside the parallel loops."""
    tmp = str(tmp_path_factory.getbasetemp())
    ref = _reference(tmp, "dam_break_2d", 1.0, 0.028, ())
    out = os.path.join(tmp, "threads.npz")
    _run([CASE, "dam_break_2d", "1.0", "0.028", out, "mpi", "threads=2"], 2, mpi)
    got = dict(np.load(out))
    dx = np.abs(got["positions"] - ref["positions"]).max() / np.ptp(ref["positions"], axis=0).max()
    print(f"2 processes x 2 threads: max |dx| / extent = {dx:.2e}")
    assert int(got["steps"]) == int(ref["steps"]) and dx <= TOL


def _last_frame(path):
    import mlsrk
    res = mlsrk.read_results(path)
    frame = res[res.num_frames - 1]
    order = np.argsort(frame["id"], kind="stable")
    return res.num_frames, frame.time, np.asarray(frame.positions)[order]


def test_cli_runs_and_resumes_over_processes(mpi, tmp_path):
    """`mpiexec -n 2 mlsrk run` writes one results file equal to the single-process one,
    and a distributed run stopped at a checkpoint and resumed (on 2 processes) ends where
    the uninterrupted run does."""
    base = ["-m", "mlsrk", "run", "dam_break_2d", "--resolution", "0.5", "--fps", "40",
            "--movie", "none", "--quiet"]
    one, two, cut = (str(tmp_path / d) for d in ("one", "two", "cut"))
    _run([*base, "--until", "0.1", "--out", one])
    r = _run([*base, "--until", "0.1", "--out", two], 2, mpi)
    assert "2 MPI processes" in r.stdout
    _run([*base, "--until", "0.05", "--out", cut], 2, mpi)
    _run([*base, "--until", "0.1", "--out", cut, "--resume"], 2, mpi)
    n1, t1, x1 = _last_frame(os.path.join(one, "dam_break_2d.vtkhdf"))
    for d in (two, cut):
        n, t, x = _last_frame(os.path.join(d, "dam_break_2d.vtkhdf"))
        err = np.abs(x - x1).max()
        print(f"{d}: {n} frames, t = {t}, max |dx| = {err:.2e} m")
        assert (n, t) == (n1, t1)
        assert err <= TOL


def test_divergence_names_global_ids(mpi, tmp_path):
    """A run driven at 50 times the stable Δt diverges at the same step on 2 processes as
    on one, and the error names global particle ids."""
    one, two = str(tmp_path / "one.npz"), str(tmp_path / "two.npz")
    _run([CASE, "elastic_block_drop", "1.0", "diverge", one])
    _run([CASE, "elastic_block_drop", "1.0", "diverge", two, "mpi"], 2, mpi)
    a, b = np.load(one), np.load(two)
    print(str(b["message"]))
    step = re.search(r"diverged at step (\d+)", str(a["message"])).group(1)
    assert f"diverged at step {step} " in str(b["message"])
    ids = [int(i) for i in re.findall(r"(\d+) \(material", str(b["message"]))]
    assert ids and all(0 <= i < int(b["size"]) for i in ids)
    assert set(ids) <= set(range(int(b["size"])))


@pytest.mark.parametrize("scene,walls", [("dam_break_2d", None), ("sand_column_collapse", "slip")])
def test_one_piece_partition_is_the_plain_solver_bit_for_bit(scene, walls):
    """The core's Partition hook (cpp/include/mlsrk/time_stepping/partition.hpp) on one piece
    that owns every row, with reductions that have nothing to add: the same bits as the plain
    solver (both without storage reordering, which a piece never does), and the global sums of a
    step (projections, friction patches) do go through the callbacks."""
    from mlsrk import scenes

    def build():
        sc = scenes.load(scene)
        sc.solver["reorder_interval"] = 0
        if walls:
            sc.domain["walls"], sc.domain["wall_friction"] = walls, 0.4
        return sc.build(resolution=1.0, threads=1)

    plain, piece = build(), build()
    calls = {"sum": 0, "max": 0, "components": 0}

    def count(kind):
        def f(*args):
            calls[kind] += 1
            return args[1] if kind == "components" else None
        return f

    piece._solver.set_partition(piece.num_particles, count("sum"), count("max"),
                                count("components"))
    for _ in range(60):
        plain.step()
        piece.step()
    print(calls)
    assert piece._solver.partition_owned == piece.num_particles
    assert np.array_equal(plain.positions, piece.positions)
    assert np.array_equal(plain.velocities, piece.velocities)
    assert calls["components"] == 60 and calls["sum"] >= 60 * 3
    if walls:
        # the friction patches' sums (normal impulse, mass, slip) and their spin, per step
        assert calls["sum"] >= 60 * 5


def test_runaway_names_the_fastest_global_id(mpi):
    """A particle thrown at 3e5 m/s makes the global stable Δt collapse: every process stops
    with the core's runaway error, naming that particle's global id."""
    code = ("import mlsrk\nfrom mpi4py import MPI\n"
            "sim = mlsrk.scenes.load('dam_break_2d').build(resolution=0.5, threads=1, "
            "comm=MPI.COMM_WORLD)\nsim.step()\nsim.velocities[sim.ids == 7] = [3e5, 0.0]\n"
            "msg = 'none'\ntry:\n    sim.step()\nexcept mlsrk.DivergenceError as e:\n    msg = str(e)\n"
            "msgs = MPI.COMM_WORLD.gather(msg)\n"
            "if msgs:\n    print('\\n'.join('ERR ' + m for m in msgs))\n")
    r = _run(["-c", code], 2, mpi)
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith("ERR")]
    print("\n".join(lines))
    assert len(lines) == 2
    assert all("ran away at step 1" in ln and "ids 7 (" in ln for ln in lines)


_COMPONENTS_CODE = r'''
import numpy as np
from mpi4py import MPI
from mlsrk._components import global_components
comm = MPI.COMM_WORLD
P, rank = comm.Get_size(), comm.Get_rank()
rng = np.random.default_rng(1234)  # the same draws on every process
bad = 0
for case in range(300):
    n_own = rng.integers(0, 6, size=P)             # owned rows per process (ids in rank order)
    start = np.concatenate([[0], np.cumsum(n_own)])
    kinematic = rng.random(start[-1]) < 0.3         # a row property: the same on every copy
    send = [[np.flatnonzero(rng.random(n_own[r]) < 0.5) for s in range(P)] for r in range(P)]
    for r in range(P):
        send[r][r] = np.empty(0, np.int64)
    split = rng.random(P) < 0.15                    # this process's rows form two components
    # local rows: owned, then the halo from each other process in rank order
    ids = np.concatenate([np.arange(start[rank], start[rank + 1])] +
                         [start[s] + send[s][rank] for s in range(P)]).astype(np.int64)
    labels = np.where(kinematic[ids], -1, 0).astype(np.int64)
    count = int(np.any(labels >= 0))
    if split[rank] and np.sum(labels >= 0) >= 2:
        labels[np.flatnonzero(labels >= 0)[-1]] = 1
        count = 2
    halo = np.arange(n_own[rank], len(ids))
    sent = [send[rank][s] for s in range(P)]
    shared = np.concatenate([np.unique(np.concatenate(sent)) if P else halo, halo]).astype(np.int64)
    general, fast = labels.copy(), labels.copy()
    total_general = global_components(comm, general, count, ids, shared)
    total_fast = global_components(comm, fast, count, ids, shared, sent)
    bad += int(total_general != total_fast or not np.array_equal(general, fast))
print("BAD", comm.allreduce(bad))
'''


@pytest.mark.parametrize("procs", [2, 3])
def test_component_shortcut_equals_the_gather(mpi, procs):
    """global_components' shortcut for one component per process (an allgather of who sent
    whom a labelled halo row) gives the same global labels and count as the gather on rank
    0, on 300 random partitions with kinematic rows, empty processes and split ones."""
    r = _run(["-c", _COMPONENTS_CODE], procs, mpi)
    assert "BAD 0" in r.stdout, r.stdout
