"""Particle rows of a distributed run (docs/distributed.md): every state field of the
core's table (mlsrk.fields.STATE_FIELDS) packed into one float64 matrix, one row per
particle, and the all-to-all exchange of such rows between processes (halo copies and
migrating particles use the same exchange).

Integer fields (material, kinematic, ids) travel as float64: exact below 2**53."""

from __future__ import annotations

import numpy as np

from . import fields as _fields

__all__ = ["RowLayout", "exchange_rows"]


class RowLayout:
    """Where each state field sits in a packed row, read from a core solver's views."""

    def __init__(self, solver):
        self.names = tuple(_fields.STATE_FIELDS)
        self.shapes, self.dtypes, self.slices = {}, {}, {}
        at = 0
        for name in self.names:
            v = getattr(solver, name)
            self.shapes[name] = v.shape[1:]
            self.dtypes[name] = v.dtype
            width = int(np.prod(v.shape[1:], dtype=int))
            self.slices[name] = slice(at, at + width)
            at += width
        self.width = at

    def pack(self, state: dict, rows=None) -> np.ndarray:
        """state: name -> array (n, ...); rows: an index or mask selecting particles."""
        n = len(state["ids"]) if rows is None else len(np.arange(len(state["ids"]))[rows])
        out = np.empty((n, self.width))
        for name in self.names:
            a = state[name] if rows is None else state[name][rows]
            sl = self.slices[name]
            out[:, sl] = a.reshape(n, sl.stop - sl.start)
        return out

    def unpack(self, packed: np.ndarray) -> dict:
        n = len(packed)
        return {name: np.ascontiguousarray(packed[:, self.slices[name]]).astype(
                    self.dtypes[name], copy=False).reshape((n,) + self.shapes[name])
                for name in self.names}

    def pack_from(self, solver, rows: np.ndarray) -> np.ndarray:
        """Rows `rows` (storage indices) of a solver's fields, packed."""
        out = np.empty((len(rows), self.width))
        for name in self.names:
            sl = self.slices[name]
            out[:, sl] = getattr(solver, name)[rows].reshape(len(rows), sl.stop - sl.start)
        return out

    def take_from(self, solver, rows: np.ndarray) -> dict:
        """Rows `rows` of a solver's fields as a state dict (copies)."""
        return {name: getattr(solver, name)[rows] for name in self.names}

    def append(self, solver, packed: np.ndarray) -> None:
        """Appends the packed rows to the solver's particles."""
        if len(packed) == 0:
            return
        n0 = int(solver.size)
        solver.resize_particles(n0 + len(packed))
        for name, a in self.unpack(packed).items():
            getattr(solver, name)[n0:] = a

    def read(self, solver, rows: slice | None = None) -> dict:
        """A copy of the solver's state fields (rows: a slice of storage rows)."""
        rows = slice(None) if rows is None else rows
        return {name: np.array(getattr(solver, name)[rows]) for name in self.names}

    def write(self, solver, state: dict) -> None:
        """Makes the solver hold exactly the particles of `state` (in its order)."""
        n = len(state["ids"])
        if solver.size != n:
            solver.resize_particles(n)
        for name in self.names:
            getattr(solver, name)[...] = state[name]

    def write_packed(self, solver, packed: np.ndarray) -> None:
        """Makes the solver hold exactly the packed rows (one strided copy per field)."""
        if solver.size != len(packed):
            solver.resize_particles(len(packed))
        self.write_rows(solver, 0, packed)

    def write_rows(self, solver, start: int, packed: np.ndarray) -> None:
        """Overwrites the solver's rows [start, start + len(packed)) with the packed rows
        (the particle count and the other rows unchanged; one strided copy per field)."""
        n = len(packed)
        for name in self.names:
            sl = self.slices[name]
            # (the matrix views are column-major per particle: assign in their own shape,
            # a reshape of such a view would be a copy)
            getattr(solver, name)[start:start + n] = packed[:, sl].reshape((n,) + self.shapes[name])

    @staticmethod
    def concat(parts: list) -> dict:
        return {name: np.concatenate([p[name] for p in parts]) for name in parts[0]}

    @staticmethod
    def take(state: dict, rows) -> dict:
        return {name: a[rows] for name, a in state.items()}


def exchange_rows(comm, blocks: list) -> np.ndarray:
    """All-to-all: blocks[r] (a float64 matrix of rows, width W) goes to rank r; returns
    the rows received from every rank, in rank order, as one matrix."""
    from mpi4py import MPI

    size = comm.Get_size()
    width = blocks[0].shape[1]
    send_counts = np.array([b.shape[0] * width for b in blocks], dtype=np.int64)
    recv_counts = np.empty(size, dtype=np.int64)
    comm.Alltoall(send_counts, recv_counts)
    send = np.ascontiguousarray(np.concatenate(blocks)) if size else np.empty((0, width))
    recv = np.empty((int(recv_counts.sum()) // width, width))
    sdispl = np.concatenate([[0], np.cumsum(send_counts)[:-1]])
    rdispl = np.concatenate([[0], np.cumsum(recv_counts)[:-1]])
    comm.Alltoallv([send, (send_counts, sdispl), MPI.DOUBLE],
                   [recv, (recv_counts, rdispl), MPI.DOUBLE])
    return recv
