"""Results files (mlsrk.output): bitwise round trip, crash safety, and VTK's own reader."""

import os
import subprocess
import sys
import textwrap

import h5py
import numpy as np
import pytest

from mlsrk.output import FrameWriter, read_results

HERE = os.path.dirname(os.path.abspath(__file__))


def make_frames(dim, counts, seed=0):
    """Frames (time, positions, fields) with every kind of field the writer handles;
    the values include NaN, -0.0 and extremes so that equality must be bitwise."""
    rng = np.random.default_rng(seed)
    frames = []
    for k, n in enumerate(counts):
        volume = rng.random(n)
        volume[0] = -0.0
        velocity = rng.standard_normal((n, dim))
        velocity[-1, 0] = np.nan
        frames.append((0.125 * k + 1e-3 * rng.random(), rng.random((n, dim)), {
            "volume": volume,                                             # scalar
            "velocity": velocity,                                         # vector
            "F": np.eye(dim) + 1e-3 * rng.standard_normal((n, dim, dim)),  # tensor
            "c": rng.random((n, 3)).astype(np.float32),                   # 3 phases
            "phase": rng.integers(-5, 5, n).astype(np.int32),
            "id": np.arange(n, dtype=np.uint64) + np.uint64(2**63),
            "active": rng.random(n) > 0.5,
        }))
    return frames


def write(path, dim, frames, **kw):
    with FrameWriter(path, dim, **kw) as w:
        for t, x, f in frames:
            w.write_frame(t, x, f)


def assert_bitwise_equal(a, b, what):
    assert a.shape == b.shape and a.dtype == b.dtype, \
        f"{what}: {a.shape} {a.dtype} != {b.shape} {b.dtype}"
    assert a.tobytes() == b.tobytes(), f"{what}: values differ"


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("compression", [None, "gzip"])
def test_round_trip_is_bitwise(tmp_path, dim, compression):
    counts = [20, 20, 27, 9]  # the particle count changes between frames
    frames = make_frames(dim, counts, seed=dim)
    scene = {"name": "drop", "spacing": 0.01, "n": np.int64(3), "g": np.array([0, -9.81]),
             "materials": [{"model": "neo_hookean", "E": 1e5}], "ok": True, "none": None}
    path = tmp_path / "run.vtkhdf"
    write(path, dim, frames, attributes=scene, compression=compression)

    r = read_results(path)
    print(r)
    assert r.dim == dim and r.num_frames == len(frames) == len(r)
    assert_bitwise_equal(r.times, np.array([t for t, _, _ in frames]), "times")
    np.testing.assert_array_equal(r.num_particles, counts)
    assert r.field_names == tuple(frames[0][2])  # the writer's order
    assert r.attributes == {"name": "drop", "spacing": 0.01, "n": 3, "g": [0.0, -9.81],
                            "materials": [{"model": "neo_hookean", "E": 1e5}], "ok": True,
                            "none": None}
    for k, (_, x, fields) in enumerate(frames):
        got = r.frame(k)
        assert set(got) == {"positions", *fields}
        assert_bitwise_equal(got["positions"], x, f"frame {k} positions")
        for name, value in fields.items():
            assert_bitwise_equal(got[name], value, f"frame {k} {name}")
    assert_bitwise_equal(r.frame(-1)["F"], frames[-1][2]["F"], "frame -1")


def test_layout_is_vtkhdf_polydata(tmp_path):
    """The stored layout, checked with h5py: padding of 2D data to 3 components."""
    frames = make_frames(2, [4, 6])
    path = tmp_path / "run.vtkhdf"
    write(path, 2, frames)
    with h5py.File(path, "r") as f:
        root = f["VTKHDF"]
        assert root.attrs["Type"] == b"PolyData"
        assert list(root.attrs["Version"]) == [2, 2]
        assert root["Steps"].attrs["NSteps"] == 2
        np.testing.assert_array_equal(root["NumberOfPoints"][()], [4, 6])
        assert root["Points"].shape == (10, 3) and not np.any(root["Points"][:, 2])
        assert root["PointData/velocity"].shape == (10, 3)
        assert root["PointData/F"].shape == (10, 9)
        np.testing.assert_array_equal(root["Steps/PointOffsets"][()], [0, 4])
        np.testing.assert_array_equal(root["Steps/CellOffsets"][()], [[0, 0, 0, 0],
                                                                     [4, 0, 0, 0]])
        np.testing.assert_array_equal(root["Vertices/Offsets"][()],
                                      [0, 1, 2, 3, 4, 0, 1, 2, 3, 4, 5, 6])
        assert f["mlsrk"].attrs["dim"] == 2


CRASH_SCRIPT = textwrap.dedent("""
    import os, sys
    sys.path.insert(0, {here!r})
    from test_output import make_frames
    from mlsrk.output import FrameWriter
    w = FrameWriter({path!r}, 3, attributes={{"scene": "crash"}}, compression={comp!r})
    for t, x, f in make_frames(3, [11, 11, 14], seed=5):
        w.write_frame(t, x, f)
    os._exit(0)  # no close(), no atexit, no h5py cleanup: as if killed
""")


def write_and_crash(path, compression=None):
    script = CRASH_SCRIPT.format(here=HERE, path=str(path), comp=compression)
    subprocess.run([sys.executable, "-c", script], check=True, timeout=120)


@pytest.mark.parametrize("compression", [None, "gzip"])
def test_file_of_a_killed_writer_has_every_frame(tmp_path, compression):
    path = tmp_path / "crash.vtkhdf"
    write_and_crash(path, compression)
    r = read_results(path)
    frames = make_frames(3, [11, 11, 14], seed=5)
    assert r.num_frames == 3 and r.attributes == {"scene": "crash"}
    for k, (t, x, fields) in enumerate(frames):
        assert r.times[k] == t
        got = r.frame(k)
        assert_bitwise_equal(got["positions"], x, f"frame {k} positions")
        for name, value in fields.items():
            assert_bitwise_equal(got[name], value, f"frame {k} {name}")


def test_empty_run_reads_as_zero_frames(tmp_path):
    path = tmp_path / "empty.vtkhdf"
    FrameWriter(path, 3).close()
    r = read_results(path)
    assert r.num_frames == 0 and r.times.shape == (0,)
    with pytest.raises(ValueError, match="k must be in"):
        r.frame(0)


# ------------------------------------------------------------------ bad arguments

def test_writer_bad_arguments(tmp_path):
    p = tmp_path / "bad.vtkhdf"
    for kwargs, words in [({"dim": 4}, ["dim", "4"]),
                          ({"dim": True}, ["dim", "True"]),
                          ({"dim": 3, "compression": "lzf"}, ["compression", "lzf"]),
                          ({"dim": 3, "attributes": {"f": object()}}, ["attributes['f']", "object"]),
                          ({"dim": 3, "attributes": {"x": float("nan")}}, ["attributes['x']", "nan"]),
                          ({"dim": 3, "attributes": {1: 2}}, ["attributes", "str"]),
                          ({"dim": 3, "attributes": [1]}, ["attributes", "list"])]:
        dim = kwargs.pop("dim")
        with pytest.raises(ValueError) as e:
            FrameWriter(p, dim, **kwargs)
        print(e.value)
        assert all(w in str(e.value) for w in words), str(e.value)

    n = 5
    good = {"m": np.ones(n), "v": np.zeros((n, 2))}
    with FrameWriter(p, 2) as w:
        w.write_frame(0.0, np.zeros((n, 2)), good)
        cases = [
            ((0.0, np.zeros((n, 2)), good), ["time", "increase", "0.0"]),
            ((float("nan"), np.zeros((n, 2)), good), ["time", "nan"]),
            (("1", np.zeros((n, 2)), good), ["time", "'1'"]),
            ((1.0, np.zeros((n, 3)), good), ["positions", f"({n}, 3)"]),
            ((1.0, np.zeros((0, 2)), {"m": np.ones(0), "v": np.zeros((0, 2))}),
             ["positions", "at least one"]),
            ((1.0, np.zeros((n, 2)), {"m": np.ones(n)}), ["fields", "missing ['v']"]),
            ((1.0, np.zeros((n, 2)), {**good, "w": np.ones(n)}), ["unexpected ['w']"]),
            ((1.0, np.zeros((n, 2)), {"m": np.ones(n + 1), "v": good["v"]}),
             ["fields['m']", f"({n + 1},)"]),
            ((1.0, np.zeros((n, 2)), {"m": np.ones(n), "v": np.zeros((n, 3))}),
             ["fields['v']", f"({n}, 3)"]),
            ((1.0, np.zeros((n, 2)), {"m": np.ones(n, dtype=complex), "v": good["v"]}),
             ["fields['m']", "complex"]),
            ((1.0, np.zeros((n, 2)), [1, 2]), ["fields", "list"]),
        ]
        for args, words in cases:
            with pytest.raises(ValueError) as e:
                w.write_frame(*args)
            print(e.value)
            assert all(x in str(e.value) for x in words), str(e.value)
        assert w.num_frames == 1  # failed calls wrote nothing
        w.write_frame(1.0, np.zeros((n, 2)), {"m": np.ones(n, np.float32), "v": good["v"]})
    r = read_results(p)
    assert r.num_frames == 2 and r.frame(1)["m"].dtype == np.float64

    for name in ("a/b", "a.b", "", "positions"):
        with FrameWriter(p, 2) as w, pytest.raises(ValueError, match="field name|positions"):
            w.write_frame(0.0, np.zeros((n, 2)), {name: np.ones(n)})
    with FrameWriter(p, 2) as w:
        w.write_frame(0.0, np.zeros((n, 2)), {"m": np.ones(n)})
    with pytest.raises(ValueError, match="closed"):
        w.write_frame(2.0, np.zeros((n, 2)), {"m": np.ones(n)})
    with pytest.raises(ValueError, match="k must be"):
        read_results(p).frame(1)
    not_vtkhdf = tmp_path / "plain.h5"
    h5py.File(not_vtkhdf, "w").close()
    with pytest.raises(ValueError, match="not a VTKHDF"):
        read_results(not_vtkhdf)


def test_narrowing_dtype_is_refused(tmp_path):
    with FrameWriter(tmp_path / "d.vtkhdf", 3) as w:
        w.write_frame(0.0, np.zeros((2, 3)), {"m": np.ones(2, np.float32)})
        with pytest.raises(ValueError, match="dtype float32"):
            w.write_frame(1.0, np.zeros((2, 3)), {"m": np.ones(2, np.float64)})


# ------------------------------------------------------------------ VTK's reader

def vtk_steps(path):
    """Read every time step with vtkHDFReader, the reader ParaView uses, driving it by
    time value as ParaView's time slider does."""
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy
    reader = vtk.vtkHDFReader()
    reader.SetFileName(str(path))
    reader.UpdateInformation()
    info = reader.GetOutputInformation(0)
    key = vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS()
    times = np.array(info.Get(key)) if info.Has(key) else np.zeros(0)
    out = []
    for t in times:
        reader.UpdateTimeStep(t)
        data = reader.GetOutput()
        pd = data.GetPointData()
        out.append({
            "class": data.GetClassName(), "points": data.GetNumberOfPoints(),
            "verts": data.GetNumberOfVerts(),
            "xyz": vtk_to_numpy(data.GetPoints().GetData()).copy(),
            "arrays": {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i)).copy()
                       for i in range(pd.GetNumberOfArrays())}})
    return reader.GetNumberOfSteps(), times, out


@pytest.mark.parametrize("dim", [2, 3])
def test_vtk_hdf_reader_reads_our_file(tmp_path, dim):
    pytest.importorskip("vtk")
    counts = [30, 30, 41, 12]
    frames = make_frames(dim, counts, seed=1)
    path = tmp_path / "run.vtkhdf"
    write(path, dim, frames)
    nsteps, times, steps = vtk_steps(path)
    assert nsteps == len(frames)
    np.testing.assert_array_equal(times, [t for t, _, _ in frames])
    for (t, x, fields), s, n in zip(frames, steps, counts):
        assert s["class"] == "vtkPolyData" and s["points"] == n and s["verts"] == n
        np.testing.assert_array_equal(s["xyz"][:, :dim], x)
        np.testing.assert_array_equal(s["xyz"][:, dim:], 0.0)   # 2D: z = 0
        np.testing.assert_array_equal(s["arrays"]["volume"], fields["volume"])
        vel = s["arrays"]["velocity"]
        assert vel.shape == (n, 3)                               # 2D vectors padded
        np.testing.assert_array_equal(vel[:, :dim], fields["velocity"])
        assert s["arrays"]["F"].shape == (n, 9)                  # tensors: 9 components
        np.testing.assert_array_equal(s["arrays"]["F"].reshape(n, 3, 3)[:, :dim, :dim],
                                      fields["F"])
        np.testing.assert_array_equal(s["arrays"]["phase"], fields["phase"])


def test_vtk_hdf_reader_reads_file_of_killed_writer(tmp_path):
    pytest.importorskip("vtk")
    path = tmp_path / "crash.vtkhdf"
    write_and_crash(path)
    nsteps, times, steps = vtk_steps(path)
    frames = make_frames(3, [11, 11, 14], seed=5)
    assert nsteps == 3
    np.testing.assert_array_equal(times, [t for t, _, _ in frames])
    for (_, x, fields), s in zip(frames, steps):
        np.testing.assert_array_equal(s["xyz"], x)
        np.testing.assert_array_equal(s["arrays"]["volume"], fields["volume"])


def test_read_results_reads_vtk_hdf_writer_output(tmp_path):
    """An independent writer (VTK's vtkHDFWriter, temporal PolyData) read by ours."""
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import numpy_to_vtk
    from vtk.util.vtkAlgorithm import VTKPythonAlgorithmBase

    times, counts = [0.0, 0.5, 1.0], [4, 4, 7]
    rng = np.random.default_rng(2)
    xyz = [rng.random((n, 3)) for n in counts]
    s = [rng.random(n) for n in counts]

    class Source(VTKPythonAlgorithmBase):
        def __init__(self):
            super().__init__(nInputPorts=0, nOutputPorts=1, outputType="vtkPolyData")

        def RequestInformation(self, request, in_info, out_info):
            info = out_info.GetInformationObject(0)
            sddp = vtk.vtkStreamingDemandDrivenPipeline
            info.Set(sddp.TIME_STEPS(), times, len(times))
            info.Set(sddp.TIME_RANGE(), [times[0], times[-1]], 2)
            return 1

        def RequestData(self, request, in_info, out_info):
            info = out_info.GetInformationObject(0)
            k = times.index(info.Get(vtk.vtkStreamingDemandDrivenPipeline.UPDATE_TIME_STEP()))
            out = vtk.vtkPolyData.GetData(out_info)
            pts = vtk.vtkPoints()
            pts.SetData(numpy_to_vtk(xyz[k], deep=1))
            out.SetPoints(pts)
            verts = vtk.vtkCellArray()
            for i in range(counts[k]):
                verts.InsertNextCell(1, [i])
            out.SetVerts(verts)
            arr = numpy_to_vtk(s[k], deep=1)
            arr.SetName("s")
            out.GetPointData().AddArray(arr)
            return 1

    source = Source()
    writer = vtk.vtkHDFWriter()
    writer.SetInputConnection(source.GetOutputPort())
    writer.SetFileName(str(tmp_path / "vtk.vtkhdf"))
    writer.SetWriteAllTimeSteps(True)
    assert writer.Write() == 1

    r = read_results(tmp_path / "vtk.vtkhdf")
    assert r.num_frames == 3 and r.dim == 3 and r.field_names == ("s",)
    np.testing.assert_allclose(r.times, times)  # vtkHDFWriter stores float32 times
    np.testing.assert_array_equal(r.num_particles, counts)
    for k in range(3):
        np.testing.assert_array_equal(r.frame(k)["positions"], xyz[k])
        np.testing.assert_array_equal(r.frame(k)["s"], s[k])
