"""Layered fluids at rest (Simulation.set_hydrostatic): the weight of the fluid lying on a
body, and the settling of a body onto the compressed one beneath it.

Particles are binned into vertical columns one spacing wide (across gravity). In each
column of a body, the fluid above its top is summed while it is contiguous (no gap over
1.5 spacings: air, then a falling drop, is not overburden), each particle weighing
ρ |g| V0 per column area. The body's surface pressure is the median over its columns, so
that a layer covering the whole body is summed exactly and a drop over part of it is not
spread over the rest.
"""
import numpy as np

# A gap above this many spacings ends a column's contiguous stack.
_CONTIGUOUS = 1.5


class Columns:
    """Heights along −g and column keys for the particles x (n, d) at spacing h."""

    def __init__(self, x: np.ndarray, gravity, h: float):
        g = np.asarray(gravity, dtype=float)
        up = -g / np.linalg.norm(g)
        # rows 1.. of Vᵀ span the plane across gravity
        across = np.linalg.svd(up[None, :])[2][1:]
        self.h = h
        self.height = x @ up
        cells = np.floor(x @ across.T / h).astype(np.int64)
        _, self.key = np.unique(cells, axis=0, return_inverse=True)
        self.key = self.key.reshape(-1)
        self.count = int(self.key.max()) + 1 if self.key.size else 0


def surface_pressure(cols: Columns, body: np.ndarray, others: np.ndarray, weight: np.ndarray) -> float:
    """Median over the columns of `body` (row indices) of the contiguous weight per area
    (`weight`, per row) of the rows `others` stacked on its top."""
    if others.size == 0:
        return 0.0
    top = np.full(cols.count, -np.inf)
    np.maximum.at(top, cols.key[body], cols.height[body])
    above = others[cols.height[others] > top[cols.key[others]]]
    if above.size == 0:
        return 0.0
    # per column, bottom to top: the stack ends at the first gap over _CONTIGUOUS spacings
    above = above[np.lexsort((cols.height[above], cols.key[above]))]
    key, z = cols.key[above], cols.height[above]
    first = np.diff(key, prepend=-1) != 0
    below = np.where(first, top[key], np.r_[-np.inf, z[:-1]])
    breaks = np.cumsum(z - below > _CONTIGUOUS * cols.h)
    starts, column = np.flatnonzero(first), np.cumsum(first) - 1
    kept = breaks == np.r_[0, breaks][starts][column]  # no break since the column's first row
    load = np.bincount(key[kept], weights=weight[above][kept], minlength=cols.count)
    return float(np.median(load[np.unique(cols.key[body])]))


def settling(cols: Columns, body: np.ndarray, below: np.ndarray, moved: np.ndarray) -> float:
    """Median over the columns of `body` of how far (along −g) the row just beneath its
    bottom has moved (`moved`, per row), among the rows `below` in contact (within 1.5
    spacings): a layer follows the compression of the one it rests on."""
    if below.size == 0:
        return 0.0
    bottom = np.full(cols.count, np.inf)
    np.minimum.at(bottom, cols.key[body], cols.height[body])
    gap = bottom[cols.key[below]] - cols.height[below]
    near = below[(gap > 0) & (gap <= _CONTIGUOUS * cols.h)]
    if near.size == 0:
        return 0.0
    near = near[np.lexsort((cols.height[near], cols.key[near]))]
    last = np.diff(cols.key[near], append=-1) != 0  # the highest per column
    return float(np.median(moved[near[last]]))
