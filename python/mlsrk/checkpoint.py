"""Checkpoints: the complete evolving state of a Simulation in one HDF5 file.

The scene description (materials, colliders' shapes and contact, solver options) is fixed
and rebuilt from the scene; a checkpoint holds exactly what evolves — every per-particle
array the solver keeps, in storage order (the order decides summation order, so keeping
it makes a resumed run bit-identical at the same thread count), the time, the step count
(it schedules storage reordering) and the colliders' positions. Layout::

    /                attrs format="mlsrk-checkpoint", format_version, dim, time, steps,
                     num_particles, mlsrk_version, plus the caller's `meta` (JSON)
    /particles/NAME  one dataset per field of STATE_FIELDS
    /colliders/center   (colliders, dim)

Files are written to a temporary name and renamed, so a crash never leaves a torn
checkpoint."""

from __future__ import annotations

import json
import os

import h5py
import numpy as np

__all__ = ["STATE_FIELDS", "save_checkpoint", "load_checkpoint", "read_checkpoint_meta"]

FORMAT = "mlsrk-checkpoint"
FORMAT_VERSION = 1

#: Per-particle solver arrays saved and restored (names of the core's views).
STATE_FIELDS = ("positions", "velocities", "volumes", "rest_volumes", "masses", "F", "stress",
                "velocity_gradient", "material", "kinematic", "ids", "plastic_J", "mixing_J",
                "concentrations")


def save_checkpoint(sim, path, meta: dict | None = None) -> str:
    """Writes the state of `sim` to `path` (atomically); `meta` (JSON-able dict) is stored
    with it and returned by load_checkpoint/read_checkpoint_meta."""
    path = os.fspath(path)
    tmp = path + ".tmp"
    s = sim._solver
    with h5py.File(tmp, "w") as f:
        f.attrs["format"] = FORMAT
        f.attrs["format_version"] = np.int64(FORMAT_VERSION)
        f.attrs["dim"] = np.int64(sim.dim)
        f.attrs["time"] = np.float64(s.time)
        f.attrs["steps"] = np.int64(s.steps)
        f.attrs["num_particles"] = np.int64(s.size)
        f.attrs["mlsrk_version"] = __import__("mlsrk").__version__
        f.attrs["meta"] = json.dumps(meta or {})
        # The phase field's stability estimate decides its substeps: part of the state.
        f.attrs["phase_field_laplacian_radius"] = np.float64(s.phase_field_laplacian_radius)
        g = f.create_group("particles")
        for name in STATE_FIELDS:
            g.create_dataset(name, data=np.array(getattr(s, name)))
        n_col = len(sim._colliders)
        centers = np.array([np.asarray(s.collider(k).center) for k in range(n_col)],
                           dtype=np.float64).reshape(n_col, sim.dim)
        f.create_group("colliders").create_dataset("center", data=centers)
    os.replace(tmp, path)
    return path


def read_checkpoint_meta(path) -> dict:
    """The attributes of a checkpoint (time, steps, ...) and its `meta` dict under 'meta'."""
    with h5py.File(os.fspath(path), "r") as f:
        if f.attrs.get("format") != FORMAT:
            raise ValueError(f"{os.fspath(path)!r} is not an mlsrk checkpoint")
        out = {k: (v.item() if hasattr(v, "item") else v) for k, v in f.attrs.items()
               if k != "meta"}
        out["meta"] = json.loads(f.attrs["meta"])
        return out


def load_checkpoint(sim, path) -> dict:
    """Overwrites the state of `sim` (built from the same scene: same dimension, particle
    count, materials and colliders) with the checkpoint at `path`; returns its meta."""
    path = os.fspath(path)
    s = sim._solver
    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != FORMAT:
            raise ValueError(f"{path!r} is not an mlsrk checkpoint (format attribute)")
        if int(f.attrs["dim"]) != sim.dim:
            raise ValueError(f"checkpoint {path!r} is {int(f.attrs['dim'])}D, the simulation "
                             f"{sim.dim}D")
        n = int(f.attrs["num_particles"])
        if n != s.size:
            raise ValueError(f"checkpoint {path!r} holds {n} particles, the simulation {s.size}: "
                             f"build it from the same scene and resolution")
        g = f["particles"]
        n_mat = len(sim.materials)
        for name in STATE_FIELDS:
            view = getattr(s, name)
            data = g[name][()]
            if data.shape != view.shape or data.dtype != view.dtype:
                raise ValueError(f"checkpoint {path!r}: particles/{name} has shape {data.shape} "
                                 f"{data.dtype}, the simulation {view.shape} {view.dtype}")
            if name == "material" and data.size and int(data.max()) >= n_mat:
                raise ValueError(f"checkpoint {path!r} uses material {int(data.max())}, the "
                                 f"simulation has {n_mat} materials")
            view[...] = data
        centers = f["colliders/center"][()]
        if len(centers) != len(sim._colliders):
            raise ValueError(f"checkpoint {path!r} has {len(centers)} colliders, the "
                             f"simulation {len(sim._colliders)}")
        for k, c in enumerate(centers):
            col = s.collider(k)
            col.center = c
            s.set_collider(k, col)
        s.set_time(float(f.attrs["time"]))
        s.set_steps(int(f.attrs["steps"]))
        sim._sync_phase_field()
        s.phase_field_laplacian_radius = float(f.attrs.get("phase_field_laplacian_radius", 0.0))
        meta = json.loads(f.attrs["meta"])
    return meta
