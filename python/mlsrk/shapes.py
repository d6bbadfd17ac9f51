"""Shapes to fill with particles, and lattice sampling of their interior (2D and 3D).

Every shape has ``dim`` (2 or 3), ``contains(points)``, ``signed_distance(points)``
(negative inside, lengths in the units of the coordinates) and ``bounds()``. Shapes are
closed sets: a point on the boundary is inside (signed distance 0).

- ``Box(lo, hi)``: axis-aligned box; a rectangle in 2D.
- ``Sphere(center, radius)``: a ball; a disk in 2D.
- ``Cylinder(center, radius, height, axis=2)``: in 3D a capped solid cylinder whose axis
  is the coordinate axis ``axis``, ``center`` the midpoint of that axis and ``height``
  its full length. In 2D the plane of the simulation is z = 0 and a cylinder standing
  along z cuts it in a disk: ``Cylinder(center, radius)`` with ``height=None`` and
  ``axis=2`` is exactly ``Sphere(center, radius)``; a height or another axis is refused.
- ``Union(a, b, ...)``, ``Intersection(a, b, ...)``, ``Difference(a, b)`` (a minus b).

``signed_distance`` is exact for Box, Sphere and Cylinder. For the combinations, min/max
of exact distances: the sign is always right; the value is exact outside a Union and
inside an Intersection or Difference, and elsewhere a lower bound on the true distance.

``sample(shape, spacing)`` returns particle positions on a cell-centered lattice and
their volumes ``spacing**dim``; see its docstring. Triangle meshes are not supported yet.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from . import _validate

__all__ = ["Shape", "Box", "Sphere", "Cylinder", "Union", "Intersection", "Difference",
           "sample", "MAX_LATTICE_POINTS"]

#: ``sample`` refuses lattices with more candidate points than this (a mistyped spacing
#: would otherwise exhaust memory); candidates are the lattice points of the bounding box.
MAX_LATTICE_POINTS = 10**9


# --------------------------------------------------------------------------- validation
# Kept local so that this module needs only numpy; messages name parameter, value, range.

def _number(name, value, allowed):
    """A finite real number; ``allowed`` (e.g. "> 0") is quoted when it is not one."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        raise ValueError(f"{name} must be a real number {allowed}, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite and {allowed}, got {value!r}")
    return v


def _positive(name, value):
    v = _number(name, value, "> 0")
    if not v > 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def _vector(name, value, dim=None):
    try:
        a = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of 2 or 3 numbers, got {value!r}") from None
    want = (dim,) if dim is not None else (2, 3)
    if a.ndim != 1 or a.shape[0] not in want:
        what = f"{dim} numbers" if dim is not None else "2 or 3 numbers (the dimension)"
        raise ValueError(f"{name} must be a sequence of {what}, got {value!r}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must have finite components, got {value!r}")
    a.setflags(write=False)
    return a


def _points(name, points, dim):
    a = np.asarray(points, dtype=np.float64)
    if a.ndim < 1 or a.shape[-1] != dim:
        raise ValueError(f"{name} must have shape (..., {dim}) for this {dim}D shape, "
                         f"got {a.shape}")
    return a


def _dim_of_all(name, shapes):
    if not shapes:
        raise ValueError(f"{name} needs at least one shape, got none")
    for i, s in enumerate(shapes):
        if not isinstance(s, Shape):
            raise ValueError(f"{name}: argument {i} must be a Shape, got {s!r}")
    dims = [s.dim for s in shapes]
    if len(set(dims)) != 1:
        raise ValueError(f"{name}: all shapes must have the same dim, got dims {dims}")
    return dims[0]


# --------------------------------------------------------------------------- shapes

class Shape:
    """Base class. Subclasses define ``dim``, ``signed_distance``, ``bounds`` and may
    override ``contains`` with an exact test."""

    dim: int

    def signed_distance(self, points) -> np.ndarray:
        """Signed distance to the boundary, negative inside; shape ``points.shape[:-1]``."""
        raise NotImplementedError

    def contains(self, points) -> np.ndarray:
        """True where a point is inside or on the boundary; shape ``points.shape[:-1]``."""
        return self.signed_distance(points) <= 0.0

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounding box ``(lo, hi)``, each of length ``dim``."""
        raise NotImplementedError


class Box(Shape):
    """Axis-aligned box ``lo <= x <= hi`` (a rectangle in 2D); ``dim = len(lo)``."""

    def __init__(self, lo, hi):
        self.lo = _vector("lo", lo)
        self.dim = len(self.lo)
        self.hi = _vector("hi", hi, self.dim)
        bad = np.flatnonzero(~(self.lo < self.hi))
        if bad.size:
            raise ValueError(f"lo < hi must hold componentwise, got lo={self.lo.tolist()}, "
                             f"hi={self.hi.tolist()} (violated on axis {int(bad[0])})")

    def contains(self, points):
        p = _points("points", points, self.dim)
        return np.all((p >= self.lo) & (p <= self.hi), axis=-1)

    def signed_distance(self, points):
        p = _points("points", points, self.dim)
        center, half = 0.5 * (self.lo + self.hi), 0.5 * (self.hi - self.lo)
        q = np.abs(p - center) - half          # per-axis distance outside each slab
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
        inside = np.minimum(np.max(q, axis=-1), 0.0)
        return outside + inside

    def bounds(self):
        return self.lo.copy(), self.hi.copy()

    def __repr__(self):
        return f"Box(lo={self.lo.tolist()}, hi={self.hi.tolist()})"


class Sphere(Shape):
    """Ball ``|x - center| <= radius``: a disk in 2D, a sphere in 3D; ``dim = len(center)``."""

    def __init__(self, center, radius):
        self.center = _vector("center", center)
        self.dim = len(self.center)
        self.radius = _positive("radius", radius)

    def contains(self, points):
        p = _points("points", points, self.dim)
        return np.sum((p - self.center) ** 2, axis=-1) <= self.radius ** 2

    def signed_distance(self, points):
        p = _points("points", points, self.dim)
        return np.linalg.norm(p - self.center, axis=-1) - self.radius

    def bounds(self):
        return self.center - self.radius, self.center + self.radius

    def __repr__(self):
        return f"Sphere(center={self.center.tolist()}, radius={self.radius!r})"


class Cylinder(Shape):
    """Capped solid cylinder.

    3D: ``center`` (3,) is the midpoint of the axis, ``radius`` > 0 the radius,
    ``height`` > 0 the full length along the coordinate axis ``axis`` (0, 1 or 2).
    2D: the simulation plane is z = 0 and the cylinder stands along z (``axis=2``), so
    its section is the disk of ``radius`` around ``center`` (2,); ``height`` must be
    None and the shape equals ``Sphere(center, radius)``.
    """

    def __init__(self, center, radius, height=None, axis=2):
        self.center = _vector("center", center)
        self.dim = len(self.center)
        self.radius = _positive("radius", radius)
        if isinstance(axis, bool) or not isinstance(axis, (numbers.Integral, np.integer)):
            raise ValueError(f"axis must be 0, 1 or 2, got {axis!r}")
        self.axis = int(axis)
        if self.dim == 2:
            if height is not None:
                raise ValueError(
                    f"height must be None for a 2D Cylinder (its section by the plane z = 0 "
                    f"is a disk of the given radius), got {height!r}")
            if self.axis != 2:
                raise ValueError(f"axis must be 2 (out of the plane) for a 2D Cylinder, "
                                 f"got {axis!r}")
            self.height = None
        else:
            if self.axis not in (0, 1, 2):
                raise ValueError(f"axis must be 0, 1 or 2, got {axis!r}")
            if height is None:
                raise ValueError("height must be given (> 0) for a 3D Cylinder, got None")
            self.height = _positive("height", height)

    def _radial_axial(self, p):
        d = p - self.center
        if self.dim == 2:
            return np.linalg.norm(d, axis=-1), None
        along = d[..., self.axis]
        perp = np.delete(d, self.axis, axis=-1)
        return np.linalg.norm(perp, axis=-1), np.abs(along)

    def contains(self, points):
        p = _points("points", points, self.dim)
        rho, z = self._radial_axial(p)
        inside = rho <= self.radius
        return inside if z is None else inside & (z <= 0.5 * self.height)

    def signed_distance(self, points):
        p = _points("points", points, self.dim)
        rho, z = self._radial_axial(p)
        dr = rho - self.radius
        if z is None:
            return dr
        dz = z - 0.5 * self.height
        # Exact distance to the capped cylinder: a 2D box in the (rho, z) half-plane.
        return np.minimum(np.maximum(dr, dz), 0.0) + np.hypot(np.maximum(dr, 0.0),
                                                               np.maximum(dz, 0.0))

    def bounds(self):
        half = np.full(self.dim, self.radius)
        if self.dim == 3:
            half[self.axis] = 0.5 * self.height
        return self.center - half, self.center + half

    def __repr__(self):
        if self.dim == 2:
            return f"Cylinder(center={self.center.tolist()}, radius={self.radius!r})"
        return (f"Cylinder(center={self.center.tolist()}, radius={self.radius!r}, "
                f"height={self.height!r}, axis={self.axis})")


class Union(Shape):
    """Points inside any of the shapes. Signed distance min(d_i): exact outside."""

    def __init__(self, *shapes):
        self.dim = _dim_of_all("Union", shapes)
        self.shapes = tuple(shapes)

    def contains(self, points):
        p = _points("points", points, self.dim)
        return np.logical_or.reduce([s.contains(p) for s in self.shapes])

    def signed_distance(self, points):
        p = _points("points", points, self.dim)
        return np.minimum.reduce([s.signed_distance(p) for s in self.shapes])

    def bounds(self):
        b = [s.bounds() for s in self.shapes]
        return np.min([lo for lo, _ in b], axis=0), np.max([hi for _, hi in b], axis=0)

    def __repr__(self):
        return f"Union({', '.join(map(repr, self.shapes))})"


class Intersection(Shape):
    """Points inside all of the shapes. Signed distance max(d_i): exact inside.
    ``bounds()`` may be empty (lo > hi on some axis) when the bounding boxes are disjoint."""

    def __init__(self, *shapes):
        self.dim = _dim_of_all("Intersection", shapes)
        self.shapes = tuple(shapes)

    def contains(self, points):
        p = _points("points", points, self.dim)
        return np.logical_and.reduce([s.contains(p) for s in self.shapes])

    def signed_distance(self, points):
        p = _points("points", points, self.dim)
        return np.maximum.reduce([s.signed_distance(p) for s in self.shapes])

    def bounds(self):
        b = [s.bounds() for s in self.shapes]
        return np.max([lo for lo, _ in b], axis=0), np.min([hi for _, hi in b], axis=0)

    def __repr__(self):
        return f"Intersection({', '.join(map(repr, self.shapes))})"


class Difference(Shape):
    """Points inside ``a`` and not strictly inside ``b`` (b's boundary stays in, so the
    result is closed). Signed distance max(d_a, -d_b): exact inside. Bounds are a's."""

    def __init__(self, a, b):
        self.dim = _dim_of_all("Difference", (a, b))
        self.a, self.b = a, b

    def contains(self, points):
        p = _points("points", points, self.dim)
        return self.a.contains(p) & (self.b.signed_distance(p) >= 0.0)

    def signed_distance(self, points):
        p = _points("points", points, self.dim)
        return np.maximum(self.a.signed_distance(p), -self.b.signed_distance(p))

    def bounds(self):
        return self.a.bounds()

    def __repr__(self):
        return f"Difference({self.a!r}, {self.b!r})"


# --------------------------------------------------------------------------- sampling

def sample(shape, spacing, *, jitter=0.0, seed=0, origin=None):
    """Particles on a regular lattice filling ``shape``.

    The lattice has cells of side ``spacing`` (length, > 0) with a corner at ``origin``
    (``dim`` numbers; default: the shape's lower bound ``shape.bounds()[0]``); its points
    are the cell centers ``origin + (i + 1/2) * spacing``, i integer on each axis (negative
    too when ``origin`` is above parts of the shape). The points with
    ``shape.contains(point)`` are kept, in lexicographic order of i (last axis fastest).
    Example: ``Box([0, 0], [1, 1])`` with spacing 0.1 gives the 100 points
    0.05, 0.15, ..., 0.95 on each axis. A point exactly on the boundary is inside; when
    an extent is a half-integer multiple of ``spacing`` rounding of the centers decides.

    ``jitter`` in [0, 0.5): after selection each point moves by an independent uniform
    offset in [-jitter*spacing, jitter*spacing] on each axis, drawn from
    ``numpy.random.default_rng(seed)`` (``seed`` an integer >= 0), so the result is
    deterministic for a seed. The selection, the count and the volumes do not depend on
    the jitter; a point stays inside its own lattice cell, so near a curved boundary it
    may end up to ``jitter*spacing`` per axis outside the shape (a box aligned with the
    lattice keeps every point strictly inside).

    Returns ``(positions, volumes)``: float64 arrays of shape (n, dim) and (n,), every
    volume ``spacing**dim`` (the lattice cell). Raises ValueError when no lattice point
    lies inside the shape, or when the bounding box holds more than
    ``MAX_LATTICE_POINTS`` candidates.
    """
    if not isinstance(shape, Shape):
        raise ValueError(f"shape must be an mlsrk.shapes.Shape, got {shape!r}")
    h = _positive("spacing", spacing)
    j = _number("jitter", jitter, "in [0, 0.5)")
    if not 0.0 <= j < 0.5:
        raise ValueError(f"jitter must be in [0, 0.5), got {jitter!r}")
    if isinstance(seed, bool) or not isinstance(seed, (numbers.Integral, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    dim = shape.dim
    lo, hi = (np.asarray(b, dtype=np.float64) for b in shape.bounds())
    o = lo.copy() if origin is None else _vector("origin", origin, dim)

    # Index range per axis whose centers can lie in [lo, hi]; one extra index each side
    # absorbs rounding, the contains() test makes the final decision.
    i_lo = np.floor((lo - o) / h - 0.5).astype(np.int64)
    i_hi = np.ceil((hi - o) / h - 0.5).astype(np.int64)
    counts = np.maximum(i_hi - i_lo + 1, 0)
    total = int(np.prod(counts.astype(object)))
    if total > MAX_LATTICE_POINTS:
        raise ValueError(f"spacing={spacing!r} gives {total} lattice points in the bounding "
                         f"box of {shape!r}, more than MAX_LATTICE_POINTS="
                         f"{MAX_LATTICE_POINTS}; use a larger spacing")
    axes = [o[k] + (np.arange(i_lo[k], i_hi[k] + 1) + 0.5) * h for k in range(dim)]

    # Test the lattice one slab of the first axis at a time to bound memory.
    per_slab = int(np.prod(counts[1:])) if dim > 1 else 1
    slabs = max(1, min(len(axes[0]), 4_000_000 // max(per_slab, 1)))
    kept = []
    for start in range(0, len(axes[0]), slabs):
        grid = np.meshgrid(axes[0][start:start + slabs], *axes[1:], indexing="ij")
        pts = np.stack([g.ravel() for g in grid], axis=-1)
        kept.append(pts[shape.contains(pts)])
    positions = np.concatenate(kept, axis=0) if kept else np.zeros((0, dim))
    if positions.shape[0] == 0:
        raise ValueError(f"no lattice point of spacing={spacing!r} lies inside {shape!r}; "
                         f"use a smaller spacing (or another origin)")
    if j > 0.0:
        rng = np.random.default_rng(int(seed))
        positions = positions + rng.uniform(-j * h, j * h, size=positions.shape)
    volumes = np.full(positions.shape[0], h ** dim)
    return np.ascontiguousarray(positions, dtype=np.float64), volumes


# A misspelt keyword names the allowed ones (_validate.checked_keywords).
for _cls in (Box, Sphere, Cylinder, Union, Intersection, Difference):
    _cls.__init__ = _validate.checked_keywords(_cls.__init__)
del _cls
