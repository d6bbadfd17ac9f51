"""The spatial partition of a distributed run (docs/distributed.md): P slabs along one
axis, cut at the particle-count quantiles of a global histogram (so rebalancing costs one
allreduce of a histogram, whatever the particle count), and the halo zone of each slab,
the particles within `depth` of it along the axis (periodic axes wrap).

Slabs are the simplest partition that is exact with a thick halo; recursive coordinate
bisection (the same quantile cut applied per axis, recursively) is what 10³ processes
would need (docs/distributed.md, projection)."""

from __future__ import annotations

import numpy as np

__all__ = ["Slabs"]

BINS = 1 << 14


class Slabs:
    def __init__(self, axis: int, cuts: np.ndarray, lo: float, hi: float, periodic: bool):
        self.axis = axis
        self.cuts = np.asarray(cuts, dtype=np.float64)  # P + 1 boundaries, cuts[0] = lo, cuts[P] = hi
        self.lo, self.hi, self.periodic = lo, hi, periodic

    @property
    def size(self) -> int:
        return len(self.cuts) - 1

    @staticmethod
    def balanced(comm, x_axis: np.ndarray, axis: int, lo: float, hi: float, periodic: bool,
                 weights=None) -> "Slabs":
        """Cuts at the count quantiles of the particles' coordinates along `axis`. lo/hi:
        the domain's extent along it (±inf for an open domain: the particles' own extent,
        reduced over the processes, is used)."""
        from mpi4py import MPI

        size = comm.Get_size()
        if not (np.isfinite(lo) and np.isfinite(hi)) or not periodic:
            ext = np.array([np.min(x_axis, initial=np.inf), -np.max(x_axis, initial=-np.inf)])
            comm.Allreduce(MPI.IN_PLACE, ext, op=MPI.MIN)
            lo, hi = float(ext[0]), float(-ext[1])
            pad = 1e-9 * max(abs(lo), abs(hi), 1.0)
            lo, hi = lo - pad, hi + pad
        hist, edges = np.histogram(x_axis, bins=BINS, range=(lo, hi))
        hist = hist.astype(np.int64)
        comm.Allreduce(MPI.IN_PLACE, hist, op=MPI.SUM)
        cum = np.concatenate([[0], np.cumsum(hist)])
        total = cum[-1]
        targets = total * np.arange(1, size) / size
        inner = np.interp(targets, cum, edges) if total else np.linspace(lo, hi, size + 1)[1:-1]
        cuts = np.concatenate([[lo], inner, [hi]])
        if not periodic:
            cuts[0], cuts[-1] = -np.inf, np.inf
        return Slabs(axis, cuts, lo, hi, periodic)

    def owner(self, x: np.ndarray) -> np.ndarray:
        """The slab (rank) holding each position (n, d)."""
        c = x[:, self.axis]
        r = np.searchsorted(self.cuts[1:-1], c, side="right")
        return r.astype(np.int64)

    def halo_mask(self, x: np.ndarray, rank: int, depth: float) -> np.ndarray:
        """Particles at positions x outside slab `rank` but within `depth` of it along the
        axis (wrapping on a periodic axis)."""
        c = x[:, self.axis]
        a, b = self.cuts[rank], self.cuts[rank + 1]
        if not self.periodic:
            return ((c >= a - depth) & (c < a)) | ((c >= b) & (c < b + depth))
        L = self.hi - self.lo
        below = np.mod(a - c, L)   # distance from c up to a
        above = np.mod(c - b, L)   # distance from b up to c
        inside = np.mod(c - a, L) < (b - a)
        return ~inside & ((below <= depth) | (above < depth))
