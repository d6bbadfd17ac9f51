"""Colliders: obstacles given by a signed distance, static or moving with a prescribed
velocity, and the contact condition they impose (sticky, slip, separate; Coulomb
friction for slip and separate)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _core, _validate, shapes

CONTACTS = {"sticky": _core.Contact.Sticky, "slip": _core.Contact.Slip,
            "separate": _core.Contact.Separate}


@dataclass(frozen=True)
class Plane:
    """Half-space {x : (x − point)·normal < 0} is solid; `normal` points into the free side."""

    point: tuple
    normal: tuple

    def __post_init__(self):
        def vec(name, v):
            ok = not isinstance(v, (str, bytes)) and hasattr(v, "__len__") and len(v) in (2, 3) \
                and all(_validate._is_real(x) and np.isfinite(float(x)) for x in v)
            if not ok:
                raise ValueError(f"Plane: {name} must be 2 or 3 finite numbers (one per axis), "
                                 f"got {v!r}")
            return tuple(float(x) for x in v)

        point, normal = vec("point", self.point), vec("normal", self.normal)
        if len(point) != len(normal):
            raise ValueError(f"Plane: point and normal must have as many entries, got "
                             f"point={self.point!r}, normal={self.normal!r}")
        if not np.linalg.norm(normal) > 0:
            raise ValueError(f"Plane: normal must be non-zero, got {self.normal!r}")
        object.__setattr__(self, "point", point)
        object.__setattr__(self, "normal", normal)

    @property
    def dim(self) -> int:
        return len(self.point)


def contact_of(name: str, parameter: str = "contact"):
    try:
        return CONTACTS[name]
    except (KeyError, TypeError):
        raise ValueError(f"{parameter} must be one of {sorted(CONTACTS)}, got {name!r}") from None


def reference_point(shape) -> np.ndarray:
    """The point of `shape` the core moves (its collider's `center` at creation)."""
    if isinstance(shape, Plane):
        return np.asarray(shape.point, dtype=float)
    if isinstance(shape, shapes.Box):
        return 0.5 * (np.asarray(shape.lo, float) + np.asarray(shape.hi, float))
    return np.asarray(shape.center, dtype=float)


def solid_distance(shape, points, *, inside: bool = False) -> np.ndarray:
    """Signed distance of points to the solid part of a collider, negative in the solid:
    the half-space behind a Plane, the shape itself, or (inside=True, a container) the
    outside of the shape."""
    x = np.asarray(points, dtype=float)
    if isinstance(shape, Plane):
        n = np.asarray(shape.normal, dtype=float)
        d = (x - np.asarray(shape.point, dtype=float)) @ (n / np.linalg.norm(n))
    else:
        d = shape.signed_distance(x)
    return -d if inside else d


def to_core(shape, dim: int, *, contact: str, friction: float, velocity, inside: bool):
    """Translates a Plane or a Box/Sphere/Cylinder of mlsrk.shapes into a core collider."""
    c = _core.Collider2d() if dim == 2 else _core.Collider3d()
    if not isinstance(shape, (Plane, shapes.Box, shapes.Sphere, shapes.Cylinder)):
        raise ValueError(f"collider shape must be mlsrk.Plane, Box, Sphere or Cylinder, got "
                         f"{shape!r}")
    c.contact = contact_of(contact)
    c.friction = _validate.positive("friction", friction, allow_zero=True)
    c.inside_out = _validate.boolean("inside", inside)
    v = np.zeros(dim) if velocity is None else _validate.vector("velocity", velocity, dim)
    c.velocity = v
    if getattr(shape, "dim", dim) != dim:
        raise ValueError(f"collider is {shape.dim}D but the simulation is {dim}D")
    if isinstance(shape, Plane):
        n = np.asarray(shape.normal, dtype=float)
        c.shape = _core.ColliderShape.Plane
        c.center = np.asarray(shape.point, dtype=float)
        c.normal = n / np.linalg.norm(n)
    elif isinstance(shape, shapes.Box):
        lo, hi = np.asarray(shape.lo, float), np.asarray(shape.hi, float)
        c.shape = _core.ColliderShape.Box
        c.center = 0.5 * (lo + hi)
        c.half = 0.5 * (hi - lo)
    elif isinstance(shape, shapes.Sphere):
        c.shape = _core.ColliderShape.Sphere
        c.center = np.asarray(shape.center, dtype=float)
        c.radius = float(shape.radius)
    elif isinstance(shape, shapes.Cylinder):
        c.shape = _core.ColliderShape.Cylinder
        c.center = np.asarray(shape.center, dtype=float)
        c.radius = float(shape.radius)
        if dim == 3:
            c.half_height = 0.5 * float(shape.height)
            c.axis = int(shape.axis)
    else:
        raise ValueError(f"collider shape must be mlsrk.Plane, Box, Sphere or Cylinder, got "
                         f"{type(shape).__name__}")
    return c


def describe(shape, *, contact: str, friction: float, velocity, inside: bool) -> dict:
    """A JSON-able description of a collider (results files store it; pictures draw it)."""
    d = {"contact": contact, "friction": float(friction), "inside": bool(inside),
         "velocity": [0.0] * shape.dim if velocity is None else [float(v) for v in velocity]}
    if isinstance(shape, Plane):
        d.update(shape="plane", point=[float(v) for v in shape.point],
                 normal=[float(v) for v in shape.normal])
    elif isinstance(shape, shapes.Box):
        d.update(shape="box", lo=shape.lo.tolist(), hi=shape.hi.tolist())
    elif isinstance(shape, shapes.Sphere):
        d.update(shape="sphere", center=shape.center.tolist(), radius=float(shape.radius))
    elif isinstance(shape, shapes.Cylinder):
        d.update(shape="cylinder", center=shape.center.tolist(), radius=float(shape.radius),
                 height=shape.height, axis=shape.axis)
    else:
        d.update(shape=type(shape).__name__)
    return d


Plane.__init__ = _validate.checked_keywords(Plane.__init__)  # misspelt keywords name the allowed ones
