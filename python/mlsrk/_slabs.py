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

    @staticmethod
    def best(comm, x: np.ndarray, lo, hi, periodic, depth: float, current: int | None = None) -> "Slabs":
        """The slabs, along the axis whose count-quantile cuts leave the fewest particles
        within `depth` of a cut (the halo; estimated from the same histograms, one
        allreduce for all axes). The current axis is kept unless another's halo is 10 %
        smaller, so that the axis does not flip back and forth."""
        from mpi4py import MPI

        d, size = x.shape[1], comm.Get_size()
        ext = np.concatenate([np.min(x, axis=0, initial=np.inf), -np.max(x, axis=0, initial=-np.inf)])
        comm.Allreduce(MPI.IN_PLACE, ext, op=MPI.MIN)
        ranges = []
        for k in range(d):
            if periodic[k]:
                ranges.append((float(lo[k]), float(hi[k])))
            else:
                a, b = float(ext[k]), float(-ext[d + k])
                if not a <= b:
                    a, b = 0.0, 1.0
                pad = 1e-9 * max(abs(a), abs(b), 1.0)
                ranges.append((a - pad, b + pad))
        hist = np.stack([np.histogram(x[:, k], bins=BINS, range=ranges[k])[0] for k in range(d)])
        hist = hist.astype(np.int64)
        comm.Allreduce(MPI.IN_PLACE, hist, op=MPI.SUM)
        best, halos = None, []
        for k in range(d):
            a, b = ranges[k]
            edges = np.linspace(a, b, BINS + 1)
            cum = np.concatenate([[0], np.cumsum(hist[k])])
            total = cum[-1]
            targets = total * np.arange(1, size) / size
            inner = np.interp(targets, cum, edges) if total else np.linspace(a, b, size + 1)[1:-1]
            cuts = np.concatenate([[a], inner, [b]])
            seams = list(inner) + ([a] if periodic[k] else [])
            halo = sum(np.interp(c + depth, edges, cum) - np.interp(c - depth, edges, cum)
                       for c in seams)
            if periodic[k]:  # the seam at lo also sees the particles just below hi
                halo += cum[-1] - np.interp(b - depth, edges, cum)
            if not periodic[k]:
                cuts[0], cuts[-1] = -np.inf, np.inf
            halos.append(halo)
            slabs = Slabs(k, cuts, a, b, bool(periodic[k]))
            if best is None or halo < halos[best.axis]:
                best = slabs
            if k == current:
                kept = slabs
        if current is not None and halos[current] <= 1.1 * halos[best.axis]:
            return kept
        return best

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
