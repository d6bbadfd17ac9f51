"""MLSRK shape functions (docs/design.md §1) checked against their defining properties.

Identities: Σ N_i = 1 and Σ ∇N_i = 0 (any ε); Σ N_i x_i = x and Σ ∇N_i ⊗ x_i = I (ε = 0).
Other references: finite differences of N in the evaluation point, explicit ghost copies
for periodic boxes, convergence rates for a smooth field, bit-identity across thread
counts, ValueErrors naming the parameter for bad input. Tolerances are relative to the
natural scale (a for offsets, 1/a for gradients, max |x| for absolute positions): about
1e-13 to 1e-12 (cond(M) × ulp) at interior points, looser where a test says why.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import mlsrk
from mlsrk import _core

DIMS = [2, 3]
ULP = np.finfo(float).eps


# ----------------------------------------------------------------------------- helpers


def lattice(d, m, dx=1.0, jitter=0.0, seed=0, origin=0.0):
    """m^d points of a lattice with spacing dx, each jittered by up to ±jitter·dx."""
    rng = np.random.default_rng(seed)
    g = np.stack(np.meshgrid(*[np.arange(m, dtype=float)] * d, indexing="ij"), -1).reshape(-1, d)
    return origin + dx * (g + rng.uniform(-jitter, jitter, g.shape))


def particle_set(kind, d, seed=0):
    """(positions, volumes, a, interior_lo, interior_hi) of a named particle set. Sets
    are placed away from the origin so that Σ N_i x_i = x is not only a statement about
    offsets. Interior points are at least 2a from the cloud's boundary."""
    m = 14 if d == 2 else 11
    dx = 0.25
    origin = 3.0
    if kind == "regular":
        x, a = lattice(d, m, dx, 0.0, seed, origin), 1.0 * dx
    elif kind == "jittered":
        x, a = lattice(d, m, dx, 0.3, seed, origin), 1.0 * dx
    elif kind == "random":
        # Uniform random points have voids and clusters; a = 1.5 Δx keeps every interior
        # neighborhood well conditioned (the guard must not act for exact linearity).
        rng = np.random.default_rng(seed)
        x, a = origin + rng.uniform(-0.5 * dx, (m - 0.5) * dx, (m**d, d)), 1.5 * dx
    else:
        raise ValueError(kind)
    V = np.full(len(x), dx**d)
    return x, V, a, origin + 2.0 * a, origin + (m - 1) * dx - 2.0 * a


def row_sums(sf, per_entry):
    """Σ over each row of a per-entry array (handles empty rows, unlike reduceat)."""
    out = np.zeros((sf.num_points,) + per_entry.shape[1:])
    np.add.at(out, sf.row_of(), per_entry)
    return out


def identities(sf, points, positions, box_length=None):
    """Row sums of N, ∇N, N (x_i − x), ∇N ⊗ (x_i − x) with minimum-image offsets along
    the axes where box_length is finite."""
    off = positions[sf.indices] - points[sf.row_of()]
    if box_length is not None:
        L = np.asarray(box_length, dtype=float)
        wrap = np.isfinite(L)
        off[:, wrap] -= L[wrap] * np.round(off[:, wrap] / L[wrap])
    s0 = row_sums(sf, sf.values)
    g0 = row_sums(sf, sf.gradients)
    s1 = row_sums(sf, sf.values[:, None] * off)
    g1 = row_sums(sf, sf.gradients[:, :, None] * off[:, None, :])  # [q, k, l] = Σ ∂_k N x_l
    return s0, g0, s1, g1


def evaluation_points(d, lo, hi, n=60, seed=1):
    return np.random.default_rng(seed).uniform(lo, hi, (n, d))


def dense(sf, n_particles):
    """(points, particles) matrices of N and (points, particles, d) of ∇N."""
    N = np.zeros((sf.num_points, n_particles))
    G = np.zeros((sf.num_points, n_particles, sf.gradients.shape[1]))
    N[sf.row_of(), sf.indices] = sf.values
    G[sf.row_of(), sf.indices] = sf.gradients
    return N, G


def case(**kw):
    return ", ".join(f"{k}={v}" for k, v in kw.items())


# ------------------------------------------------------------------ constant consistency


@pytest.mark.parametrize("eps", [0.0, 1e-3, 1e-1])
@pytest.mark.parametrize("kind", ["regular", "jittered", "random"])
@pytest.mark.parametrize("d", DIMS)
def test_partition_of_unity(d, kind, eps):
    """Σ N = 1, Σ ∇N = 0 to round-off for any ε, everywhere in and around the cloud: the
    identity does not need a full support. Interior points (full support, cond(M) ~ 10)
    get a tight bound; points near or up to a outside the boundary, where cond(M) reaches
    ~1e4 at ε = 0, a bound ~100× looser."""
    x, V, a, lo, hi = particle_set(kind, d)
    points = np.vstack([x, evaluation_points(d, x.min(0) - a, x.max(0) + a, 300)])
    sf = mlsrk.shape_functions(points, x, V, a, eps)
    assert np.all(np.diff(sf.offsets) > 0)
    s0, g0, _, _ = identities(sf, points, x)
    err0 = np.abs(s0 - 1.0)
    err1 = np.abs(g0).max(axis=1) * a
    interior = np.all((points > lo) & (points < hi), axis=1)
    assert interior.sum() >= 20 and (~interior).sum() >= 20
    for where, rows, tol0, tol1 in (("interior", interior, 1e-13, 1e-12),
                                    ("boundary", ~interior, 1e-11, 1e-10)):
        c = case(d=d, kind=kind, eps=eps, where=where, guarded=int(sf.guarded[rows].sum()))
        assert err0[rows].max() < tol0, f"max |Σ N − 1| = {err0[rows].max():.3e} ({c})"
        assert err1[rows].max() < tol1, f"max |Σ ∇N| a = {err1[rows].max():.3e} ({c})"


# -------------------------------------------------------------------- linear consistency


@pytest.mark.parametrize("at", ["particles", "points"])
@pytest.mark.parametrize("kind", ["regular", "jittered", "random"])
@pytest.mark.parametrize("d", DIMS)
def test_linear_consistency(d, kind, at):
    """ε = 0: Σ N_i x_i = x and Σ ∇N_i ⊗ x_i = I to round-off at interior points."""
    x, V, a, lo, hi = particle_set(kind, d)
    if at == "particles":
        points = x[np.all((x > lo) & (x < hi), axis=1)]
        assert len(points) >= 8
    else:
        points = evaluation_points(d, lo, hi, 100)
    sf = mlsrk.shape_functions(points, x, V, a, 0.0)
    c = case(d=d, kind=kind, at=at)
    assert not sf.guarded.any(), f"guard acted on a healthy interior neighborhood ({c})"
    # Absolute coordinates: round-off scales with the coordinates' magnitude.
    scale = np.abs(x).max()
    s1_abs = row_sums(sf, sf.values[:, None] * x[sf.indices])
    g1_abs = row_sums(sf, sf.gradients[:, :, None] * x[sf.indices][:, None, :])
    err_x = np.abs(s1_abs - points).max() / scale
    err_i = np.abs(g1_abs - np.eye(d)).max() / (scale / a)
    assert err_x < 100 * ULP, f"max |Σ N x_i − x| / max|x| = {err_x:.3e} ({c})"
    assert err_i < 100 * ULP, f"max |Σ ∇N ⊗ x_i − I| a / max|x| = {err_i:.3e} ({c})"
    # Offsets from the evaluation point: round-off relative to a (a much tighter check).
    _, _, s1, g1 = identities(sf, points, x)
    err_r = np.abs(s1).max() / a
    err_g = np.abs(g1 - np.eye(d)).max()
    assert err_r < 1e-13, f"max |Σ N (x_i − x)| / a = {err_r:.3e} ({c})"
    assert err_g < 1e-12, f"max |Σ ∇N ⊗ (x_i − x) − I| = {err_g:.3e} ({c})"


@pytest.mark.parametrize("d", DIMS)
def test_regularization_breaks_linearity_only_slightly(d):
    """ε > 0 costs exact linear consistency, by an amount of order ε (docs/design.md §1 quotes
    2e-3 to 4e-3 for ε = 1e-3 on a jittered lattice); ε = 0 is exact."""
    x, V, a, lo, hi = particle_set("jittered", d)
    points = evaluation_points(d, lo, hi, 100)
    errs = {}
    for eps in (0.0, 1e-3):
        sf = mlsrk.shape_functions(points, x, V, a, eps)
        _, _, _, g1 = identities(sf, points, x)
        errs[eps] = np.abs(g1 - np.eye(d)).max()
    assert errs[0.0] < 1e-12, errs
    assert 1e-4 < errs[1e-3] < 2e-2, f"d={d}: Σ∇N⊗(x_i−x) − I at ε=1e-3: {errs[1e-3]:.3e}"


# ----------------------------------------------------------- degenerate neighborhoods


def degenerate_set(shape, d, seed=0):
    """(positions, evaluation points) of an ill-shaped set: collinear (2D, 3D), coplanar
    (3D) or isolated particles; points on and off the line/plane and between particles."""
    rng = np.random.default_rng(seed)
    t = np.arange(10.0) * 0.8
    if shape == "collinear":
        direction = rng.normal(size=d)
        direction /= np.linalg.norm(direction)
        x = 1.0 + t[:, None] * direction
        normal = np.linalg.svd(direction[None, :])[2][-1]
        points = np.vstack([x, x[:-1] + 0.4 * direction, x[2:8] + 0.3 * normal])
    elif shape == "coplanar":
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        uv = lattice(2, 8, 0.8, 0.2, seed)
        x = 1.0 + uv @ q[:, :2].T
        points = np.vstack([x, x[:20] + 0.3 * q[:, 2], x[:20] + 0.35 * q[:, 0]])
    elif shape == "isolated":
        x = lattice(d, 3, 50.0, 0.1, seed)  # pairwise far beyond the support
        points = np.vstack([x, x + 0.7, x - rng.uniform(0, 1.5, x.shape)])
    else:
        raise ValueError(shape)
    return x, points


DEGENERATE = [(2, "collinear"), (3, "collinear"), (3, "coplanar"), (2, "isolated"), (3, "isolated")]


@pytest.mark.parametrize("eps", [0.0, 1e-3, 1e-1])
@pytest.mark.parametrize("d,shape", DEGENERATE)
def test_degenerate_sets_stay_finite(d, shape, eps):
    """Collinear, coplanar and isolated neighborhoods give finite N, ∇N for ε > 0 and, thanks
    to the conditioning guard, for ε = 0; Σ N = 1 and Σ ∇N = 0 still hold to round-off
    amplified by the conditioning (cond(M) ≈ 1/max(ε, guard); measured ≤ 7e-12 at ε = 0)."""
    x, points = degenerate_set(shape, d)
    guard = 1e-3
    sf = mlsrk.shape_functions(points, x, 1.0, 1.0, eps, guard=guard)
    c = case(d=d, shape=shape, eps=eps)
    assert np.all(np.isfinite(sf.values)) and np.all(np.isfinite(sf.gradients)), c
    assert np.all(np.diff(sf.offsets) > 0), c
    if eps == 0.0:
        assert sf.guarded.all(), f"guard must act on every degenerate neighborhood ({c})"
    s0, g0, _, _ = identities(sf, points, x)
    tol = 1e-13 / max(eps, guard)
    err0, err1 = np.abs(s0 - 1).max(), np.abs(g0).max()
    assert err0 < tol, f"max |Σ N − 1| = {err0:.3e} > {tol:.1e} ({c})"
    assert err1 < tol, f"max |Σ ∇N| = {err1:.3e} > {tol:.1e} ({c})"
    if shape == "isolated":
        # One particle in the support: N = 1 exactly up to round-off, ∇N = 0.
        assert np.all(np.diff(sf.offsets) == 1), c
        assert np.abs(sf.values - 1).max() < tol, c


# ------------------------------------------------------- gradient vs finite differences


def fd_sets(d):
    x, V, a, lo, hi = particle_set("jittered", d)
    yield "jittered interior", x, V, a, evaluation_points(d, lo, hi, 15), 0.0
    yield "jittered interior eps=1e-3", x, V, a, evaluation_points(d, lo, hi, 15), 1e-3
    # Boundary points: partial supports, the moment matrix is far from the interior one.
    yield "jittered boundary", x, V, a, evaluation_points(d, x.min(0) - 0.5 * a, x.min(0) + a, 15), 0.0
    # Thin sets (two rows in 2D, three in 3D) where the conditioning guard ramps in.
    line = np.arange(12.0)[:, None] * 0.9 * np.array([1.0, 0.5, 0.25][:d])
    thin = np.vstack([line] + [line + 0.02 * np.eye(d)[k] for k in range(1, d)])
    pts = line[3:8] + 0.37 * line[1] + 0.013 * np.eye(d)[1]
    yield "thin guarded", thin, np.ones(len(thin)), 1.0, pts, 0.0
    yield "thin guarded eps=1e-3", thin, np.ones(len(thin)), 1.0, pts, 1e-3


@pytest.mark.parametrize("d", DIMS)
def test_gradient_matches_finite_differences(d):
    """∇N_i(x) equals the finite difference of N_i in x: an independent check of ∂b,
    including where the conditioning guard acts (its x-dependence must be differentiated
    too). Five-point stencil, step h = 3e-4 a: error O(h⁴), but O(h²) where a neighbor
    sits within 2h of a kernel breakpoint (the third derivative of B jumps there), plus
    round-off/h; measured ≤ 3e-9 relative to max |∇N|."""
    for name, x, V, a, points, eps in fd_sets(d):
        sf = mlsrk.shape_functions(points, x, V, a, eps)
        _, G = dense(sf, len(x))
        h = 3e-4 * a
        fd = np.zeros_like(G)
        for k in range(d):
            e = np.zeros(d)
            e[k] = h

            def N(s):
                return dense(mlsrk.shape_functions(points + s * e, x, V, a, eps), len(x))[0]

            fd[:, :, k] = (-N(2) + 8 * N(1) - 8 * N(-1) + N(-2)) / (12 * h)
        err = np.abs(fd - G).max() / np.abs(G).max()
        c = case(d=d, set=name, guarded=int(sf.guarded.sum()), points=len(points))
        assert err < 1e-7, f"max |∇N − FD(N)| / max|∇N| = {err:.3e} ({c})"
        if name.startswith("thin"):
            assert sf.guarded.all(), c


# ------------------------------------------------------------------------- convergence


def convergence_errors(d, m, seed):
    """RMS errors of u^h and ∇u^h for u = sin(k·x) on a jittered lattice of spacing 1/m
    covering [0, 1]^d plus two layers, a = Δx, ε = 0, at random points in [0.2, 0.8]^d."""
    dx = 1.0 / m
    x = lattice(d, m + 5, dx, 0.25, seed, origin=-2.5 * dx)
    V = np.full(len(x), dx**d)
    k = 2 * np.pi * np.array([1.0, 0.7, 0.4][:d])
    points = np.random.default_rng(seed + 100).uniform(0.2, 0.8, (400, d))
    sf = mlsrk.shape_functions(points, x, V, dx, 0.0)
    u = np.sin(x @ k)
    err_u = np.sqrt(np.mean((sf.interpolate(u) - np.sin(points @ k)) ** 2))
    grad_exact = np.cos(points @ k)[:, None] * k
    err_g = np.sqrt(np.mean(np.sum((sf.gradient(u) - grad_exact) ** 2, axis=1))) / np.linalg.norm(k)
    return dx, err_u, err_g


@pytest.mark.parametrize("d", DIMS)
def test_convergence_rates(d):
    """Linear reproduction gives second-order interpolation and first-order (or better)
    gradients: least-squares slopes of log error vs log Δx over 4 resolutions."""
    ms = [8, 16, 32, 64] if d == 2 else [6, 10, 16, 24]
    rows = np.array([convergence_errors(d, m, seed=m) for m in ms])
    slope_u = np.polyfit(np.log(rows[:, 0]), np.log(rows[:, 1]), 1)[0]
    slope_g = np.polyfit(np.log(rows[:, 0]), np.log(rows[:, 2]), 1)[0]
    table = "\n".join(f"  dx={r[0]:.4f} err_u={r[1]:.3e} err_grad={r[2]:.3e}" for r in rows)
    assert slope_u >= 1.8, f"d={d}: interpolation slope {slope_u:.2f} < 1.8\n{table}"
    assert slope_g >= 0.9, f"d={d}: gradient slope {slope_g:.2f} < 0.9\n{table}"


# ---------------------------------------------------------------------------- periodic


@pytest.mark.parametrize("axes", ["all", "first"])
@pytest.mark.parametrize("d", DIMS)
def test_periodic_box(d, axes):
    """Near (and across) periodic faces the identities hold with minimum-image offsets, and
    N, ∇N equal those of an open computation with explicit ghost copies of the particles."""
    m = 10 if d == 2 else 7
    dx, a = 1.0, 1.0
    lo = np.full(d, -2.0)
    L = m * dx
    periodic = [True] * d if axes == "all" else [True] + [False] * (d - 1)
    x = lattice(d, m, dx, 0.3, seed=4, origin=lo + 0.5 * dx)
    per = np.array(periodic)
    x[:, per] = lo[per] + np.mod(x[:, per] - lo[per], L)
    V = np.full(len(x), dx**d)
    rng = np.random.default_rng(5)
    # Points within 2a of a periodic face, on both sides of it; interior on open axes.
    points = rng.uniform(lo + 2.5 * a, lo + L - 2.5 * a, (150, d))
    for k in np.flatnonzero(per):
        near = rng.uniform(-1.0, 2.0, len(points)) * a
        points[:, k] = np.where(rng.random(len(points)) < 0.5, lo[k] + near, lo[k] + L - near)
    box = (lo.tolist(), (lo + L).tolist())
    sf = mlsrk.shape_functions(points, x, V, a, 0.0, box=box, periodic=periodic)
    c = case(d=d, axes=axes)
    assert not sf.guarded.any(), c
    Ls = np.where(per, L, np.inf)
    s0, g0, s1, g1 = identities(sf, points, x, Ls)
    assert np.abs(s0 - 1).max() < 1e-13, c
    assert np.abs(g0).max() * a < 1e-12, c
    assert np.abs(s1).max() / a < 1e-13, c
    assert np.abs(g1 - np.eye(d)).max() < 1e-12, c

    # Reference: open set with ghost copies shifted by ±L along the periodic axes.
    shifts = [np.array(s) * L for s in itertools.product(*[(-1, 0, 1) if p else (0,) for p in periodic])]
    ghosts = np.vstack([x + s for s in shifts])
    owner = np.tile(np.arange(len(x)), len(shifts))
    ref = mlsrk.shape_functions(points, ghosts, np.tile(V, len(shifts)), a, 0.0)
    N, G = dense(sf, len(x))
    Nr = np.zeros_like(N)
    Gr = np.zeros_like(G)
    np.add.at(Nr, (ref.row_of(), owner[ref.indices]), ref.values)
    np.add.at(Gr, (ref.row_of(), owner[ref.indices]), ref.gradients)
    assert np.abs(N - Nr).max() < 1e-13, c
    assert np.abs(G - Gr).max() * a < 1e-12, c


# ------------------------------------------------------------------------ bad arguments


def _good(d=2):
    x = lattice(d, 8, 1.0, 0.2)
    return dict(points=x[:5].copy(), positions=x, volumes=np.ones(len(x)), a=1.0)


def _with(**changes):
    def make(d):
        kw = _good(d)
        for key, value in changes.items():
            kw[key] = value(kw, d) if callable(value) else value
        return kw
    return make


def _nan_at(key):
    def f(kw, d):
        v = kw[key].copy()
        v[2, 0] = np.nan
        return v
    return f


BAD = {
    "positions wrong width": (_with(positions=lambda kw, d: np.zeros((10, 4))), "positions"),
    "positions 1-D": (_with(positions=lambda kw, d: np.zeros(10)), "positions"),
    "points other dim": (_with(points=lambda kw, d: np.zeros((3, 5 - d))), "points"),
    "volumes wrong length": (_with(volumes=lambda kw, d: np.ones(len(kw["positions"]) + 1)), "volumes"),
    "volumes negative": (_with(volumes=lambda kw, d: -kw["volumes"]), "volumes"),
    "volumes zero": (_with(volumes=0.0), "volumes"),
    "volumes nan": (_with(volumes=np.nan), "volumes"),
    "a zero": (_with(a=0.0), "^a must"),
    "a negative": (_with(a=-1.0), "^a must"),
    "a nan": (_with(a=np.nan), "^a must"),
    "a not a number": (_with(a="big"), "^a must"),
    "positions nan": (_with(positions=_nan_at("positions")), "positions"),
    "positions inf": (_with(positions=lambda kw, d: kw["positions"] + np.r_[np.inf, np.zeros(d - 1)]), "positions"),
    "points nan": (_with(points=_nan_at("points")), "points"),
    "regularization negative": (_with(regularization=-1e-6), "regularization"),
    "regularization nan": (_with(regularization=np.nan), "regularization"),
    "guard negative": (_with(guard=-1.0), "guard"),
    "periodic without box": (_with(periodic=lambda kw, d: [True] * d), "box"),
    "periodic wrong length": (_with(periodic=[True] * 4, box=([0] * 4, [10] * 4)), "periodic"),
    "box wrong length": (_with(periodic=lambda kw, d: [True] * d, box=([0], [10])), "box"),
    "periodic box shorter than 6a": (
        _with(periodic=lambda kw, d: [True] * d, box=lambda kw, d: ([0.0] * d, [5.9] * d)), "box length"),
    "periodic box negative length": (
        _with(periodic=lambda kw, d: [True] * d, box=lambda kw, d: ([10.0] * d, [0.0] * d)), "box length"),
}


@pytest.mark.parametrize("name", list(BAD))
@pytest.mark.parametrize("d", DIMS)
def test_bad_arguments_raise_value_error(d, name):
    make, match = BAD[name]
    kw = make(d)
    with pytest.raises(ValueError, match=match):
        mlsrk.shape_functions(**kw)


@pytest.mark.parametrize("d", DIMS)
def test_core_checks_shapes(d):
    """The compiled entry points check shapes themselves and name the argument."""
    fn = _core.shape_functions_2d if d == 2 else _core.shape_functions_3d
    x = lattice(d, 6, 1.0)
    V = np.ones(len(x))
    with pytest.raises(ValueError, match="positions"):
        fn(x, np.zeros((len(x), d + 1)), V, 1.0, 0.0, 1e-3, [], [], [])
    with pytest.raises(ValueError, match="points"):
        fn(np.zeros((3, d + 1)), x, V, 1.0, 0.0, 1e-3, [], [], [])
    with pytest.raises(ValueError, match="volumes"):
        fn(x, x, V[:-1], 1.0, 0.0, 1e-3, [], [], [])
    with pytest.raises(ValueError, match="box_lo"):
        fn(x, x, V, 1.0, 0.0, 1e-3, [0.0], [10.0], [True] * d)


def test_set_num_threads_rejects_nonpositive():
    with pytest.raises(ValueError, match="n must be"):
        mlsrk.set_num_threads(0)


# ------------------------------------------------------------------------------ threads


@pytest.fixture
def restore_threads():
    n = mlsrk.get_num_threads()
    yield
    mlsrk.set_num_threads(n)


@pytest.mark.skipif(not _core.has_openmp, reason="core built without OpenMP")
@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("d", DIMS)
def test_bit_identical_for_1_and_2_threads(d, periodic, restore_threads):
    m = 40 if d == 2 else 14
    x = lattice(d, m, 1.0, 0.3, seed=9)
    x = np.vstack([x, -5.0 - np.arange(20.0)[:, None] * np.eye(d)[0] * 0.7])  # guarded strand
    if periodic:
        box, per = ([-6.0] + [-0.5] * (d - 1), [m - 0.5] * d), [True] * d
        x = np.mod(x - np.array(box[0]), np.array(box[1]) - np.array(box[0])) + np.array(box[0])
    else:
        box, per = None, None
    V = np.random.default_rng(1).uniform(0.8, 1.2, len(x))
    points = np.random.default_rng(2).uniform(-3, m + 2, (3000, d))
    nl = _core.neighbor_list_2d if d == 2 else _core.neighbor_list_3d
    results = []
    for threads in (1, 2):
        mlsrk.set_num_threads(threads)
        assert mlsrk.get_num_threads() == threads
        sf = mlsrk.shape_functions(points, x, V, 1.0, 0.0, box=box, periodic=per)
        lists = nl(x, 2.0, *(([], [], []) if box is None else (box[0], box[1], per)))
        results.append((sf, lists))
    (s1, l1), (s2, l2) = results
    c = case(d=d, periodic=periodic)
    for field in ("offsets", "indices", "values", "gradients", "guarded"):
        a1, a2 = getattr(s1, field), getattr(s2, field)
        assert a1.shape == a2.shape and a1.tobytes() == a2.tobytes(), f"{field} differs ({c})"
    assert all(u.tobytes() == v.tobytes() for u, v in zip(l1, l2)), f"neighbor lists differ ({c})"
    assert len(s1.values) > 0 and (periodic or s1.guarded.any()), c


# --------------------------------------------------------------------------- empty rows


def test_interpolate_with_empty_rows():
    """A point with no particle in its support has an empty row; its interpolant is 0."""
    x = lattice(2, 5, 1.0)
    points = np.array([[2.0, 2.0], [50.0, 50.0], [2.2, 2.1], [60.0, 0.0]])
    sf = mlsrk.shape_functions(points, x, 1.0, 1.0, 0.0)
    assert list(np.diff(sf.offsets) == 0) == [False, True, False, True]
    u = 2.0 * x[:, 0] + 1.0
    assert np.allclose(sf.interpolate(u), [5.0, 0.0, 5.4, 0.0])
    assert np.allclose(sf.gradient(u), [[2.0, 0.0], [0.0, 0.0], [2.0, 0.0], [0.0, 0.0]])
