"""Shapes and lattice sampling (mlsrk.shapes): counts, volumes, distances, jitter, errors."""

import math
from fractions import Fraction

import numpy as np
import pytest

from mlsrk.shapes import (Box, Cylinder, Difference, Intersection, Sphere, Union, sample,
                          MAX_LATTICE_POINTS)


# ------------------------------------------------------------------ box counts (exact)

def lattice_count_1d(lo, hi, h, o):
    """#{i integer : lo <= o + (i + 1/2) h <= hi}, in exact rational arithmetic."""
    lo, hi, h, o = (Fraction(x) for x in (lo, hi, h, o))
    first = math.ceil((lo - o) / h - Fraction(1, 2))
    last = math.floor((hi - o) / h - Fraction(1, 2))
    return max(0, last - first + 1)


BOX_CASES = [  # lo, hi, spacing, origin (None: the box's lo); no half-integer extents
    (("0", "0"), ("1", "1"), "0.1", None),
    (("-0.3", "0", "0.1"), ("0.7", "0.5", "0.4"), "0.05", None),
    (("0", "0"), ("1", "0.77"), "0.1", None),
    (("0", "0", "0"), ("0.93", "0.41", "0.26"), "0.07", None),
    (("0", "0"), ("1", "1"), "0.1", ("0.02", "-0.03")),
    (("-1", "-2", "0.5"), ("1", "0.3", "1.7"), "0.125", ("0.01", "0.2", "-7")),
]


@pytest.mark.parametrize("lo,hi,h,origin", BOX_CASES)
def test_box_count_equals_analytic(lo, hi, h, origin):
    box = Box([float(x) for x in lo], [float(x) for x in hi])
    o = origin if origin is not None else lo
    pos, vol = sample(box, float(h), origin=None if origin is None else [float(x) for x in o])
    want = np.prod([lattice_count_1d(a, b, h, c) for a, b, c in zip(lo, hi, o)])
    print(f"box {lo}-{hi} h={h} origin={origin}: {len(pos)} points, analytic {want}")
    assert len(pos) == want
    assert pos.shape == (want, len(lo)) and pos.dtype == np.float64
    np.testing.assert_array_equal(vol, np.full(want, float(h) ** len(lo)))
    assert np.all(box.contains(pos))
    # Points are cell centers of the lattice anchored at the origin.
    frac = (pos - np.array([float(x) for x in o])) / float(h) - 0.5
    np.testing.assert_allclose(frac, np.round(frac), atol=1e-9)


def test_unit_square_example_from_docs():
    pos, vol = sample(Box([0, 0], [1, 1]), 0.1)
    assert len(pos) == 100
    centers = 0.05 + 0.1 * np.arange(10)
    np.testing.assert_allclose(np.unique(np.round(pos[:, 0], 12)), centers, atol=1e-12)
    np.testing.assert_allclose(np.unique(np.round(pos[:, 1], 12)), centers, atol=1e-12)
    assert math.isclose(vol.sum(), 1.0, rel_tol=1e-12)


# ------------------------------------------------------------------ curved shapes: volumes

def boundary_measure(kind, R, H):
    """Perimeter (2D) or surface area (3D)."""
    return {"disk": 2 * math.pi * R, "ball": 4 * math.pi * R ** 2,
            "cyl": 2 * math.pi * R * H + 2 * math.pi * R ** 2}[kind]


CURVED = [
    ("disk", lambda: Sphere([0.3, -0.2], 0.7), math.pi * 0.49),
    ("disk", lambda: Cylinder([0.3, -0.2], 0.7), math.pi * 0.49),  # 2D cylinder = disk
    ("ball", lambda: Sphere([0.1, 0.2, 0.3], 0.7), 4 / 3 * math.pi * 0.343),
    ("cyl", lambda: Cylinder([0.1, 0.2, 0.3], 0.7, 1.1, axis=0), math.pi * 0.49 * 1.1),
    ("cyl", lambda: Cylinder([0.1, 0.2, 0.3], 0.7, 1.1, axis=1), math.pi * 0.49 * 1.1),
    ("cyl", lambda: Cylinder([0.1, 0.2, 0.3], 0.7, 1.1, axis=2), math.pi * 0.49 * 1.1),
]


@pytest.mark.parametrize("kind,make,exact", CURVED, ids=lambda x: x if isinstance(x, str) else "")
def test_volume_sum_approximates_analytic(kind, make, exact):
    """Only cells cut by the boundary can be misclassified. Tolerance: half a layer of
    cells over the boundary, |sum V - V| <= A h / 2 (A perimeter or area), which is the
    worst case of a flat face between two lattice planes and shrinks linearly with h."""
    shape = make()
    rel = []
    for h in (0.7 / 6, 0.7 / 12, 0.7 / 24):
        _, vol = sample(shape, h)
        err = abs(vol.sum() - exact)
        tol = 0.5 * boundary_measure(kind, 0.7, 1.1) * h
        print(f"{shape!r} h={h:.4f}: sum V={vol.sum():.6f} exact={exact:.6f} "
              f"err={err:.2e} tol={tol:.2e}")
        assert err <= tol
        rel.append(err / exact)
    assert rel[-1] < 0.01  # and 1% at 24 cells per radius


def test_cylinder_2d_is_the_disk():
    pos_c, vol_c = sample(Cylinder([0.1, 0.2], 0.5), 0.03)
    pos_s, vol_s = sample(Sphere([0.1, 0.2], 0.5), 0.03)
    np.testing.assert_array_equal(pos_c, pos_s)
    np.testing.assert_array_equal(vol_c, vol_s)
    q = np.random.default_rng(1).uniform(-1, 1, (200, 2))
    np.testing.assert_array_equal(Cylinder([0.1, 0.2], 0.5).signed_distance(q),
                                  Sphere([0.1, 0.2], 0.5).signed_distance(q))


def test_union_difference_volume():
    a, b = Box([0, 0, 0], [1, 1, 1]), Sphere([1, 1, 1], 0.5)
    h = 1 / 40
    _, vu = sample(Union(a, b), h)
    _, vd = sample(Difference(a, b), h)
    _, vi = sample(Intersection(a, b), h)
    ball = 4 / 3 * math.pi * 0.125
    tol = 0.5 * (boundary_measure("ball", 0.5, 0) / 8 + 3) * h  # octant + cube faces
    print(f"union {vu.sum():.5f} vs {1 + ball * 7 / 8:.5f}; difference {vd.sum():.5f} vs "
          f"{1 - ball / 8:.5f}; intersection {vi.sum():.5f} vs {ball / 8:.5f}; tol {tol:.2e}")
    assert abs(vu.sum() - (1 + ball * 7 / 8)) <= tol
    assert abs(vd.sum() - (1 - ball / 8)) <= tol
    assert abs(vi.sum() - ball / 8) <= tol
    # Union and difference partition the lattice of the union's bounding box.
    assert math.isclose(vd.sum() + sample(b, h, origin=[0, 0, 0])[1].sum(), vu.sum(),
                        rel_tol=1e-12)


# ------------------------------------------------------------------ signed distances

def test_signed_distance_analytic_values():
    box = Box([0, 0, 0], [2, 1, 4])
    pts = [[1, 0.5, 2], [0.1, 0.5, 2], [3, 0.5, 2], [3, 2, 2], [3, 2, 6], [1, 0.5, -0.5]]
    want = [-0.5, -0.1, 1.0, math.sqrt(2), math.sqrt(6), 0.5]
    np.testing.assert_allclose(box.signed_distance(pts), want, rtol=0, atol=1e-14)

    ball = Sphere([1, 2, 3], 2)
    np.testing.assert_allclose(ball.signed_distance([[1, 2, 3], [1, 2, 6], [4, 6, 3]]),
                               [-2, 1, 3], atol=1e-14)
    disk = Sphere([1, 2], 0.5)
    np.testing.assert_allclose(disk.signed_distance([[1, 2.25], [4, 6]]), [-0.25, 4.5],
                               atol=1e-14)

    cyl = Cylinder([0, 0, 0], 1.0, 2.0, axis=1)  # axis y, |y| <= 1, x^2 + z^2 <= 1
    pts = [[0, 0, 0],        # center: nearest are the side (1) and caps (1)
           [0.5, 0.2, 0],    # inside, side nearer: -0.5
           [0, 0.9, 0.3],    # inside, cap nearer: -0.1
           [3, 0.0, 0],      # outside the side: 2
           [0, 4, 0.5],      # above the cap: 3
           [0, 5, 4],        # beyond the rim: hypot(3, 4) = 5
           [0.6, -1.0, 0.8]]  # on the rim circle: 0
    np.testing.assert_allclose(cyl.signed_distance(pts), [-1, -0.5, -0.1, 2, 3, 5, 0],
                               atol=1e-14)


def box_boundary(lo, hi, n):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    d, out = len(lo), []
    for k in range(d):
        others = [np.linspace(lo[j], hi[j], n) for j in range(d) if j != k]
        grid = np.stack([g.ravel() for g in np.meshgrid(*others, indexing="ij")], -1)
        for side in (lo[k], hi[k]):
            out.append(np.insert(grid, k, side, axis=1))
    return np.concatenate(out)


def sphere_boundary(c, r, n):
    c = np.asarray(c, float)
    if len(c) == 2:
        t = np.linspace(0, 2 * np.pi, n, endpoint=False)
        return c + r * np.stack([np.cos(t), np.sin(t)], -1)
    i = np.arange(n) + 0.5  # Fibonacci sphere
    z = 1 - 2 * i / n
    t = np.pi * (1 + 5 ** 0.5) * i
    s = np.sqrt(1 - z * z)
    return c + r * np.stack([s * np.cos(t), s * np.sin(t), z], -1)


def cylinder_boundary(c, r, height, axis, n):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    z = np.linspace(-height / 2, height / 2, n)
    T, Z = np.meshgrid(t, z, indexing="ij")
    side = np.stack([r * np.cos(T).ravel(), r * np.sin(T).ravel(), Z.ravel()], -1)
    g = np.linspace(-r, r, n)
    X, Y = np.meshgrid(g, g, indexing="ij")
    inside = X ** 2 + Y ** 2 <= r * r
    disk = np.concatenate([np.stack([X[inside], Y[inside]], -1),
                           r * np.stack([np.cos(t), np.sin(t)], -1)])
    caps = [np.insert(disk, 2, s, axis=1) for s in (-height / 2, height / 2)]
    local = np.concatenate([side] + caps)       # axis along local z
    order = {0: [2, 0, 1], 1: [1, 2, 0], 2: [0, 1, 2]}[axis]
    return np.asarray(c, float) + local[:, order]


BRUTE = [  # shape, dense boundary sample, its tolerance (bounds the gap between samples)
    (Box([0, 0], [2, 1]), box_boundary([0, 0], [2, 1], 2001), 2e-3),
    (Box([-1, 0, 0], [1, 1, 0.5]), box_boundary([-1, 0, 0], [1, 1, 0.5], 101), 2e-2),
    (Sphere([0.2, 0.1], 0.8), sphere_boundary([0.2, 0.1], 0.8, 20000), 1e-3),
    (Sphere([0.2, 0.1, 0], 0.8), sphere_boundary([0.2, 0.1, 0], 0.8, 100000), 1e-2),
    (Cylinder([0, 0.1, 0.2], 0.6, 1.5, axis=0),
     cylinder_boundary([0, 0.1, 0.2], 0.6, 1.5, 0, 300), 2e-2),
    (Cylinder([0, 0.1, 0.2], 0.6, 1.5, axis=2),
     cylinder_boundary([0, 0.1, 0.2], 0.6, 1.5, 2, 300), 2e-2),
]


@pytest.mark.parametrize("shape,boundary,tol", BRUTE,
                         ids=["box2", "box3", "disk", "ball", "cylinder_x", "cylinder_z"])
def test_signed_distance_against_brute_force(shape, boundary, tol):
    """|signed distance| equals the distance to a dense sample of the boundary (an
    independent computation) within the sample's gap; the sign matches contains()."""
    lo, hi = shape.bounds()
    q = np.random.default_rng(7).uniform(lo - 0.5, hi + 0.5, (300, shape.dim))
    sd = shape.signed_distance(q)
    brute = np.array([np.min(np.linalg.norm(boundary - p, axis=1)) for p in q])
    worst = np.max(np.abs(np.abs(sd) - brute))
    print(f"{shape!r}: max | |sd| - brute | = {worst:.2e} (tol {tol:.0e})")
    assert worst <= tol
    assert np.all(np.abs(sd) <= brute + 1e-12)  # the samples lie on the boundary
    inside = shape.contains(q)
    assert np.all(inside[sd < 0]) and not np.any(inside[sd > 0])


def test_combinations_signed_distance():
    a, b = Sphere([0, 0], 1), Sphere([3, 0], 1)
    q = np.random.default_rng(3).uniform(-3, 6, (500, 2))
    u, i, d = Union(a, b), Intersection(a, Sphere([1, 0], 1)), Difference(a, Sphere([1, 0], 1))
    np.testing.assert_array_equal(u.signed_distance(q),
                                  np.minimum(a.signed_distance(q), b.signed_distance(q)))
    for s in (u, i, d):  # the sign agrees with contains()
        sd = s.signed_distance(q)
        assert np.array_equal(s.contains(q)[np.abs(sd) > 1e-12], sd[np.abs(sd) > 1e-12] < 0)
    # Exact outside a union of disjoint disks: distance to the nearer disk.
    np.testing.assert_allclose(u.signed_distance([[1.5, 0], [-2, 0]]), [0.5, 1.0], atol=1e-14)
    np.testing.assert_array_equal(u.bounds()[0], [-1, -1])
    np.testing.assert_array_equal(u.bounds()[1], [4, 1])


# ------------------------------------------------------------------ jitter

@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("jitter", [0.1, 0.49])
def test_jitter_bounds_and_determinism(dim, jitter):
    shape = Sphere(np.zeros(dim), 0.5) if dim == 2 else Cylinder(np.zeros(3), 0.5, 0.8)
    h = 0.05
    base, vol0 = sample(shape, h)
    a, vol_a = sample(shape, h, jitter=jitter, seed=11)
    b, _ = sample(shape, h, jitter=jitter, seed=11)
    c, _ = sample(shape, h, jitter=jitter, seed=12)
    assert a.shape == base.shape
    np.testing.assert_array_equal(vol_a, vol0)  # selection and volumes ignore the jitter
    offset = np.abs(a - base)
    print(f"dim {dim} jitter {jitter}: max offset {offset.max() / h:.4f} h")
    assert np.all(offset <= jitter * h * (1 + 1e-12))
    assert offset.max() > 0.95 * jitter * h  # the whole range is used
    assert a.tobytes() == b.tobytes()          # same seed: same bits
    assert not np.array_equal(a, c)            # another seed: other points


def test_jitter_keeps_aligned_box_inside():
    box = Box([0, 0, 0], [1, 0.5, 0.25])
    pos, _ = sample(box, 0.05, jitter=0.49, seed=3)
    assert np.all(box.signed_distance(pos) < 0)


def test_jitter_zero_is_the_lattice_for_any_seed():
    box = Box([0, 0], [1, 1])
    np.testing.assert_array_equal(sample(box, 0.1, seed=0)[0], sample(box, 0.1, seed=5)[0])


# ------------------------------------------------------------------ bad arguments

box2 = Box([0, 0], [1, 1])

BAD = [
    (lambda: Box([0, 0], [1, 0]), "lo < hi", "axis 1"),
    (lambda: Box([0, 0], [1, 1, 1]), "hi", "[1, 1, 1]"),
    (lambda: Box([0], [1]), "lo", "[0]"),
    (lambda: Box([0, np.inf], [1, 1]), "lo", "inf"),
    (lambda: Sphere([0, 0], 0), "radius", "0"),
    (lambda: Sphere([0, 0], -1.5), "radius", "-1.5"),
    (lambda: Sphere([0, np.nan], 1), "center", "nan"),
    (lambda: Sphere([0, 0], "big"), "radius", "big"),
    (lambda: Cylinder([0, 0, 0], 1), "height", "None"),
    (lambda: Cylinder([0, 0, 0], 1, -2), "height", "-2"),
    (lambda: Cylinder([0, 0, 0], 0, 2), "radius", "0"),
    (lambda: Cylinder([0, 0, 0], 1, 2, axis=3), "axis", "3"),
    (lambda: Cylinder([0, 0], 1, 2), "height", "2"),
    (lambda: Cylinder([0, 0], 1, axis=0), "axis", "0"),
    (lambda: Union(box2, Sphere([0, 0, 0], 1)), "dim", "[2, 3]"),
    (lambda: Difference(box2, 3), "Shape", "3"),
    (lambda: Union(), "at least one", "none"),
    (lambda: sample(box2, 0), "spacing", "0"),
    (lambda: sample(box2, -0.1), "spacing", "-0.1"),
    (lambda: sample(box2, float("nan")), "spacing", "> 0, got nan"),
    (lambda: sample(box2, 0.1, jitter=0.5), "jitter", "0.5"),
    (lambda: sample(box2, 0.1, jitter=-0.1), "jitter", "-0.1"),
    (lambda: sample(box2, 0.1, jitter=float("nan")), "jitter", "[0, 0.5), got nan"),
    (lambda: sample(box2, 0.1, seed=-1), "seed", "-1"),
    (lambda: sample(box2, 0.1, seed=1.5), "seed", "1.5"),
    (lambda: sample(box2, 0.1, origin=[0, 0, 0]), "origin", "[0, 0, 0]"),
    (lambda: sample(box2, 10.0), "spacing", "10.0"),
    (lambda: sample(Box([0, 0, 0], [1, 1, 1]), 1e-4), "spacing", "MAX_LATTICE_POINTS"),
    (lambda: sample("box", 0.1), "shape", "box"),
    (lambda: box2.contains(np.zeros((4, 3))), "points", "(4, 3)"),
    (lambda: Sphere([0, 0, 0], 1).signed_distance(np.zeros(2)), "points", "(2,)"),
]


@pytest.mark.parametrize("call,name,value", BAD, ids=[f"{n}={v}" for _, n, v in BAD])
def test_bad_arguments_raise_valueerror_naming_them(call, name, value):
    with pytest.raises(ValueError) as e:
        call()
    msg = str(e.value)
    print(msg)
    assert name in msg and value in msg


def test_limit_constant_is_large():
    assert MAX_LATTICE_POINTS >= 10**8
