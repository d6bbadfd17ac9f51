"""Closed triangle meshes (OBJ/STL) fill like the analytic shapes they describe."""

import numpy as np
import pytest

from mlsrk import Box, Sphere, sample
from mlsrk.mesh import Mesh, read_obj, read_stl
from mlsrk.scene_file import SceneError, parse_scene

LO, HI = np.array([0.1, 0.2, 0.3]), np.array([0.4, 0.4, 0.4])
QUADS = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]


def cube_mesh(lo=LO, hi=HI):
    v = np.array([[hi[0] if i & 4 else lo[0], hi[1] if i & 2 else lo[1], hi[2] if i & 1 else lo[2]]
                  for i in range(8)])
    t = [(a, b, c) for a, b, c, d in QUADS] + [(a, c, d) for a, b, c, d in QUADS]
    return v, np.array(t)


def write_obj(path, v, t, quads=False):
    with open(path, "w") as f:
        f.write("# cube\n")
        for p in v:
            f.write(f"v {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}\n")
        if quads:  # polygons and v/vt/vn references
            for q in QUADS:
                f.write("f " + " ".join(f"{i + 1}/1/1" for i in q) + "\n")
        else:
            for tri in t:
                f.write("f " + " ".join(str(i - len(v)) for i in tri) + "\n")  # negative indices


def write_stl(path, v, t, binary):
    tris = v[t]
    if binary:
        rec = np.zeros(len(t), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
        rec["v"] = tris
        with open(path, "wb") as f:
            f.write(b"\0" * 80 + np.uint32(len(t)).tobytes() + rec.tobytes())
    else:
        with open(path, "w") as f:
            f.write("solid cube\n")
            for tri in tris:
                f.write("facet normal 0 0 0\nouter loop\n")
                for p in tri:
                    f.write(f"vertex {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}\n")
                f.write("endloop\nendfacet\n")
            f.write("endsolid cube\n")


@pytest.mark.parametrize("h", [0.05, 0.02, 0.0333, 0.01])
def test_cube_mesh_fills_like_box(h):
    m = Mesh(*cube_mesh())
    x_mesh, _ = sample(m, h)
    x_box, _ = sample(Box(LO, HI), h)
    print(h, len(x_mesh), len(x_box))
    assert len(x_mesh) == len(x_box)
    np.testing.assert_array_equal(x_mesh, x_box)


@pytest.mark.parametrize("fmt", ["obj", "obj_quads", "stl_ascii", "stl_binary"])
def test_mesh_files_fill_like_box(tmp_path, fmt):
    # float32 STL: use coordinates exact in float32 so the box is the same.
    lo, hi = np.array([0.125, 0.25, 0.5]), np.array([0.5, 0.5, 0.625])
    v, t = cube_mesh(lo, hi)
    p = tmp_path / ("cube.obj" if fmt.startswith("obj") else "cube.stl")
    if fmt.startswith("obj"):
        write_obj(p, v, t, quads=fmt == "obj_quads")
    else:
        write_stl(p, v, t, binary=fmt == "stl_binary")
    m = Mesh.load(p)
    assert len(m.triangles) == 12
    assert len(sample(m, 0.025)[0]) == len(sample(Box(lo, hi), 0.025)[0])


def icosphere(n):
    t = (1 + 5 ** 0.5) / 2
    v = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t],
         [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]
    f = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
         [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
         [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    v = [np.array(p) / np.linalg.norm(p) for p in v]
    for _ in range(n):
        cache, nf = {}, []

        def mid(a, b):
            k = (min(a, b), max(a, b))
            if k not in cache:
                p = v[a] + v[b]
                v.append(p / np.linalg.norm(p))
                cache[k] = len(v) - 1
            return cache[k]
        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            nf += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        f = nf
    return np.array(v), np.array(f)


def test_sphere_mesh_inside_test_matches_sphere():
    """Points off the surface by more than the polygon's sagitta are classified as the
    exact sphere does (the icosphere is inscribed: sagitta ≈ r·(1 − cos(edge/2r)))."""
    v, f = icosphere(3)
    r = 0.3
    m = Mesh(v * r, f)
    rng = np.random.default_rng(1)
    x = rng.uniform(-0.4, 0.4, (20000, 3))
    d = np.linalg.norm(x, axis=1) - r
    sag = r * 0.01
    far = np.abs(d) > sag
    np.testing.assert_array_equal(m.contains(x)[far], (d < 0)[far])


def test_open_mesh_is_refused():
    v, t = cube_mesh()
    with pytest.raises(ValueError, match="not closed: 1 boundary edges|not closed"):
        Mesh(v, t[:-1])


def test_mesh_body_in_scene_file(tmp_path):
    v, t = cube_mesh(np.zeros(3), np.full(3, 0.2))
    write_obj(tmp_path / "cube.obj", v, t)
    text = f"""
dim = 3
spacing = 0.05
end_time = 0.1
[domain]
lo = [0, 0, 0]
hi = [1, 1, 1]
[materials.jelly]
type = "NeoHookean"
density = 1000.0
youngs_modulus = 1e5
poisson_ratio = 0.3
[[bodies]]
material = "jelly"
shape = "mesh"
file = "cube.obj"
scale = 2.0
translate = [0.1, 0.1, 0.1]
"""
    p = tmp_path / "m.toml"
    p.write_text(text)
    sim = parse_scene(text, str(p)).build()
    assert sim.num_particles == 8 ** 3  # 0.4 / 0.05 per axis
    np.testing.assert_allclose(sim.positions.min(0), 0.125)
    with pytest.raises(SceneError, match=r"bodies\[0\]\.file: .*missing\.obj"):
        parse_scene(text.replace("cube.obj", "missing.obj"), str(p))
