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


def surface_pressure(cols: Columns, body: np.ndarray, others: np.ndarray, weight: np.ndarray) -> float:
    """Median over the columns of `body` (row indices) of the contiguous weight per area
    (`weight`, per row) of the rows `others` stacked on its top."""
    if others.size == 0:
        return 0.0
    top = {}
    for k, z in zip(cols.key[body], cols.height[body]):
        top[k] = max(top.get(k, -np.inf), z)
    order = others[np.argsort(cols.height[others], kind="stable")]
    stacks = {}
    for r in order:
        k = cols.key[r]
        if k in top and cols.height[r] > top[k]:
            stacks.setdefault(k, []).append(r)
    loads = []
    for k, z_top in top.items():
        load, prev = 0.0, z_top
        for r in stacks.get(k, ()):
            if cols.height[r] - prev > _CONTIGUOUS * cols.h:
                break
            load += weight[r]
            prev = cols.height[r]
        loads.append(load)
    return float(np.median(loads))


def settling(cols: Columns, body: np.ndarray, below: np.ndarray, moved: np.ndarray) -> float:
    """Median over the columns of `body` of how far (along −g) the row just beneath its
    bottom has moved (`moved`, per row), among the rows `below` in contact (within 1.5
    spacings): a layer follows the compression of the one it rests on."""
    if below.size == 0:
        return 0.0
    bottom = {}
    for k, z in zip(cols.key[body], cols.height[body]):
        bottom[k] = min(bottom.get(k, np.inf), z)
    best = {}
    for r in below:
        k = cols.key[r]
        z = cols.height[r]
        if k in bottom and z < bottom[k] and bottom[k] - z <= _CONTIGUOUS * cols.h:
            if k not in best or z > cols.height[best[k]]:
                best[k] = r
    shifts = [moved[r] for r in best.values()]
    return float(np.median(shifts)) if shifts else 0.0
