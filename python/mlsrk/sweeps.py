"""Parameter sweeps on Dask.distributed: one simulation per combination of values.

``mlsrk.sweep(scene, {"solver.cfl": [0.2, 0.4], "materials.sand.friction_angle": [25, 35]})``
runs the Cartesian product of the values (here 4 runs), each as one task on a Dask
cluster (a LocalCluster on this machine unless a client or a scheduler address is
given), and returns a pandas DataFrame with one row per run: the parameters, ``status``
("ok" or "failed"), ``error`` and the run's summary figures (steps, simulated and wall
time, final kinetic energy, largest speed, the particles' bounding box, ...).

Keys are dotted paths into the scene file's TOML structure: ``spacing``, ``end_time``,
``solver.KEY``, ``domain.KEY``, ``materials.NAME.KEY``, ``phase_field.KEY``,
``bodies[I].KEY``, ``colliders[I].KEY``, ``output.KEY`` (indices from 0, as in scene-file
error messages). Every key and every combination is checked on the client before any task
starts: an unknown key raises SweepKeyError naming it and the keys this scene can sweep;
a value the scene file rejects raises SweepError naming the combination. A run that fails
on the cluster (a divergence at a too-large cfl, a body inside a collider, a worker that
died) gives a row with status "failed" and the error; the other runs go on.

Files: OUTPUT/NNN_KEY=VALUE_.../ per run holds scene.toml (the scene as run: `mlsrk run`
runs it again), NAME.vtkhdf (its results) and summary.json (its row); OUTPUT/sweep.csv is
the table. Nothing is written outside OUTPUT. On a remote cluster OUTPUT must be a path
the workers can write (a shared file system), and the workers need mlsrk installed.

Dask and pandas are imported only when a sweep runs: ``pip install "mlsrk[sweep]"``.
"""

from __future__ import annotations

import copy
import difflib
import itertools
import json
import math
import os
import re
import socket
import time as _time

__all__ = ["sweep", "sweep_keys", "SweepError", "SweepKeyError", "run_task", "local_cluster",
           "parse_values", "toml_dumps", "CSV_NAME"]

try:  # Python ≥ 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as _toml

CSV_NAME = "sweep.csv"
# Top-level keys that identify a scene rather than parametrise it.
_NOT_SWEPT = {"name": "it names the output files", "description": "it is only a label",
              "dim": "the vectors of the scene have dim entries"}
# Tables a sweep may create when the scene has none ([solver] and [output] are optional
# and every key in them has a default); the others must exist in the scene.
_CREATABLE = ("solver", "output")
# Simulation arguments that are not [solver] keys of a scene file.
_NOT_SOLVER = {"self", "dim", "spacing", "domain", "periodic", "walls", "wall_friction",
               "threads", "phase_field"}
_BODY_KEYS = ("velocity", "jitter", "seed", "hydrostatic", "kinematic")
_COLLIDER_KEYS = ("contact", "friction", "velocity")
_OUTPUT_KEYS = ("fps", "fields")


class SweepError(ValueError):
    """A sweep that cannot start: its parameters or one of its scenes are wrong."""


class SweepKeyError(SweepError, KeyError):
    """A sweep key that is not a parameter of the scene: ``key`` and ``allowed``."""

    def __init__(self, key: str, reason: str, allowed: list):
        self.key, self.reason, self.allowed = key, reason, allowed
        leaf = key.split(".")[-1]
        close = [a for a in allowed if a.split(".")[-1] == leaf] \
            or difflib.get_close_matches(key, allowed, n=1, cutoff=0.75)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        super().__init__(f"unknown sweep key {key!r}: {reason}{hint}. Keys this scene can "
                         f"sweep: {', '.join(allowed)}")

    def __str__(self) -> str:  # KeyError would show the repr
        return self.args[0]


# ----------------------------------------------------------------------------- TOML
_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def _toml_key(k) -> str:
    k = str(k)
    return k if _BARE.match(k) else json.dumps(k)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    if hasattr(v, "item") and not hasattr(v, "__len__"):  # NumPy scalars
        return _toml_value(v.item())
    raise TypeError(f"cannot write {type(v).__name__} {v!r} to a scene file (TOML numbers, "
                    f"strings, booleans, arrays and tables only)")


def _is_table_array(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def toml_dumps(data: dict) -> str:
    """A scene dict as TOML text (tomllib.loads gives the dict back)."""
    lines: list = []

    def table(d: dict, path: list):
        plain = [(k, v) for k, v in d.items() if not isinstance(v, dict) and not _is_table_array(v)]
        for k, v in plain:
            lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
        for k, v in d.items():
            if isinstance(v, dict):
                sub = path + [k]
                lines.append("")
                lines.append("[" + ".".join(_toml_key(p) for p in sub) + "]")
                table(v, sub)
            elif _is_table_array(v):
                sub = path + [k]
                for item in v:
                    lines.append("")
                    lines.append("[[" + ".".join(_toml_key(p) for p in sub) + "]]")
                    table(item, sub)

    table(data, [])
    return "\n".join(lines).lstrip("\n") + "\n"


# ----------------------------------------------------------------------------- keys
_KEY = re.compile(r"^[^.\[\]\s]+(?:\.[^.\[\]\s]+|\[\d+\])*$")
_TOKEN = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def _parse_key(key) -> list:
    """'materials.sand.friction_angle' -> ['materials', 'sand', 'friction_angle'];
    'bodies[1].velocity' -> ['bodies', 1, 'velocity']."""
    if not isinstance(key, str) or not _KEY.match(key):
        raise SweepError(f"sweep key {key!r} is not a dotted path into the scene file (such "
                         f"as 'solver.cfl', 'materials.sand.friction_angle' or "
                         f"'bodies[0].velocity')")
    return [m.group(1) if m.group(1) is not None else int(m.group(2))
            for m in _TOKEN.finditer(key)]


def _key_text(tokens) -> str:
    out = ""
    for t in tokens:
        out += f"[{t}]" if isinstance(t, int) else (f".{t}" if out else t)
    return out


def _solver_keys(file: str, base: dict) -> list:
    """The [solver] keys the scene file accepts, found by asking its parser (so the list
    follows the parser, not a copy of it): each of Simulation's keyword arguments that is
    not a [domain] or structural one, tried with its default value."""
    import inspect

    from .scene_file import SceneError, parse_scene
    from .simulation import Simulation

    out = []
    dim = base.get("dim", 2)
    for name, p in inspect.signature(Simulation.__init__).parameters.items():
        if name in _NOT_SOLVER or p.kind not in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD):
            continue
        value = [0.0] * dim if name == "gravity" else p.default
        if value is None or value is inspect.Parameter.empty:
            continue
        d = copy.deepcopy(base)
        d.setdefault("solver", {})[name] = value
        try:
            parse_scene(toml_dumps(d), file)
        except SceneError as e:
            if e.key == f"solver.{name}" and "unknown" in e.message:
                continue
        except (TypeError, ValueError):
            pass
        out.append(f"solver.{name}")
    return sorted(out)


def _allowed_keys(base: dict, file: str) -> list:
    """The keys a sweep of this scene may name (see sweep_keys)."""
    import dataclasses

    from .phase_field import PhaseField
    from .scene_file import material_types

    keys = []
    for k in ("spacing", "resolution", "end_time"):
        if k in base or (k == "spacing" and "resolution" not in base):
            keys.append(k)
    if isinstance(base.get("domain"), dict):
        keys += [f"domain.{k}" for k in ("walls", "wall_friction", "lo", "hi", "periodic")]
    keys += _solver_keys(file, base)
    types = material_types()
    for name, m in (base.get("materials") or {}).items():
        cls = types.get(m.get("type")) if isinstance(m, dict) else None
        params = ([f.name for f in dataclasses.fields(cls)] if cls is not None
                  and dataclasses.is_dataclass(cls) else list(m or {}))
        keys += [f"materials.{name}.{p}" for p in params if p not in ("type", "phases")]
    if isinstance(base.get("phase_field"), dict):
        keys += [f"phase_field.{f.name}" for f in dataclasses.fields(PhaseField)]
    for kind, common in (("bodies", _BODY_KEYS), ("colliders", _COLLIDER_KEYS)):
        for i, t in enumerate(base.get(kind) or []):
            own = [k for k in t if k not in ("shape", "material")]
            keys += [f"{kind}[{i}].{k}" for k in dict.fromkeys(own + list(common))]
    keys += [f"output.{k}" for k in _OUTPUT_KEYS]
    return list(dict.fromkeys(keys))


def _check_path(base: dict, tokens: list, key: str, file: str) -> None:
    """Structural checks of one key against the scene dict: the tables and array entries
    it goes through exist (or may be created), and it names a value, not a table."""
    def fail(reason):
        raise SweepKeyError(key, reason, _allowed_keys(base, file))

    head = tokens[0]
    if len(tokens) == 1:
        if head in _NOT_SWEPT:
            fail(f"'{head}' cannot be swept ({_NOT_SWEPT[head]})")
        if isinstance(base.get(head), (dict, list)):
            fail(f"'{head}' is a table of the scene; sweep one of its keys")
        return
    node = base
    for depth, t in enumerate(tokens[:-1]):
        here, nxt = _key_text(tokens[:depth + 1]), tokens[depth + 1]
        if isinstance(t, int):
            if t >= len(node):
                fail(f"the scene has {len(node)} {_key_text(tokens[:depth])} (indices from 0)")
            node = node[t]
        elif t not in node:
            if depth == 0 and t in _CREATABLE:
                return  # an optional table every key of which has a default
            if depth == 1 and tokens[0] == "materials":
                fail(f"the scene has no material {t!r} (its materials: {', '.join(node)})")
            fail(f"the scene has no {'[' + here + '] table' if isinstance(nxt, str) else here}")
        else:
            node = node[t]
        if isinstance(nxt, int) and not _is_table_array(node):
            fail(f"{here} is not an array of tables")
        if isinstance(nxt, str) and not isinstance(node, dict):
            fail(f"{here} is an array of tables; name one entry, e.g. {here}[0]"
                 if _is_table_array(node) else f"{here} is not a table")
    if isinstance(tokens[-1], int):
        fail("a key ends with a name, not an index")
    if isinstance(node.get(tokens[-1]), dict) or _is_table_array(node.get(tokens[-1])):
        fail(f"{key} is a table of the scene; sweep one of its keys")


def _set(d: dict, tokens: list, value) -> None:
    node = d
    for t in tokens[:-1]:
        if isinstance(t, str) and t not in node:
            node[t] = {}
        node = node[t]
    node[tokens[-1]] = value


def _plain(value):
    """A sweep value as a TOML value (NumPy scalars and arrays become Python ones)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


# ----------------------------------------------------------------------------- scenes
def _absolute_mesh_paths(data: dict, base_dir: str) -> None:
    """Mesh files are relative to the scene file; a run's scene.toml lives elsewhere."""
    for b in data.get("bodies") or []:
        if isinstance(b, dict) and b.get("shape") == "mesh" and isinstance(b.get("file"), str) \
                and not os.path.isabs(b["file"]):
            b["file"] = os.path.normpath(os.path.join(base_dir, b["file"]))


def _scene_source(scene):
    """(scene dict, file name for messages) of a built-in scene name, a TOML path or a
    scene dict (the layout of a scene file, see mlsrk.scene_file)."""
    from . import scenes
    from .scene_file import SceneError

    if isinstance(scene, dict):
        data = copy.deepcopy(scene)
        _absolute_mesh_paths(data, os.getcwd())
        data.setdefault("name", "scene")  # (a file's stem otherwise: "<scene>" here)
        return data, "<scene>"
    if hasattr(scene, "text") and hasattr(scene, "file") and hasattr(scene, "build"):
        path, text = scene.file, scene.text  # a parsed scene_file.Scene
    elif isinstance(scene, (str, os.PathLike)):
        s = os.fspath(scene)
        if s.endswith(".toml") or os.sep in s or os.path.isfile(s):
            path = os.path.abspath(s)
        else:
            path = scenes.path(s)  # ValueError naming the built-in scenes
        try:
            with open(path, "rb") as f:
                text = f.read().decode("utf-8")
        except OSError as e:
            raise SceneError(path, "", f"cannot read the scene file: {e.strerror}") from None
    else:
        raise SweepError(f"scene must be a built-in scene name, a .toml path or a scene dict, "
                         f"got {type(scene).__name__}")
    try:
        data = _toml.loads(text)
    except _toml.TOMLDecodeError as e:
        raise SceneError(path, "", f"not valid TOML: {e}") from None
    if not path.startswith("<"):
        _absolute_mesh_paths(data, os.path.dirname(os.path.abspath(path)))
    # Each run's copy is OUT/FOLDER/scene.toml: keep the name the file's stem gave.
    data.setdefault("name", os.path.splitext(os.path.basename(path))[0])
    return data, path


def sweep_keys(scene) -> list:
    """The dotted keys a sweep of `scene` (built-in name, TOML path or dict) can name:
    spacing, end_time, the [solver] keys, the scene's own materials' parameters, its
    [domain], [phase_field], bodies' and colliders' keys, output.fps."""
    base, file = _scene_source(scene)
    return _allowed_keys(base, file)


# ----------------------------------------------------------------------------- planning
def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, (list, tuple)):
        return ",".join(_fmt(x) for x in v)
    return str(v)


def _folder_name(index: int, width: int, params: dict) -> str:
    """NNN_cfl=0.4_friction_angle=30: a plain folder name (no separators, no '..')."""
    leaves = [k.split(".")[-1] for k in params]
    names = [leaf if leaves.count(leaf) == 1 else k for leaf, k in zip(leaves, params)]
    text = "_".join(f"{n}={_fmt(v)}" for n, v in zip(names, params.values()))
    text = re.sub(r"[^A-Za-z0-9.=+,_-]", "-", text).replace("..", "-")[:120]
    return f"{index:0{width}d}_{text}" if text else f"{index:0{width}d}"


def _plan(scene, params: dict):
    """Checks the keys and every combination, returns (base file, scene name, tasks)."""
    from .scene_file import SceneError, parse_scene

    if not isinstance(params, dict) or not params:
        raise SweepError("params must be a dict {key: [values, ...]} with at least one key, "
                         f"e.g. {{'solver.cfl': [0.2, 0.4]}}, got {params!r}")
    base, file = _scene_source(scene)
    keys, values, paths = [], [], []
    for key, vals in params.items():
        tokens = _parse_key(key)
        if isinstance(vals, (str, bytes, dict)) or not hasattr(vals, "__iter__"):
            raise SweepError(f"{key}: expected a list of values to sweep, got {vals!r}")
        vals = [_plain(v) for v in vals]
        if not vals:
            raise SweepError(f"{key}: expected at least one value, got an empty list")
        _check_path(base, tokens, key, file)
        keys.append(key)
        values.append(vals)
        paths.append(tokens)

    def parse(d, what):
        try:
            text = toml_dumps(d)
        except TypeError as e:
            raise SweepError(f"{what}: {e}") from None
        try:
            return text, parse_scene(text, file)
        except SceneError as e:
            for key, tokens in zip(keys, paths):
                if e.key == _key_text(tokens) and "unknown" in e.message:
                    said = e.message.split(" (allowed")[0]  # the list below replaces it
                    raise SweepKeyError(key, f"the scene file has no such key ({said})",
                                        _allowed_keys(base, file)) from None
            raise SweepError(f"{what}: {e}") from None

    for key, tokens, vals in zip(keys, paths, values):  # unknown keys before bad values
        d = copy.deepcopy(base)
        _set(d, tokens, vals[0])
        parse(d, f"{key} = {vals[0]!r}")
    combos = list(itertools.product(*values))
    width = max(3, len(str(len(combos) - 1)))
    tasks, name = [], None
    for i, combo in enumerate(combos):
        p = dict(zip(keys, combo))
        d = copy.deepcopy(base)
        for tokens, v in zip(paths, combo):
            _set(d, tokens, v)
        text, parsed = parse(d, f"run {i} (" + ", ".join(f"{k}={v!r}" for k, v in p.items())
                             + ")")
        name = parsed.name
        tasks.append({"index": i, "params": p, "text": text, "file": file, "name": parsed.name,
                      "folder": _folder_name(i, width, p)})
    return file, name, tasks


# ----------------------------------------------------------------------------- one run
def _figures(sim) -> dict:
    """Summary figures of a simulation's current state."""
    import numpy as np

    out = {"time": float(sim.time), "steps": int(sim.steps), "last_dt": float(sim.last_dt),
           "particles": int(sim.num_particles)}
    try:
        v = np.asarray(sim.velocities)
        x = np.asarray(sim.positions)
        out["kinetic_energy"] = float(sim.kinetic_energy())
        out["max_speed"] = float(np.max(np.linalg.norm(v, axis=1))) if len(v) else 0.0
        for k, axis in enumerate("xyz"[:x.shape[1]]):
            out[f"{axis}_min"] = float(np.min(x[:, k])) if len(x) else float("nan")
            out[f"{axis}_max"] = float(np.max(x[:, k])) if len(x) else float("nan")
    except Exception:  # a diverged state may not be readable; the error row says why
        pass
    return out


def run_task(spec: dict) -> dict:
    """One run of a sweep (what each Dask task calls): writes OUT/FOLDER/scene.toml,
    NAME.vtkhdf and summary.json and returns the row. Never raises for a failed run: the
    row has status "failed" and the error."""
    from .output import read_results
    from .scene_file import parse_scene

    t_task, started = _time.perf_counter(), _time.time()
    folder = os.path.join(spec["output"], spec["folder"])
    results = os.path.join(folder, f"{spec['name']}.vtkhdf")
    row = {"index": spec["index"], **spec["params"], "status": "ok", "error": "",
           "results": os.path.join(spec["folder"], f"{spec['name']}.vtkhdf")}
    sim = None
    try:
        os.makedirs(folder, exist_ok=True)
        with open(os.path.join(folder, "scene.toml"), "w", encoding="utf-8") as f:
            f.write(spec["text"])
        scene = parse_scene(spec["text"], spec["file"])
        t0 = _time.perf_counter()
        sim = scene.build(resolution=spec["resolution"], threads=spec["threads"])
        row["build_seconds"] = _time.perf_counter() - t0
        until = scene.end_time if spec["until"] is None else spec["until"]
        fps = scene.output.get("fps", 30.0) if spec["fps"] is None else spec["fps"]
        fields = scene.output.get("fields")
        t0 = _time.perf_counter()
        try:
            sim.run(until, fps=fps, output=results, progress=False, fields=fields)
        finally:
            row["wall_seconds"] = _time.perf_counter() - t0
    except Exception as e:  # noqa: BLE001 - every failure becomes the row's error
        row["status"] = "failed"
        row["error"] = f"{type(e).__name__}: {e}"
    if os.path.isfile(results):  # frames written, also those before a failure
        try:
            row["frames"] = read_results(results).num_frames
        except (OSError, ValueError, KeyError):
            pass
    if sim is not None:
        row.update(_figures(sim))
        if row.get("wall_seconds"):
            row["steps_per_second"] = row["steps"] / row["wall_seconds"]
        if spec.get("metrics") is not None and row["status"] == "ok":
            try:
                extra = spec["metrics"](sim)
                if not isinstance(extra, dict):
                    raise TypeError(f"metrics must return a dict, got {type(extra).__name__}")
                row.update(extra)
            except Exception as e:  # noqa: BLE001
                row["status"] = "failed"
                row["error"] = f"metrics: {type(e).__name__}: {e}"
    row["threads"] = int(sim.threads) if sim is not None else spec["threads"]
    row["task_seconds"] = _time.perf_counter() - t_task
    row["started"] = started
    row["worker"] = f"{socket.gethostname()}/{os.getpid()}"
    try:
        with open(os.path.join(folder, "summary.json"), "w", encoding="utf-8") as f:
            json.dump(row, f, indent=1, default=str)
    except OSError:
        pass  # the row still reaches the client
    return row


# ----------------------------------------------------------------------------- cluster
def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _import_dask():
    try:
        import distributed  # noqa: F401
        import pandas  # noqa: F401
    except ImportError as e:
        raise ImportError(f"mlsrk.sweep needs dask.distributed and pandas ({e}); install "
                          f"them with: pip install \"mlsrk[sweep]\"") from None


def local_cluster(workers: int, threads: int):
    """A LocalCluster of `workers` processes, each running one task at a time with
    `threads` OpenMP threads (workers × threads ≤ cores: simulations do not oversubscribe
    the cores); the scheduler's web server on a free port (not a fixed one that
    another cluster on the machine may hold)."""
    from distributed import LocalCluster

    n = str(threads)
    env = {"OMP_NUM_THREADS": n, "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                        dashboard_address=":0", env=env)


def _default_workers(n_tasks: int, threads: int) -> int:
    return max(1, min(n_tasks, _cores() // threads))


def sweep(scene, params: dict, *, client=None, output: str = "mlsrk_sweep",
          until: float | None = None, fps: float | None = None, resolution: float = 1.0,
          threads: int = 1, workers: int | None = None, metrics=None, log=None):
    """Runs one simulation per combination of `params` values on a Dask cluster and
    returns a pandas DataFrame, one row per run in combination order.

    scene: a built-in scene name, a .toml scene file or a scene dict (the scene file's
    layout). params: {dotted key: [values]}, e.g. {"solver.cfl": [0.2, 0.4],
    "materials.sand.friction_angle": [25, 35]}: the Cartesian product is run; see
    sweep_keys(scene) for the keys. client: a distributed.Client, a scheduler address
    ("tcp://host:8786") or None for a LocalCluster of `workers` processes (default: one
    per `threads` cores, at most one per run) that is closed afterwards. output: folder
    of the runs (OUTPUT/NNN_KEY=VALUE/) and of OUTPUT/sweep.csv. until (s), fps,
    resolution: as for `mlsrk run` (default: the scene's end_time and fps). threads:
    OpenMP threads of each run (default 1: one run per core is the fastest way through a
    sweep). metrics: optional callable(sim) -> dict of extra columns, called in the
    worker at the end of each successful run. log: optional callable(str), told of each
    finished run.

    Columns: index, the keys, status ("ok"/"failed"), error, particles, steps, frames
    (written to the results file), time (s, reached: the end time, or where a failed run
    stopped), wall_seconds (the run), steps_per_second,
    build_seconds, task_seconds (all the task's work), last_dt (s), kinetic_energy (J,
    final), max_speed (m/s, final), x_min..z_max (m, the particles' final bounding box),
    the metrics' columns, threads, worker (host/pid), started (UNIX time), results (the
    results file, relative to output).
    DataFrame.attrs holds output, csv, setup_seconds (starting or reaching the cluster),
    ready_at (UNIX time it was ready) and wall_seconds (the whole sweep).

    Raises SweepKeyError (an unknown key), SweepError or SceneError (a value or scene the
    scene file rejects) before any task starts. On a LocalCluster, call this under
    ``if __name__ == "__main__":`` in a script (its workers are started processes)."""
    from . import _validate
    from .runner import check_out_dir

    resolution = _validate.positive("resolution", resolution)
    if until is not None:
        until = _validate.positive("until", until)
    if fps is not None:
        fps = _validate.positive("fps", fps)
    threads = _validate.threads("threads", threads)
    if workers is not None:
        workers = _validate.integer("workers", workers, lo=1)
    if metrics is not None and not callable(metrics):
        raise SweepError(f"metrics must be a callable(sim) -> dict, got {metrics!r}")
    file, name, tasks = _plan(scene, params)
    _import_dask()
    output = os.path.abspath(check_out_dir(output))
    import pandas as pd
    from distributed import Client, as_completed

    t_start = _time.perf_counter()
    own_cluster = own_client = None
    if client is None:
        own_cluster = local_cluster(workers or _default_workers(len(tasks), threads), threads)
        client = own_client = Client(own_cluster)
    elif isinstance(client, str):
        client = own_client = Client(client)
    elif not isinstance(client, Client):
        raise SweepError(f"client must be a distributed.Client, a scheduler address or None, "
                         f"got {type(client).__name__}")
    t_ready, ready_at = _time.perf_counter(), _time.time()
    os.makedirs(output, exist_ok=True)
    rows = {}
    try:
        futures = {}
        for t in tasks:
            spec = {**t, "output": output, "until": until, "fps": fps, "resolution": resolution,
                    "threads": threads, "metrics": metrics}
            fut = client.submit(run_task, spec, key=f"mlsrk-sweep-{name}-{t['index']}-"
                                f"{os.urandom(4).hex()}", pure=False, retries=0)
            futures[fut] = t
        for fut in as_completed(futures):
            t = futures[fut]
            try:
                row = fut.result()
            except Exception as e:  # noqa: BLE001 - a worker died, a task was lost
                row = {"index": t["index"], **t["params"], "status": "failed",
                       "error": f"{type(e).__name__}: {e}",
                       "results": os.path.join(t["folder"], f"{t['name']}.vtkhdf")}
            rows[t["index"]] = row
            if log is not None:
                p = ", ".join(f"{k}={_fmt(v)}" for k, v in t["params"].items())
                what = (f"{row.get('steps', 0)} steps in {row.get('wall_seconds', 0):.2f} s"
                        if row["status"] == "ok" else row["error"])
                log(f"mlsrk: sweep [{len(rows)}/{len(tasks)} done] run {t['index']} ({p}) "
                    f"{row['status']}: {what}")
    except BaseException:
        client.cancel(list(futures))
        raise
    finally:
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()
    columns = ["index", *params, "status", "error", "particles", "steps", "frames", "time",
               "wall_seconds", "steps_per_second", "build_seconds",
               "task_seconds", "last_dt", "kinetic_energy", "max_speed"]
    table = pd.DataFrame([rows[i] for i in sorted(rows)])
    last = ["threads", "worker", "started", "results"]
    extra = [c for c in table.columns if c not in columns and c not in last]
    table = table.reindex(columns=[c for c in columns if c in table.columns or c in (
        "status", "error")] + extra + last)
    csv = os.path.join(output, CSV_NAME)
    table.to_csv(csv, index=False)
    table.attrs.update(output=output, csv=csv, scene=file, setup_seconds=t_ready - t_start,
                       ready_at=ready_at, wall_seconds=_time.perf_counter() - t_start)
    return table


# ----------------------------------------------------------------------------- CLI
def parse_values(text: str) -> list:
    """`--set KEY=V1,V2` values: split at the commas outside brackets and quotes, each
    item a TOML value (0.4, 30, true, [0, -9.81], "text") or else a bare string."""
    items, depth, quote, cur = [], 0, None, ""
    for c in text:
        if quote:
            quote = None if c == quote else quote
        elif c in "\"'":
            quote = c
        elif c in "[{":
            depth += 1
        elif c in "]}":
            depth -= 1
        elif c == "," and depth == 0:
            items.append(cur)
            cur = ""
            continue
        cur += c
    items.append(cur)
    out = []
    for item in items:
        item = item.strip()
        if not item:
            raise ValueError(f"empty value in {text!r}")
        try:
            out.append(_toml.loads(f"v = {item}")["v"])
        except _toml.TOMLDecodeError:
            out.append(item)
    return out


def add_parser(sub, positive, positive_int) -> None:
    """The `mlsrk sweep` sub-command (cli.py calls this)."""
    p = sub.add_parser(
        "sweep", help="run a scene for every combination of parameter values (Dask)",
        description="Run one simulation per combination of the --set values (their Cartesian "
                    "product) on a Dask cluster: a LocalCluster here unless --scheduler "
                    "names one. Writes OUT/NNN_KEY=VALUE/{scene.toml,NAME.vtkhdf,summary.json} "
                    "per run and OUT/sweep.csv, and prints the table. Keys are dotted paths into "
                    "the scene file (solver.cfl, materials.sand.friction_angle, "
                    "bodies[0].velocity); --keys lists them. Needs pip install \"mlsrk[sweep]\". "
                    "Exit code 1 when a run failed (its row says why).")
    p.add_argument("scene", help="built-in scene name or path to a .toml scene file")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=V1,V2",
                   help="a key and its values (repeat for more keys), e.g. "
                        "--set solver.cfl=0.2,0.4")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="Dask scheduler address (tcp://host:8786); default: a LocalCluster")
    p.add_argument("--out", default="mlsrk_sweep", help="output folder (default mlsrk_sweep)")
    p.add_argument("--until", type=positive, default=None, metavar="T",
                   help="end time in s (default: the scene's end_time)")
    p.add_argument("--fps", type=positive, default=None,
                   help="frames per simulated second (default: the scene's)")
    p.add_argument("--resolution", type=positive, default=1.0,
                   help="particle density scale (default 1)")
    p.add_argument("--threads", type=positive_int, default=1,
                   help="OpenMP threads per run (default 1)")
    p.add_argument("--workers", type=positive_int, default=None,
                   help="LocalCluster worker processes (default: cores / threads, at most "
                        "one per run)")
    p.add_argument("--keys", action="store_true", help="list the keys this scene can sweep")
    p.add_argument("--quiet", action="store_true", help="no line per finished run")
    p.set_defaults(func=cmd_sweep)


def cmd_sweep(args) -> int:
    import sys

    from .scene_file import SceneError

    def error(msg):
        print(f"mlsrk: error: {msg}", file=sys.stderr)
        return 2

    try:
        if args.keys:
            print("\n".join(sweep_keys(args.scene)))
            return 0
        if not args.sets:
            return error("sweep needs at least one --set KEY=V1,V2 (`--keys` lists the keys)")
        params = {}
        for s in args.sets:
            key, eq, vals = s.partition("=")
            if not eq or not key.strip() or not vals.strip():
                return error(f"--set expects KEY=V1,V2,..., got {s!r}")
            if key.strip() in params:
                return error(f"--set {key.strip()} given twice")
            params[key.strip()] = parse_values(vals)
        table = sweep(args.scene, params, client=args.scheduler, output=args.out,
                      until=args.until, fps=args.fps, resolution=args.resolution,
                      threads=args.threads, workers=args.workers,
                      log=None if args.quiet else print)
    except (SweepError, SceneError, ValueError, ImportError, OSError) as e:
        return error(str(e))
    import pandas as pd

    shown = [c for c in table.columns if c not in ("error", "results", "threads", "worker",
                                                   "started", "build_seconds", "last_dt")]
    with pd.option_context("display.width", 200, "display.max_columns", None,
                           "display.float_format", "{:.4g}".format):
        print(table[shown].to_string(index=False))
    failed = table[table["status"] != "ok"]
    for _, r in failed.iterrows():
        print(f"mlsrk: run {r['index']} failed: {r['error']}")
    print(f"mlsrk: {len(table)} runs ({len(failed)} failed) in "
          f"{table.attrs['wall_seconds']:.1f} s; table {table.attrs['csv']}; runs in "
          f"{table.attrs['output']}")
    return 1 if len(failed) else 0
