"""MLSRK shape functions N_i(x) and gradients ∇N_i(x) at arbitrary points (docs/design.md §1)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _core, _validate


@dataclass(frozen=True)
class ShapeFunctions:
    """Shape functions in CSR form: row q holds the particles inside the support of
    point q. ``values[s]`` is N_i(x_q) and ``gradients[s]`` is ∇N_i(x_q) for
    ``i = indices[s]``, ``offsets[q] <= s < offsets[q+1]``. ``guarded[q]`` is true where
    the conditioning guard regularized a degenerate neighborhood."""

    offsets: np.ndarray
    indices: np.ndarray
    values: np.ndarray
    gradients: np.ndarray
    guarded: np.ndarray

    @property
    def num_points(self) -> int:
        return len(self.offsets) - 1

    def row_of(self) -> np.ndarray:
        """The evaluation point of every stored entry (length nnz)."""
        return np.repeat(np.arange(self.num_points), np.diff(self.offsets))

    def interpolate(self, field: np.ndarray) -> np.ndarray:
        """u^h(x_q) = Σ_i N_i(x_q) u_i for a per-particle field of shape (n,) or (n, m).
        Points with an empty row (no particle in their support) get 0."""
        f = np.asarray(field, dtype=np.float64)
        contrib = self.values.reshape((-1,) + (1,) * (f.ndim - 1)) * f[self.indices]
        return self._row_sums(contrib)

    def gradient(self, field: np.ndarray) -> np.ndarray:
        """∇u^h(x_q) = Σ_i u_i ∇N_i(x_q) for a scalar per-particle field; shape (points, d)."""
        f = np.asarray(field, dtype=np.float64)
        return self._row_sums(self.gradients * f[self.indices][:, None])

    def _row_sums(self, contrib: np.ndarray) -> np.ndarray:
        out = np.zeros((self.num_points,) + contrib.shape[1:])
        np.add.at(out, self.row_of(), contrib)
        return out


def shape_functions(points, positions, volumes, a, regularization=1e-3, *, guard=1e-3,
                    box=None, periodic=None) -> ShapeFunctions:
    """Evaluate the MLSRK shape functions of a particle set at arbitrary points.

    points: (m, d) evaluation points; positions: (n, d) particle positions (d = 2 or 3);
    volumes: (n,) particle volumes (> 0) or one number; a: kernel scale (length, > 0),
    support |x_i − x|_k < 2a; regularization: ε ≥ 0 of the moment matrix (docs/design.md §1),
    0 gives exact linear consistency; guard: ≥ 0, extra regularization that ramps in only
    where a neighborhood is degenerate (collinear, coplanar, isolated), 0 disables it;
    box: ((lo...), (hi...)) and periodic: d booleans, for periodic axes.

    A point with no particle inside its support gets an empty row.
    """
    pos = _validate.points("positions", positions)
    d = pos.shape[1]
    pts = _validate.points("points", points, d)
    vol = _validate.volumes("volumes", volumes, len(pos))
    a = _validate.positive("a", a)
    eps = _validate.positive("regularization", regularization, allow_zero=True)
    guard = _validate.positive("guard", guard, allow_zero=True)
    lo, hi, per = _box_arguments(box, periodic, d, 2.0 * a)
    fn = _core.shape_functions_2d if d == 2 else _core.shape_functions_3d
    r = fn(pts, pos, vol, a, eps, guard, lo, hi, per)
    return ShapeFunctions(r["offsets"], r["indices"], r["values"], r["gradients"],
                          r["guarded"].astype(bool))


def _box_arguments(box, periodic, d, cell):
    if periodic is None or not any(periodic):
        return [], [], []
    per = [bool(p) for p in periodic]
    if len(per) != d:
        raise ValueError(f"periodic must have {d} entries, got {len(per)}")
    if box is None:
        raise ValueError("box=(lo, hi) is required when an axis is periodic")
    lo = [float(v) for v in box[0]]
    hi = [float(v) for v in box[1]]
    if len(lo) != d or len(hi) != d:
        raise ValueError(f"box must be ((lo x {d}), (hi x {d})), got {box!r}")
    for k in range(d):
        if per[k] and not hi[k] - lo[k] >= 3 * cell:
            raise ValueError(f"periodic axis {k}: box length {hi[k] - lo[k]} must be >= 6a = {3 * cell}")
    return lo, hi, per
