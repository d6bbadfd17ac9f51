"""Checkpoints: the complete evolving state of a Simulation in one HDF5 file.

The scene description (materials, colliders' shapes and contact, solver options) is fixed
and rebuilt from the scene; a checkpoint holds exactly what evolves — every per-particle
array the solver keeps, in storage order (the order decides summation order, so keeping
it makes a resumed run bit-identical at the same thread count), the time, the step count
(it schedules storage reordering) and the colliders' positions. Layout::

    /                attrs format="mlsrk-checkpoint", format_version, dim, time, steps,
                     num_particles, mlsrk_version, phase_field_laplacian_radius,
                     step_bound (implicit steps grow from it), plus the caller's `meta` (JSON)
    /particles/NAME  one dataset per field of STATE_FIELDS
    /colliders/center   (colliders, dim)

Files are written to a temporary name and renamed, so a crash never leaves a torn
checkpoint; a full disk or a file-size limit is found before writing (or raises OSError
naming the file while writing, through a Python file object) and leaves the previous
checkpoint as it was. Loading reads and checks every array (shapes, finite positions and
velocities, volumes and masses > 0, material ids in range, each id once) before any of
it enters the simulation: a damaged checkpoint is refused with CheckpointError naming
the file, and the simulation is left unchanged."""

from __future__ import annotations

import errno
import io
import json
import math
import os

import h5py
import numpy as np

from . import fields as _fields

__all__ = ["STATE_FIELDS", "save_checkpoint", "load_checkpoint", "read_checkpoint_meta",
           "CheckpointError"]


class CheckpointError(ValueError):
    """A checkpoint that cannot be used: not one, damaged, or of another scene. The message
    starts with the file's path."""

FORMAT = "mlsrk-checkpoint"
FORMAT_VERSION = 1

#: Per-particle solver arrays saved and restored: the core's field table (mlsrk.fields).
STATE_FIELDS = _fields.STATE_FIELDS
#: Fields a checkpoint written before they existed may lack: restored as 0, which the core
#: reads as "set it from the state at the next step" (the number-density reference).
OPTIONAL_FIELDS = ("density_reference",)


def save_checkpoint(sim, path, meta: dict | None = None) -> str:
    """Writes the state of `sim` to `path` (atomically); `meta` (JSON-able dict) is stored
    with it and returned by load_checkpoint/read_checkpoint_meta."""
    from .output import _check_output_path, _io_error, check_disk_space

    path = os.fspath(path)
    try:
        meta_json = json.dumps(meta or {}, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise ValueError(f"meta must be a JSON-able dict (strict JSON), got {meta!r}: {e}") from None
    _check_output_path(path)
    tmp = f"{path}.tmp-{os.getpid()}"
    state = sim.state()
    arrays = state["particles"]
    need = sum(a.nbytes for a in arrays.values()) + (64 << 10)
    check_disk_space(tmp, need, what="checkpoint")
    # The file is built in memory and written with plain file I/O: a full disk then
    # raises OSError here (HDF5 crashed the process when its own writes failed).
    bio = io.BytesIO()
    with h5py.File(bio, "w", libver=("v110", "v110")) as f:  # checksummed metadata
        f.attrs["format"] = FORMAT
        f.attrs["format_version"] = np.int64(FORMAT_VERSION)
        f.attrs["dim"] = np.int64(sim.dim)
        f.attrs["time"] = np.float64(state["time"])
        f.attrs["steps"] = np.int64(state["steps"])
        f.attrs["num_particles"] = np.int64(sim.num_particles)
        f.attrs["mlsrk_version"] = __import__("mlsrk").__version__
        f.attrs["meta"] = np.bytes_(meta_json)  # in the checksummed object header
        # The phase field's stability estimate decides its substeps: part of the state.
        f.attrs["phase_field_laplacian_radius"] = np.float64(state["phase_field_laplacian_radius"])
        # Implicit steps grow from the last step's bound (docs/design.md §11.3).
        f.attrs["step_bound"] = np.float64(state["step_bound"])
        g = f.create_group("particles")
        for name in STATE_FIELDS:
            g.create_dataset(name, data=arrays[name], fletcher32=arrays[name].size > 0)
        f.create_group("colliders").create_dataset("center", data=state["collider_centers"])
    del arrays, state
    try:
        with open(tmp, "wb") as fh:
            fh.write(bio.getbuffer())
        os.replace(tmp, path)
    except (OSError, RuntimeError) as e:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise _io_error(e, path, "cannot write the checkpoint (the previous one, if any, is "
                                 "kept)") from None
    return path


def _open(path):
    path = os.fspath(path)
    if os.path.isdir(path):
        raise CheckpointError(f"{path}: a folder, not a checkpoint")
    if not os.path.exists(path):
        raise FileNotFoundError(errno.ENOENT, "no checkpoint there", path)
    try:
        return h5py.File(path, "r")
    except OSError as e:
        raise CheckpointError(f"{path}: not a readable checkpoint (truncated or damaged?): {e}") from None


def read_checkpoint_meta(path) -> dict:
    """The attributes of a checkpoint (time, steps, ...) and its `meta` dict under 'meta'."""
    path = os.fspath(path)
    with _open(path) as f:
        if f.attrs.get("format") != FORMAT:
            raise CheckpointError(f"{path}: not an mlsrk checkpoint (format attribute "
                                  f"{f.attrs.get('format')!r})")
        try:
            out = {k: (v.item() if hasattr(v, "item") else v) for k, v in f.attrs.items()
                   if k != "meta"}
            out["meta"] = json.loads(f.attrs["meta"])
        except (KeyError, ValueError, TypeError, OSError) as e:
            raise CheckpointError(f"{path}: damaged checkpoint: its meta is not JSON ({e})") from None
        if not isinstance(out["meta"], dict):
            raise CheckpointError(f"{path}: damaged checkpoint: meta is not a JSON object")
        for key, kind in (("dim", int), ("time", float), ("steps", int), ("num_particles", int)):
            v = out.get(key)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or \
                    (kind is int and not float(v).is_integer()) or not math.isfinite(v) or v < 0:
                raise CheckpointError(f"{path}: damaged checkpoint: attribute {key} = {v!r}")
        return out


def load_checkpoint(sim, path) -> dict:
    """Overwrites the state of `sim` (built from the same scene: same dimension, particle
    count, materials and colliders) with the checkpoint at `path`; returns its meta.
    Everything is read and checked first: on any error the simulation is unchanged."""
    path = os.fspath(path)
    a = read_checkpoint_meta(path)
    if int(a["dim"]) != sim.dim:
        raise CheckpointError(f"{path}: checkpoint is {int(a['dim'])}D, the simulation {sim.dim}D")
    n = int(a["num_particles"])
    if n != sim.num_particles:
        raise CheckpointError(f"{path}: checkpoint holds {n} particles, the simulation "
                              f"{sim.num_particles}: build it from the same scene and resolution")
    data = {}
    try:
        with _open(path) as f:
            g = f["particles"]
            for name in STATE_FIELDS:
                if name not in g and name in OPTIONAL_FIELDS:
                    data[name] = np.zeros(n)
                    continue
                if name not in g:
                    raise CheckpointError(f"{path}: damaged checkpoint: particles/{name} is missing")
                data[name] = g[name][()]
            centers = f["colliders/center"][()]
            radius = float(f.attrs.get("phase_field_laplacian_radius", 0.0))
            bound = float(f.attrs.get("step_bound", 0.0))
    except CheckpointError:
        raise
    except (OSError, RuntimeError, KeyError, ValueError, TypeError) as e:
        raise CheckpointError(f"{path}: damaged checkpoint ({type(e).__name__}: {e})") from None
    state = {"time": a["time"], "steps": a["steps"], "phase_field_laplacian_radius": radius,
             "step_bound": bound,
             "particles": data, "collider_centers": centers}
    # set_state checks shapes and dtypes, then the values (what the core must never see)
    # before changing anything.
    try:
        sim.set_state(state, check=lambda parts: _check_state_arrays(path, parts,
                                                                     len(sim.materials)))
    except CheckpointError:
        raise
    except ValueError as e:
        raise CheckpointError(f"{path}: {e}") from None
    return a["meta"]


def _check_state_arrays(path: str, d: dict, n_mat: int) -> None:
    """What the core must never see (a NaN position corrupts the neighbour grid)."""
    def bad(name, what, rows):
        rows = np.flatnonzero(rows)
        example = d[name][rows[0]]
        example = example.tolist() if hasattr(example, "tolist") else example
        raise CheckpointError(f"{path}: damaged checkpoint: particles/{name} {what} at "
                              f"{rows.size} particle(s), rows {rows[:5].tolist()} (e.g. "
                              f"{str(example)[:80]})")

    for f in _fields.CORE_FIELDS:
        name = f["name"]
        if name not in d or d[name].dtype.kind != "f":
            continue
        a = d[name].reshape(len(d[name]), -1)
        ok = np.isfinite(a).all(axis=1)
        if f["positive"]:
            ok &= (a > 0).all(axis=1)
        if not ok.all():
            bad(name, "is not finite and > 0" if f["positive"] else "is not finite", ~ok)
    m = d["material"]
    if m.size and (m.min() < 0 or m.max() >= n_mat):
        bad("material", f"is outside [0, {n_mat - 1}] (the simulation has {n_mat} materials)",
            (m < 0) | (m >= n_mat))
    ids = d["ids"]
    n = len(ids)
    if n and (ids.min() < 0 or ids.max() >= n):
        bad("ids", f"is outside [0, {n - 1}]", (ids < 0) | (ids >= n))
    if n:
        counts = np.bincount(ids, minlength=n)
        if counts.max() > 1:
            dup = int(np.flatnonzero(counts > 1)[0])
            raise CheckpointError(f"{path}: damaged checkpoint: particles/ids holds id {dup} "
                                  f"{int(counts[dup])} times (each id must appear once)")
