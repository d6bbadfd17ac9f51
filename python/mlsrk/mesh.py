"""Closed triangle meshes (OBJ, STL) as shapes to fill with particles.

The inside test casts a ray from each point along +z and counts how many triangles it
crosses (odd: inside; Jordan's theorem, which needs a closed, watertight surface — every
edge shared by exactly two triangles, checked on load). All points of one lattice column
share one ray, so the cost is (columns × triangles over them), not points × triangles.
Rays that would graze an edge or a vertex exactly (common for meshes aligned with the
lattice) are moved sideways by a fixed, tiny amount (1e-9 of the mesh size), which
decides such ties consistently; only points within that distance of the surface can be
classified either way.
"""

from __future__ import annotations

import os
import struct

import numpy as np

from .shapes import Shape, _points

__all__ = ["Mesh", "read_obj", "read_stl"]


def read_obj(path):
    """Vertices (n, 3) and triangles (m, 3) of a Wavefront OBJ file (``v`` and ``f``
    records; polygons are split into fans; ``f 1/2/3`` and negative indices work)."""
    verts, faces = [], []
    with open(path, "r", encoding="utf-8", errors="replace") as f:
        for lineno, line in enumerate(f, 1):
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                try:
                    verts.append([float(x) for x in parts[1:4]])
                except ValueError:
                    raise ValueError(f"line {lineno}: bad vertex {line.strip()!r}") from None
                if len(verts[-1]) != 3:
                    raise ValueError(f"line {lineno}: a vertex needs 3 coordinates")
            elif parts[0] == "f":
                try:
                    idx = [int(p.split("/")[0]) for p in parts[1:]]
                except ValueError:
                    raise ValueError(f"line {lineno}: bad face {line.strip()!r}") from None
                if len(idx) < 3:
                    raise ValueError(f"line {lineno}: a face needs at least 3 vertices")
                idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
                for k in range(1, len(idx) - 1):
                    faces.append([idx[0], idx[k], idx[k + 1]])
    v = np.array(verts, dtype=np.float64).reshape(-1, 3)
    t = np.array(faces, dtype=np.int64).reshape(-1, 3)
    if t.size and (t.min() < 0 or t.max() >= len(v)):
        raise ValueError("a face refers to a vertex that does not exist")
    return v, t


def read_stl(path):
    """Vertices and triangles of an STL file, binary or ASCII; coincident corners are
    merged so that the closedness check sees shared edges."""
    with open(path, "rb") as f:
        data = f.read()
    tris = None
    if len(data) >= 84:
        (count,) = struct.unpack_from("<I", data, 80)
        if 84 + 50 * count == len(data):
            rec = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                                      ("a", "<u2")]), count=count, offset=84)
            tris = rec["v"].astype(np.float64)
    if tris is None:
        text = data.decode("ascii", errors="replace")
        if not text.lstrip().lower().startswith("solid"):
            raise ValueError("neither a binary STL (size does not match the triangle "
                             "count) nor an ASCII STL (no 'solid' header)")
        coords = [line.split()[1:4] for line in text.splitlines()
                  if line.strip().lower().startswith("vertex")]
        if len(coords) % 3:
            raise ValueError("ASCII STL: the number of vertices is not a multiple of 3")
        tris = np.array(coords, dtype=np.float64).reshape(-1, 3, 3)
    flat = tris.reshape(-1, 3)
    v, inverse = np.unique(flat, axis=0, return_inverse=True)
    return v, inverse.reshape(-1, 3).astype(np.int64)


class Mesh(Shape):
    """A closed triangle mesh in 3D: ``vertices`` (n, 3), ``triangles`` (m, 3) indices."""

    def __init__(self, vertices, triangles, name: str = "mesh"):
        v = np.asarray(vertices, dtype=np.float64)
        t = np.asarray(triangles, dtype=np.int64)
        if v.ndim != 2 or v.shape[1] != 3 or len(v) < 4 or not np.all(np.isfinite(v)):
            raise ValueError(f"vertices must be (n >= 4, 3) finite numbers, got shape {v.shape}")
        if t.ndim != 2 or t.shape[1] != 3 or len(t) < 4:
            raise ValueError(f"triangles must be (m >= 4, 3) vertex indices, got shape {t.shape}")
        if t.min() < 0 or t.max() >= len(v):
            raise ValueError("triangles refer to vertices that do not exist")
        # Closed: each undirected edge belongs to exactly two triangles.
        e = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
        _, counts = np.unique(e, axis=0, return_counts=True)
        if np.any(counts != 2):
            raise ValueError(f"{name} is not closed: {int(np.sum(counts == 1))} boundary edges "
                             f"and {int(np.sum(counts > 2))} edges shared by more than two "
                             f"triangles; only closed (watertight) meshes can be filled")
        self.dim = 3
        self.vertices, self.triangles, self.name = v, t, name
        self._tri = v[t]  # (m, 3 corners, 3)

    @classmethod
    def load(cls, path, *, scale: float = 1.0, translate=(0.0, 0.0, 0.0)) -> "Mesh":
        """Reads an .obj or .stl file; vertices become scale·v + translate."""
        ext = os.path.splitext(os.fspath(path))[1].lower()
        if ext == ".obj":
            v, t = read_obj(path)
        elif ext == ".stl":
            v, t = read_stl(path)
        else:
            raise ValueError(f"mesh files must be .obj or .stl, got {ext!r}")
        return cls(v * float(scale) + np.asarray(translate, dtype=float), t,
                   name=os.path.basename(os.fspath(path)))

    def bounds(self):
        return self.vertices.min(0), self.vertices.max(0)

    def contains(self, points):
        p = _points("points", points, 3)
        shape = p.shape[:-1]
        p = p.reshape(-1, 3)
        lo, hi = self.bounds()
        eps = 1e-9 * float(np.max(hi - lo))
        inside = np.zeros(len(p), dtype=bool)
        box = np.all((p >= lo) & (p <= hi), axis=1)
        if not np.any(box):
            return inside.reshape(shape)
        q = p[box]
        # One ray per distinct (x, y) column, shifted by a tie-breaking offset.
        cols, col_of = np.unique(q[:, :2], axis=0, return_inverse=True)
        col_of = col_of.ravel()
        rx = cols[:, 0] + eps * 0.7548776662
        ry = cols[:, 1] + eps * 0.5698402910
        order = np.argsort(rx)
        rx_s = rx[order]
        tri = self._tri
        crossings_col, crossings_z = [], []
        for k in range(len(tri)):
            a, b, c = tri[k]
            x0, x1 = min(a[0], b[0], c[0]), max(a[0], b[0], c[0])
            i0, i1 = np.searchsorted(rx_s, x0), np.searchsorted(rx_s, x1, side="right")
            if i0 == i1:
                continue
            cand = order[i0:i1]
            y = ry[cand]
            cand = cand[(y >= min(a[1], b[1], c[1])) & (y <= max(a[1], b[1], c[1]))]
            if cand.size == 0:
                continue
            px, py = rx[cand], ry[cand]
            # Barycentric coordinates of the column in the triangle's xy projection.
            det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
            if det == 0.0:  # vertical triangle: the ray runs along it, no crossing
                continue
            l1 = ((px - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (py - a[1])) / det
            l2 = ((b[0] - a[0]) * (py - a[1]) - (px - a[0]) * (b[1] - a[1])) / det
            l0 = 1.0 - l1 - l2
            hit = (l0 >= 0) & (l1 >= 0) & (l2 >= 0)
            if np.any(hit):
                crossings_col.append(cand[hit])
                crossings_z.append(l0[hit] * a[2] + l1[hit] * b[2] + l2[hit] * c[2])
        if crossings_col:
            cc = np.concatenate(crossings_col)
            cz = np.concatenate(crossings_z)
            end = np.searchsorted(np.sort(cc), np.arange(len(cols)), side="right")
            # Merge crossings and points, sorted by (column, z), points before crossings
            # at equal z: the crossings of a point's column after it are those above it.
            col_all = np.concatenate([cc, col_of])
            z_all = np.concatenate([cz, q[:, 2]])
            typ = np.concatenate([np.ones(len(cc), np.int8), np.zeros(len(q), np.int8)])
            order = np.lexsort((typ, z_all, col_all))
            cum = np.cumsum(typ[order])
            m = np.flatnonzero(typ[order] == 0)
            pts = order[m] - len(cc)
            above = end[col_of[pts]] - cum[m]
            result = np.zeros(len(q), dtype=bool)
            result[pts] = (above % 2) == 1
            inside[np.flatnonzero(box)] = result
        return inside.reshape(shape)

    def signed_distance(self, points):
        raise NotImplementedError("Mesh has an inside test only (no signed distance)")

    def __repr__(self):
        return f"Mesh({self.name!r}, {len(self.vertices)} vertices, {len(self.triangles)} triangles)"
