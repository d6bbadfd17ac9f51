"""Parameter sweeps on Dask.distributed (issue 18 item 4): mlsrk.sweep and `mlsrk sweep`.

The sweeps run the tiny scene of the CLI tests (33 particles, 0.1 s) on LocalClusters:
each run must give exactly what the same scene run in this process gives (same steps,
same final kinetic energy, bit for bit at one thread), a run that diverges must become
a failed row without stopping the others, and a key the scene does not have must be
refused before any cluster starts."""

import copy
import os
import subprocess
import sys
import time

import pandas as pd
import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

import mlsrk
from mlsrk import sweeps
from mlsrk.cli import main
from mlsrk.scene_file import load_scene, parse_scene

from _scene_util import TINY, write_tiny

UNTIL = 0.1


def _impact_scene() -> dict:
    """The tiny scene with its rubber ball thrown at 14 m/s, just above the ball's sound
    speed (13 m/s): stable at cfl 0.25 and 0.5 (193 and 105 steps to 0.1 s), while at
    cfl 1 the impact runs away at step 15 (t = 0.027 s) and the core raises
    DivergenceError. (At 10 m/s cfl 1 ran through with the number-density default.)"""
    d = tomllib.loads(TINY)
    d["bodies"][1]["velocity"] = [-14.0, 0.0]
    return d


def _direct_run(scene_toml: str):
    """The reference: the same scene run in this process with Simulation.run."""
    sim = load_scene(scene_toml).build(threads=1)
    summary = sim.run(UNTIL, fps=20, progress=False)
    return summary, sim


def test_sweep_on_a_local_cluster(tmp_path):
    out = tmp_path / "sweep"
    cfls = [0.25, 0.5, 1.0]
    t0 = time.perf_counter()
    table = mlsrk.sweep(_impact_scene(), {"solver.cfl": cfls}, output=out, until=UNTIL)
    wall = time.perf_counter() - t0
    print(f"sweep of {len(cfls)} runs on a LocalCluster: {wall:.2f} s wall, cluster start "
          f"{table.attrs['setup_seconds']:.2f} s, tasks "
          f"{', '.join(f'{s:.3f}' for s in table['task_seconds'])} s")
    assert list(table["index"]) == [0, 1, 2]
    assert list(table["solver.cfl"]) == cfls
    assert list(table["status"]) == ["ok", "ok", "failed"]

    # Every run wrote inside its own folder of the output folder, and nothing else was
    # written anywhere in tmp_path.
    assert sorted(os.listdir(tmp_path)) == ["sweep"]
    folders = sorted(p for p in os.listdir(out) if (out / p).is_dir())
    assert len(folders) == 3 and sorted(os.listdir(out)) == sorted(folders + ["sweep.csv"])
    for _, row in table.iterrows():
        folder = out / os.path.dirname(row["results"])
        assert sorted(os.listdir(folder)) == ["scene.toml", "summary.json", "tiny.vtkhdf"]

    for _, row in table[table["status"] == "ok"].iterrows():
        scene_toml = out / os.path.dirname(row["results"]) / "scene.toml"
        res = mlsrk.read_results(out / row["results"])
        assert res.attributes["cfl"] == row["solver.cfl"]  # the swept value took effect
        assert res.num_frames == row["frames"] == 3       # t = 0, 0.05, 0.1
        assert res.times[-1] == pytest.approx(UNTIL, abs=1e-12)
        summary, sim = _direct_run(scene_toml)
        assert row["steps"] == summary.steps, row
        assert row["kinetic_energy"] == sim.kinetic_energy(), row  # bit for bit, 1 thread
        assert row["time"] == pytest.approx(UNTIL, abs=1e-12) and row["time"] == sim.time
        assert row["particles"] == sim.num_particles == 33
    steps = table.set_index("solver.cfl")["steps"]
    assert 1.6 < steps[0.25] / steps[0.5] < 2.4  # Δt ∝ cfl

    bad = table.iloc[2]
    assert bad["error"].startswith("DivergenceError: "), bad["error"]
    assert "ran away" in bad["error"] or "diverged" in bad["error"]
    assert 0 < bad["time"] < UNTIL and bad["steps"] > 0
    assert bad["frames"] >= 1  # the frames before the divergence stay readable

    csv = pd.read_csv(out / "sweep.csv", keep_default_na=False)
    assert list(csv.columns) == list(table.columns)
    assert list(csv["status"]) == list(table["status"])
    assert list(csv["steps"]) == list(table["steps"])


def test_cli_sweep_on_a_scheduler(tmp_path, capsys):
    from distributed import LocalCluster

    scene = write_tiny(tmp_path)
    out = tmp_path / "out"
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster:
        code = main(["sweep", str(scene), "--set", "solver.cfl=0.4,0.8",
                     "--set", "materials.rubber.youngs_modulus=1e5,2e5",
                     "--scheduler", cluster.scheduler_address, "--out", str(out),
                     "--until", str(UNTIL)])
    text = capsys.readouterr().out
    assert code == 0, text
    table = pd.read_csv(out / "sweep.csv", keep_default_na=False)
    assert len(table) == 4 and set(table["status"]) == {"ok"}
    assert list(zip(table["solver.cfl"], table["materials.rubber.youngs_modulus"])) == [
        (0.4, 1e5), (0.4, 2e5), (0.8, 1e5), (0.8, 2e5)]  # the Cartesian product, in order
    assert "4 runs (0 failed)" in text and "sweep.csv" in text
    assert "materials.rubber.youngs_modulus" in text  # the printed table
    for _, row in table.iterrows():
        res = mlsrk.read_results(out / row["results"])
        rubber, = [m for m in res.attributes["materials"] if m["type"] == "NeoHookean"]
        assert rubber["youngs_modulus"] == row["materials.rubber.youngs_modulus"]
        assert res.attributes["cfl"] == row["solver.cfl"]


def test_cli_sweep_failed_run_exit_code(tmp_path, capsys, monkeypatch):
    """A failed run: exit code 1, the table still written; runs on an in-process cluster."""
    from distributed import LocalCluster

    scene = tmp_path / "impact.toml"
    scene.write_text(sweeps.toml_dumps(_impact_scene()))
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address=":0") as cluster:
        code = main(["sweep", str(scene), "--set", "solver.cfl=0.5,1", "--scheduler",
                     cluster.scheduler_address, "--out", str(tmp_path / "o"), "--until",
                     str(UNTIL), "--quiet"])
    text = capsys.readouterr().out
    assert code == 1, text
    assert "2 runs (1 failed)" in text and "run 1 failed: DivergenceError" in text
    table = pd.read_csv(tmp_path / "o" / "sweep.csv", keep_default_na=False)
    assert list(table["status"]) == ["ok", "failed"]


@pytest.mark.parametrize("key, says", [
    ("solver.cfll", "did you mean 'solver.cfl'"),
    ("cfl", "did you mean 'solver.cfl'"),
    ("materials.sand.friction_angle", "no material 'sand' (its materials: water, rubber)"),
    ("materials.rubber.friction_angle", "unknown parameter of NeoHookean"),
    ("bodies[5].velocity", "the scene has 2 bodies"),
    ("bodies.velocity", "array of tables; name one entry, e.g. bodies[0]"),
    ("domain", "is a table of the scene"),
    ("dim", "'dim' cannot be swept"),
    ("phase_field.kappa", "no [phase_field] table"),
])
def test_unknown_key_is_refused_before_any_task(tmp_path, monkeypatch, key, says):
    def no_cluster(*a, **k):
        raise AssertionError("a cluster was started for a sweep with a bad key")

    monkeypatch.setattr(sweeps, "local_cluster", no_cluster)
    with pytest.raises(mlsrk.SweepKeyError) as e:
        mlsrk.sweep(tomllib.loads(TINY), {"solver.cfl": [0.4], key: [1.0, 2.0]},
                    output=tmp_path / "out")
    msg = str(e.value)
    print(msg)
    assert e.value.key == key and repr(key) in msg and says in msg
    assert "Keys this scene can sweep:" in msg and "solver.cfl" in msg
    assert "materials.rubber.youngs_modulus" in msg
    assert not (tmp_path / "out").exists()


def test_bad_value_is_refused_before_any_task(tmp_path, monkeypatch):
    monkeypatch.setattr(sweeps, "local_cluster", lambda *a, **k: pytest.fail("cluster started"))
    with pytest.raises(mlsrk.SweepError, match=r"run 1 \(solver.cfl=1.5\).*cfl.*1.5"):
        mlsrk.sweep(tomllib.loads(TINY), {"solver.cfl": [0.4, 1.5]}, output=tmp_path / "o")
    with pytest.raises(mlsrk.SweepError, match="expected a list of values"):
        mlsrk.sweep("default", {"solver.cfl": 0.4}, output=tmp_path / "o")
    with pytest.raises(mlsrk.SweepError, match="at least one key"):
        mlsrk.sweep("default", {}, output=tmp_path / "o")
    with pytest.raises(ValueError, match="unknown scene 'no_such_scene'"):
        mlsrk.sweep("no_such_scene", {"solver.cfl": [0.4]}, output=tmp_path / "o")
    assert not (tmp_path / "o").exists()


def test_cli_sweep_bad_key_and_keys_listing(tmp_path, capsys):
    assert main(["sweep", "sand_column_collapse", "--set", "materials.sand.friction_angel=25,35",
                 "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "unknown sweep key 'materials.sand.friction_angel'" in err
    assert "did you mean 'materials.sand.friction_angle'" in err
    assert not (tmp_path / "o").exists()
    assert main(["sweep", "sand_column_collapse", "--keys"]) == 0
    keys = capsys.readouterr().out.split()
    assert {"solver.cfl", "materials.sand.friction_angle", "end_time", "bodies[0].lo",
            "domain.wall_friction"} <= set(keys)
    assert main(["sweep", "sand_column_collapse"]) == 2
    assert "at least one --set" in capsys.readouterr().err


def test_scene_sources_agree(tmp_path):
    """A built-in name, its TOML path and its dict plan the same runs."""
    name = "sand_column_collapse"
    path = mlsrk.scenes.path(name)
    with open(path, "rb") as f:
        data = tomllib.load(f)
    params = {"materials.sand.friction_angle": [25, 35], "solver.cfl": [0.3]}
    plans = [sweeps._plan(src, params)[2] for src in (name, path, data)]
    for plan in plans:
        assert [t["params"] for t in plan] == [
            {"materials.sand.friction_angle": 25, "solver.cfl": 0.3},
            {"materials.sand.friction_angle": 35, "solver.cfl": 0.3}]
        assert [t["folder"] for t in plan] == ["000_friction_angle=25_cfl=0.3",
                                              "001_friction_angle=35_cfl=0.3"]
        assert [parse_scene(t["text"]).materials["sand"].friction_angle for t in plan] == [25, 35]
    assert plans[0][1]["text"] == plans[1][1]["text"] == plans[2][1]["text"]


@pytest.mark.parametrize("name", mlsrk.scenes.names())
def test_toml_dumps_round_trips_every_builtin_scene(name):
    with open(mlsrk.scenes.path(name), "rb") as f:
        data = tomllib.load(f)
    assert tomllib.loads(sweeps.toml_dumps(copy.deepcopy(data))) == data


def test_parse_values():
    assert sweeps.parse_values("0.2,0.4") == [0.2, 0.4]
    assert sweeps.parse_values("25, 35") == [25, 35]
    assert sweeps.parse_values("[0, -9.81],[0, -4.9]") == [[0, -9.81], [0, -4.9]]
    assert sweeps.parse_values("galerkin,number_density") == ["galerkin", "number_density"]
    assert sweeps.parse_values('true,"a,b"') == [True, "a,b"]
    with pytest.raises(ValueError, match="empty value"):
        sweeps.parse_values("0.2,,0.4")


def test_import_mlsrk_does_not_need_dask(tmp_path):
    code = ("import sys\n"
            "for m in ('dask', 'distributed', 'pandas'): sys.modules[m] = None\n"
            "import mlsrk\n"
            "assert 'solver.cfl' in mlsrk.sweep_keys('default')\n"
            "try:\n"
            "    mlsrk.sweep('default', {'solver.cfl': [0.4]}, output=sys.argv[1])\n"
            "except ImportError as e:\n"
            "    print(e)\n")
    r = subprocess.run([sys.executable, "-c", code, str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert 'pip install "mlsrk[sweep]"' in r.stdout
    assert not (tmp_path / "o").exists()


@pytest.fixture
def keep_threads():
    n = mlsrk.get_num_threads()
    yield
    mlsrk.set_num_threads(n)


def test_sweep_on_a_client_with_metrics(tmp_path, keep_threads):
    """A Client of the caller's own is used and left open; metrics add columns."""
    from distributed import Client, LocalCluster

    def metrics(sim):
        return {"momentum_y": float(sim.momentum()[1]), "n": sim.num_particles}

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address=":0") as cluster, Client(cluster) as client:
        table = mlsrk.sweep(tomllib.loads(TINY), {"output.fps": [10, 20]}, client=client,
                            output=tmp_path / "o", until=UNTIL, metrics=metrics)
        assert client.status == "running"
    assert list(table["frames"]) == [2, 3]  # t = 0, 0.1 and t = 0, 0.05, 0.1
    assert list(table["n"]) == list(table["particles"]) == [33, 33]
    assert table.columns.get_loc("momentum_y") < table.columns.get_loc("results")


def test_dead_worker_is_a_failed_row(tmp_path):
    """A run that kills its worker process (here on purpose, as a crash would) gives a
    failed row naming the lost worker; the other run still completes."""
    import dask

    def metrics(sim):
        if sim.params.cfl > 0.45:
            os._exit(3)
        return {}

    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        table = mlsrk.sweep(tomllib.loads(TINY), {"solver.cfl": [0.4, 0.5]}, workers=1,
                            output=tmp_path / "o", until=UNTIL, metrics=metrics)
    assert list(table["status"]) == ["ok", "failed"]
    assert table["error"][1].startswith("KilledWorker"), table["error"][1]
    assert table["solver.cfl"][1] == 0.5


def test_mesh_files_become_absolute(tmp_path):
    (tmp_path / "scene").mkdir()
    scene = tmp_path / "scene" / "mesh.toml"
    scene.write_text('dim = 3\nspacing = 0.1\nend_time = 0.1\n[materials.a]\ntype = "Fluid"\n'
                     'density = 1000.0\nbulk_modulus = 1e5\n[[bodies]]\nmaterial = "a"\n'
                     'shape = "mesh"\nfile = "bunny.obj"\n')
    data, file = sweeps._scene_source(str(scene))
    assert data["bodies"][0]["file"] == str(tmp_path / "scene" / "bunny.obj")
    assert file == str(scene)
