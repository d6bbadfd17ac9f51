"""Results files: one HDF5 file per run, in the VTKHDF layout that ParaView opens directly.

Layout (VTKHDF 2.2, temporal ``PolyData``; use the ``.vtkhdf`` extension so ParaView
picks its VTKHDF reader)::

    /VTKHDF                      attrs Version=[2, 2], Type="PolyData"
        NumberOfPoints           (frames,)       particles of each frame
        Points                   (total, 3)      float64; 2D runs are padded with z = 0
        Vertices/                one vertex cell per particle, written per frame:
            NumberOfCells, NumberOfConnectivityIds (frames,); Connectivity (total,),
            Offsets (total + frames,)
        Lines/ Polygons/ Strips/ present and empty, as the reader requires
        PointData/<field>        (total,) or (total, components)
        Steps/                   attr NSteps; Values (frames,) float64 times; PartOffsets,
                                 NumberOfParts, PointOffsets (frames,); CellOffsets,
                                 ConnectivityIdOffsets (frames, 4); PointDataOffsets/<field>
    /mlsrk                       attrs format, format_version, dim, writer,
                                 scene (JSON of ``attributes``), fields (JSON: the
                                 original per-particle shape and dtype of every field)

Why PolyData with vertex cells: a particle set has no connectivity, PolyData is VTK's
point-cloud type (ParaView's Points and Point Gaussian representations show it at once)
and needs no per-cell ``Types`` array, unlike UnstructuredGrid. Each frame is one
"part" with its own point count, so **the particle count may change between frames**.
The vertex topology is written again with every frame, exactly as ``vtkHDFWriter`` does,
rather than shared between frames of equal count: VTK's PolyData reader locates a step's
``Offsets`` by walking the per-part cell counts, and sharing would depend on that detail.
Frames with zero particles are refused, because that same walk mis-indexes the step that
follows an empty one (VTK 9.7).

Fields are per-particle arrays: scalars (n,), vectors (n, d), tensors (n, d, d) or any
(n, ...) shape, of bool, integer or floating dtype. In 2D, vectors and tensors are
padded to 3 and 3x3 components (zeros) so that ParaView sees proper vectors (glyphs) and
tensors; other shapes are flattened to (n, components). ``read_results`` undoes both
and returns the arrays with their original shape and dtype, bit for bit (bool is stored
as uint8). The set of fields, their shapes and dtypes are fixed by the first frame.

Crash safety: ``write_frame`` validates everything first, appends, updates
``Steps/NSteps`` last, then calls ``h5py.File.flush()``. A process killed between frames
leaves a file that both ``read_results`` and VTK read with every frame written so far.
The file is not opened in SWMR mode (``NSteps`` is an attribute, which SWMR cannot
update), so another process should read it only after the writer is closed or killed; a
kill in the middle of a write can leave HDF5 metadata inconsistent.
"""

from __future__ import annotations

import json
import math
import numbers
import os

import h5py
import numpy as np

__all__ = ["FrameWriter", "Results", "read_results"]

FORMAT = "mlsrk-frames"
FORMAT_VERSION = 1
VTKHDF_VERSION = (2, 2)  # 2.0: temporal PolyData; 2.2: groups outside /VTKHDF allowed
_TOPOLOGIES = ("Vertices", "Lines", "Polygons", "Strips")  # order of CellOffsets columns
_META_CHUNK = 1024          # rows per chunk of the per-frame bookkeeping datasets
_CHUNK_BYTES = 1 << 20      # target chunk size of the per-particle datasets
_COMPRESSIONS = (None, "gzip")  # gzip (deflate) is the filter every VTK build reads


def _writer_version() -> str:
    try:
        from importlib.metadata import version
        return f"mlsrk {version('mlsrk')}"
    except Exception:  # not installed as a distribution: the name is enough
        return "mlsrk"


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"{type(obj).__name__} is not JSON-serializable")


def _append(ds, values):
    values = np.asarray(values)
    n0 = ds.shape[0]
    ds.resize(n0 + values.shape[0], axis=0)
    if values.shape[0]:
        ds[n0:] = values


def _extendable(group, name, tail, dtype, rows, compression=None):
    return group.create_dataset(name, shape=(0,) + tuple(tail), maxshape=(None,) + tuple(tail),
                                chunks=(max(1, rows),) + tuple(tail), dtype=dtype,
                                compression=compression)


class FrameWriter:
    """Append frames of a particle run to a VTKHDF results file (see module docs).

    path: file to create (overwritten if it exists; ``.vtkhdf`` recommended for ParaView);
    dim: 2 or 3, the dimension of positions and of vector/tensor fields;
    attributes: dict of the scene description (str keys; strings, numbers, bools, None,
    lists, dicts, numpy scalars/arrays), stored as strict JSON in ``/mlsrk`` ``scene``;
    compression: None or "gzip", applied to the per-particle datasets.

    Use as a context manager, or call ``close()``.
    """

    def __init__(self, path, dim, *, attributes=None, compression=None):
        if isinstance(dim, bool) or not isinstance(dim, (numbers.Integral, np.integer)) \
                or dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {dim!r}")
        if compression not in _COMPRESSIONS:
            raise ValueError(f"compression must be one of {_COMPRESSIONS}, got {compression!r}")
        if attributes is None:
            attributes = {}
        if not isinstance(attributes, dict):
            raise ValueError(f"attributes must be a dict, got {type(attributes).__name__}")
        bad = [k for k in attributes if not isinstance(k, str)]
        if bad:
            raise ValueError(f"attributes keys must be str, got {bad[:5]!r}")
        try:
            scene = json.dumps(attributes, default=_json_default, allow_nan=False)
        except (TypeError, ValueError) as e:
            for key, value in attributes.items():  # name the offending entry
                try:
                    json.dumps(value, default=_json_default, allow_nan=False)
                except (TypeError, ValueError):
                    raise ValueError(f"attributes[{key!r}] must be JSON-serializable (strict "
                                     f"JSON: no NaN/inf), got {value!r}: {e}") from None
            raise ValueError(f"attributes must be JSON-serializable: {e}") from None

        self.path = os.fspath(path)
        self.dim = int(dim)
        self._compression = compression
        self._fields = None       # name -> spec, fixed by the first frame
        self._last_time = None
        self._num_frames = 0
        self._total_points = 0

        self._file = h5py.File(self.path, "w")
        try:
            self._create_layout(scene)
            self._file.flush()
        except BaseException:
            self._file.close()
            raise

    # ------------------------------------------------------------------ layout
    def _create_layout(self, scene):
        f = self._file
        root = f.create_group("VTKHDF")
        root.attrs["Version"] = np.array(VTKHDF_VERSION, dtype=np.int64)
        root.attrs["Type"] = np.bytes_("PolyData")  # fixed-length ASCII, as VTK writes it
        _extendable(root, "NumberOfPoints", (), np.int64, _META_CHUNK)
        for topo in _TOPOLOGIES:
            g = root.create_group(topo)
            _extendable(g, "NumberOfCells", (), np.int64, _META_CHUNK)
            _extendable(g, "NumberOfConnectivityIds", (), np.int64, _META_CHUNK)
            if topo != "Vertices":  # empty topologies: one offset entry (0) per frame
                _extendable(g, "Connectivity", (), np.int64, _META_CHUNK)
                _extendable(g, "Offsets", (), np.int64, _META_CHUNK)
        root.create_group("PointData")
        root.create_group("CellData")
        root.create_group("FieldData")
        steps = root.create_group("Steps")
        steps.attrs["NSteps"] = np.int64(0)
        _extendable(steps, "Values", (), np.float64, _META_CHUNK)
        for name in ("PartOffsets", "NumberOfParts", "PointOffsets"):
            _extendable(steps, name, (), np.int64, _META_CHUNK)
        for name in ("CellOffsets", "ConnectivityIdOffsets"):
            _extendable(steps, name, (len(_TOPOLOGIES),), np.int64, _META_CHUNK)
        for name in ("PointDataOffsets", "CellDataOffsets", "FieldDataOffsets"):
            steps.create_group(name)

        meta = f.create_group("mlsrk")
        meta.attrs["format"] = FORMAT
        meta.attrs["format_version"] = np.int64(FORMAT_VERSION)
        meta.attrs["dim"] = np.int64(self.dim)
        meta.attrs["writer"] = _writer_version()
        meta.attrs["scene"] = scene
        meta.attrs["fields"] = "{}"

    def _create_particle_datasets(self, n, prepared):
        root = self._file["VTKHDF"]
        rows = lambda row_bytes: max(1, min(n, _CHUNK_BYTES // row_bytes))
        c = self._compression
        _extendable(root, "Points", (3,), np.float64, rows(24), c)
        _extendable(root["Vertices"], "Connectivity", (), np.int64, rows(8), c)
        _extendable(root["Vertices"], "Offsets", (), np.int64, rows(8), c)
        for name, (stored, spec) in prepared.items():
            tail = stored.shape[1:]
            row_bytes = stored.dtype.itemsize * int(np.prod(tail, dtype=np.int64))
            _extendable(root["PointData"], name, tail, stored.dtype, rows(row_bytes), c)
            _extendable(root["Steps/PointDataOffsets"], name, (), np.int64, _META_CHUNK)
        self._file["mlsrk"].attrs["fields"] = json.dumps(
            {name: spec for name, (_, spec) in prepared.items()})

    # ------------------------------------------------------------------ frames
    def _prepare_field(self, name, value, n):
        if not isinstance(name, str) or not name or "/" in name or "." in name:
            raise ValueError(f"field names must be non-empty str without '/' or '.' "
                             f"(HDF5/VTKHDF limitation), got {name!r}")
        if name == "positions":
            raise ValueError("field name 'positions' is reserved for the particle positions")
        a = np.asarray(value)
        if a.ndim == 0 or a.shape[0] != n:
            raise ValueError(f"fields[{name!r}] must have shape ({n}, ...) (one row per "
                             f"particle), got {a.shape}")
        if a.dtype.kind not in "biuf":
            raise ValueError(f"fields[{name!r}] must have a bool, integer or floating dtype, "
                             f"got {a.dtype}")
        tail = a.shape[1:]
        if int(np.prod(tail, dtype=np.int64)) == 0:
            raise ValueError(f"fields[{name!r}] has no components, shape {a.shape}")

        spec = None if self._fields is None else self._fields[name]
        if spec is not None:
            if list(tail) != spec["shape"]:
                raise ValueError(f"fields[{name!r}] must have shape ({n}, "
                                 f"{', '.join(map(str, spec['shape']))}) as in the first "
                                 f"frame, got {a.shape}")
            want = np.dtype(spec["dtype"])
            if a.dtype != want:
                if not np.can_cast(a.dtype, want, "safe"):
                    raise ValueError(f"fields[{name!r}] must have dtype {want} as in the "
                                     f"first frame (or one that casts to it exactly), "
                                     f"got {a.dtype}")
                a = a.astype(want)
        else:
            padded = self.dim == 2 and tail in ((2,), (2, 2))
            spec = {"shape": list(tail), "dtype": a.dtype.newbyteorder("=").name,
                    "padded": padded}

        stored_dtype = np.uint8 if a.dtype.kind == "b" else a.dtype.newbyteorder("=")
        if spec["padded"]:
            if tail == (2,):
                stored = np.zeros((n, 3), dtype=stored_dtype)
                stored[:, :2] = a
            else:
                stored = np.zeros((n, 3, 3), dtype=stored_dtype)
                stored[:, :2, :2] = a
                stored = stored.reshape(n, 9)
        else:
            stored = np.ascontiguousarray(a, dtype=stored_dtype)
            if stored.ndim > 2:
                stored = stored.reshape(n, -1)
        return stored, spec

    def write_frame(self, time, positions, fields=None) -> int:
        """Append one frame and flush the file; returns the frame's index.

        time: simulation time of the frame (finite, > the previous frame's time);
        positions: (n, dim) particle positions, n >= 1 (n may change between frames);
        fields: dict name -> per-particle array with n rows (see module docs); the same
        names, shapes and dtypes in every frame.
        """
        if self._file is None or not self._file.id.valid:
            raise ValueError("write_frame on a closed FrameWriter")
        if isinstance(time, bool) or not isinstance(time, (numbers.Real, np.floating,
                                                           np.integer)):
            raise ValueError(f"time must be a real number, got {time!r}")
        t = float(time)
        if not math.isfinite(t):
            raise ValueError(f"time must be finite, got {time!r}")
        if self._last_time is not None and not t > self._last_time:
            raise ValueError(f"time must increase from frame to frame: got {time!r} after "
                             f"{self._last_time!r}")
        pos = np.asarray(positions, dtype=np.float64)
        if pos.ndim != 2 or pos.shape[1] != self.dim:
            raise ValueError(f"positions must have shape (n, {self.dim}), got {pos.shape}")
        n = pos.shape[0]
        if n == 0:
            raise ValueError("positions must hold at least one particle (VTK misreads the "
                             "frame after an empty one), got shape (0, "
                             f"{self.dim})")
        fields = {} if fields is None else fields
        if not isinstance(fields, dict):
            raise ValueError(f"fields must be a dict of per-particle arrays, got "
                             f"{type(fields).__name__}")
        if self._fields is not None and set(fields) != set(self._fields):
            missing = sorted(set(self._fields) - set(fields))
            extra = sorted(set(fields) - set(self._fields))
            raise ValueError(f"fields must have the names of the first frame "
                             f"{sorted(self._fields)}; missing {missing}, unexpected {extra}")
        prepared = {name: self._prepare_field(name, value, n) for name, value in fields.items()}

        # Everything is validated: append. NSteps is updated last, then the file flushed.
        if self._fields is None:
            self._create_particle_datasets(n, prepared)
            self._fields = {name: spec for name, (_, spec) in prepared.items()}
        root = self._file["VTKHDF"]
        steps = root["Steps"]
        k, p0 = self._num_frames, self._total_points
        pts = np.zeros((n, 3))
        pts[:, :self.dim] = pos
        _append(root["Points"], pts)
        _append(root["NumberOfPoints"], [n])
        for name, (stored, _) in prepared.items():
            _append(root["PointData"][name], stored)
            _append(steps["PointDataOffsets"][name], [p0])
        v = root["Vertices"]
        _append(v["Connectivity"], np.arange(n, dtype=np.int64))
        _append(v["Offsets"], np.arange(n + 1, dtype=np.int64))
        _append(v["NumberOfCells"], [n])
        _append(v["NumberOfConnectivityIds"], [n])
        for topo in _TOPOLOGIES[1:]:
            g = root[topo]
            _append(g["NumberOfCells"], [0])
            _append(g["NumberOfConnectivityIds"], [0])
            _append(g["Offsets"], [0])
        _append(steps["Values"], [t])
        _append(steps["PartOffsets"], [k])
        _append(steps["NumberOfParts"], [1])
        _append(steps["PointOffsets"], [p0])
        # Vertex cells and connectivity ids both number one per particle: offsets = p0.
        _append(steps["CellOffsets"], [[p0, 0, 0, 0]])
        _append(steps["ConnectivityIdOffsets"], [[p0, 0, 0, 0]])
        steps.attrs["NSteps"] = np.int64(k + 1)
        self._file.flush()

        self._num_frames, self._total_points, self._last_time = k + 1, p0 + n, t
        return k

    @classmethod
    def reopen(cls, path, keep_frames: int) -> "FrameWriter":
        """Opens an existing results file to append to, after cutting it back to its first
        `keep_frames` frames (those a checkpoint covers; later ones are dropped)."""
        self = cls.__new__(cls)
        self.path = os.fspath(path)
        self._file = h5py.File(self.path, "r+")
        try:
            f = self._file
            if "mlsrk" not in f or f["mlsrk"].attrs.get("format") != FORMAT:
                raise ValueError(f"{self.path!r} is not an mlsrk results file")
            root, steps = f["VTKHDF"], f["VTKHDF/Steps"]
            have = int(steps.attrs["NSteps"])
            k = int(keep_frames)
            if not 0 <= k <= have:
                raise ValueError(f"keep_frames must be in [0, {have}] (frames in "
                                 f"{self.path!r}), got {keep_frames!r}")
            self.dim = int(f["mlsrk"].attrs["dim"])
            self._compression = None
            specs = json.loads(f["mlsrk"].attrs["fields"])
            self._fields = specs if "Points" in root else None
            p = int(np.sum(root["NumberOfPoints"][:k]))
            root["NumberOfPoints"].resize(k, axis=0)
            if "Points" in root:
                root["Points"].resize(p, axis=0)
                for name in specs:
                    root["PointData"][name].resize(p, axis=0)
                    steps["PointDataOffsets"][name].resize(k, axis=0)
                root["Vertices/Connectivity"].resize(p, axis=0)
                root["Vertices/Offsets"].resize(p + k, axis=0)
            for topo in _TOPOLOGIES:
                for name in ("NumberOfCells", "NumberOfConnectivityIds"):
                    root[topo][name].resize(k, axis=0)
                if topo != "Vertices":
                    root[topo]["Offsets"].resize(k, axis=0)
            for name in ("Values", "PartOffsets", "NumberOfParts", "PointOffsets",
                         "CellOffsets", "ConnectivityIdOffsets"):
                steps[name].resize(k, axis=0)
            steps.attrs["NSteps"] = np.int64(k)
            f.flush()
            self._num_frames, self._total_points = k, p
            self._last_time = float(steps["Values"][k - 1]) if k else None
        except BaseException:
            self._file.close()
            raise
        return self

    @property
    def num_frames(self) -> int:
        return self._num_frames

    def close(self) -> None:
        if self._file is not None:
            if self._file.id.valid:
                self._file.close()
            self._file = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class Results:
    """The frames of a results file; ``read_results(path)`` builds it.

    Attributes: ``path``; ``dim``; ``times`` (num_frames,) float64; ``num_frames``;
    ``num_particles`` (num_frames,) int64; ``field_names`` (tuple, in file order);
    ``attributes`` (dict, the writer's scene description). ``frame(k)`` reads frame k
    (negative k counts from the end); the file is opened only while reading.

    Files from other VTKHDF writers (temporal PolyData or UnstructuredGrid, e.g.
    ``vtkHDFWriter``) are read too: dim 3, fields with their stored shape, no attributes;
    a file without ``Steps`` is one frame at time 0.
    """

    def __init__(self, path):
        self.path = os.fspath(path)
        with h5py.File(self.path, "r") as f:
            if "VTKHDF" not in f:
                raise ValueError(f"path {self.path!r} is not a VTKHDF file (no /VTKHDF group)")
            root = f["VTKHDF"]
            meta = f["mlsrk"] if "mlsrk" in f else None
            self.dim = int(meta.attrs["dim"]) if meta is not None else 3
            self.attributes = json.loads(meta.attrs["scene"]) if meta is not None else {}
            specs = json.loads(meta.attrs["fields"]) if meta is not None else {}
            names = list(root["PointData"].keys()) if "PointData" in root else []
            # HDF5 lists names alphabetically; keep the writer's order where known.
            names = [x for x in specs if x in names] + [x for x in names if x not in specs]
            self._specs = {name: specs.get(name) for name in names}
            self.field_names = tuple(names)

            counts = root["NumberOfPoints"][()] if "NumberOfPoints" in root else np.zeros(0)
            if "Steps" in root:
                s = root["Steps"]
                # After a crash, trust only the frames every bookkeeping array has.
                num = min(int(s.attrs["NSteps"]), s["Values"].shape[0],
                          s["PartOffsets"].shape[0], s["PointOffsets"].shape[0])
                self.times = np.asarray(s["Values"][:num], dtype=np.float64)
                part = s["PartOffsets"][:num].astype(np.int64)
                nparts = (s["NumberOfParts"][:num].astype(np.int64) if "NumberOfParts" in s
                          else np.ones(num, dtype=np.int64))
                self._point_offsets = s["PointOffsets"][:num].astype(np.int64)
                self._data_offsets = {}
                for name in names:
                    g = s.get("PointDataOffsets")
                    if g is not None and name in g:
                        self._data_offsets[name] = g[name][:num].astype(np.int64)
            else:
                num = 1
                self.times = np.zeros(1)
                part, nparts = np.zeros(1, np.int64), np.array([len(counts)], np.int64)
                self._point_offsets = np.zeros(1, np.int64)
                self._data_offsets = {}
            self.num_particles = np.array(
                [int(np.sum(counts[p:p + m])) for p, m in zip(part, nparts)], dtype=np.int64)
            self.num_frames = num

    def frame(self, k) -> dict:
        """Frame k as a dict: ``positions`` (n, dim) float64 and one array per field with
        the shape and dtype given to ``write_frame``."""
        if isinstance(k, bool) or not isinstance(k, (numbers.Integral, np.integer)):
            raise ValueError(f"k must be an integer frame index, got {k!r}")
        if not -self.num_frames <= k < self.num_frames:
            raise ValueError(f"k must be in [{-self.num_frames}, {self.num_frames}), got {k!r}")
        k = int(k) % self.num_frames
        n, p0 = int(self.num_particles[k]), int(self._point_offsets[k])
        out = {}
        with h5py.File(self.path, "r") as f:
            root = f["VTKHDF"]
            out["positions"] = np.ascontiguousarray(root["Points"][p0:p0 + n, :self.dim])
            for name in self.field_names:
                off = int(self._data_offsets[name][k]) if name in self._data_offsets else p0
                raw = root["PointData"][name][off:off + n]
                out[name] = self._restore(name, raw, n)
        return out

    def _restore(self, name, raw, n):
        spec = self._specs.get(name)
        if spec is None:
            return raw
        shape = tuple(spec["shape"])
        if spec["padded"]:
            a = raw[:, :2] if shape == (2,) else raw.reshape(n, 3, 3)[:, :2, :2]
        else:
            a = raw.reshape((n,) + shape)
        return np.ascontiguousarray(a, dtype=np.dtype(spec["dtype"]))

    def __len__(self):
        return self.num_frames

    def __repr__(self):
        return (f"Results({self.path!r}: {self.num_frames} frames, dim {self.dim}, "
                f"fields {list(self.field_names)})")


def read_results(path) -> Results:
    """Open a results file written by ``FrameWriter`` (or another VTKHDF writer)."""
    return Results(path)
