"""Scene files: every built-in parses and builds, and each kind of mistake gives an error
naming the file and the key path."""

import numpy as np
import pytest

import mlsrk
from mlsrk import scenes
from mlsrk.scene_file import SceneError, load_scene, parse_scene

from _scene_util import TINY, write_tiny


@pytest.mark.parametrize("name", scenes.names())
def test_builtin_scene_builds(name):
    scene = scenes.load(name)
    assert scene.name == name and scene.description
    sim = scene.build(resolution=0.5)
    assert sim.num_particles > 0 and sim.dim == scene.dim
    print(name, sim.num_particles)


def test_expected_builtins_present():
    assert {"default", "dam_break_2d", "dam_break_3d", "elastic_block_drop", "galton_board",
            "elastic_into_fluid", "sand_column_collapse", "snowball", "clay_impact",
            "starch_dissolution", "sand_ball_into_pool_3d", "wet_paper_tear",
            "biscuit_dunk", "sand_column_collapse_3d", "elastic_into_fluid_3d", "snowball_3d",
            "showcase_3d"} <= set(scenes.names())


def test_every_builtin_scene_has_a_picture_in_the_readme():
    """Issue 17: each built-in scene has a picture (scripts/scene_images.py) in the README."""
    import pathlib
    root = pathlib.Path(__file__).resolve().parents[1]
    readme = (root / "README.md").read_text(encoding="utf-8")
    missing = [n for n in scenes.names() if f"![](docs/images/{n}.png)" not in readme
               or not (root / "docs" / "images" / f"{n}.png").is_file()]
    assert not missing, missing


def test_showcase_has_1e5_particles():
    """Issue 17 asks for a 3D multi-material showcase of at least 1e5 particles: count them
    at resolution 1 (building only; running it takes tens of minutes, docs/gallery.md)."""
    scene = scenes.load("showcase_3d")
    sim = scene.build(threads=1)
    kinds = {type(m).__name__ for m in scene.materials.values()}
    print(sim.num_particles, sorted(kinds))
    assert sim.dim == 3 and sim.num_particles >= 100_000
    assert {"Fluid", "Sand", "NeoHookean", "VonMises"} <= kinds


# The resolution the quick run below uses: half, but a quarter for the 1e5-particle
# showcase (12 600 particles at half took 8 s; 1 600 at a quarter take about 1 s).
QUICK_RESOLUTION = {"showcase_3d": 0.25}


@pytest.mark.parametrize("name", scenes.names())
def test_builtin_scene_runs_and_renders(name, tmp_path):
    """Every built-in scene runs a few steps the way `mlsrk run NAME` does (at half the
    resolution), stays finite and inside its domain, and renders in its own colouring."""
    from mlsrk.render import render_png
    from mlsrk.runner import run_scene
    scene = scenes.load(name)
    files = run_scene(scene, resolution=QUICK_RESOLUTION.get(name, 0.5), until=0.002, fps=1000, out_dir=tmp_path,
                      threads=1, progress=False, checkpoint_every=0, log=lambda *a: None)
    res = mlsrk.read_results(files.results)
    last = res[-1]
    print(name, res.num_particles[-1], "particles", files.summary.steps, "steps")
    assert res.num_frames == 3 and files.summary.steps >= 1
    assert np.all(np.isfinite(last.positions)) and np.all(np.isfinite(last["velocity"]))
    lo, hi = np.asarray(res.attributes["domain"], float)
    assert np.all(last.positions >= lo - 1e-9) and np.all(last.positions <= hi + 1e-9)
    from PIL import Image
    img = np.asarray(Image.open(render_png(files.results, tmp_path / "p.png", width=200)))
    assert img.shape[1] == 200 and img.std() > 5


def test_tiny_scene_matches_python_api(tmp_path):
    """The scene file builds the same particles as the equivalent Python calls."""
    sim = load_scene(write_tiny(tmp_path)).build()
    ref = mlsrk.Simulation(dim=2, spacing=0.05, domain=((0, 0), (0.6, 0.4)))
    ref.add(mlsrk.Box((0, 0), (0.2, 0.3)), mlsrk.Fluid(density=1000.0, bulk_modulus=2e5))
    ref.set_hydrostatic()
    ref.add(mlsrk.Sphere((0.42, 0.2), 0.08),
            mlsrk.NeoHookean(density=800.0, youngs_modulus=1e5, poisson_ratio=0.3),
            velocity=(-0.5, 0.0))
    ref.add_collider(mlsrk.Box((0.5, 0.0), (0.6, 0.1)))
    for name in ("positions", "velocities", "F", "masses", "material_ids"):
        np.testing.assert_array_equal(getattr(sim, name), getattr(ref, name), err_msg=name)
    assert sim.describe()["colliders"] == ref.describe()["colliders"]


def test_solver_options_reach_the_simulation():
    """[solver] keys become Simulation parameters (damping among them)."""
    sim = parse_scene(TINY + "\n[solver]\ndamping = 5.0\ncfl = 0.3\n").build()
    assert sim.params.damping == 5.0 and sim.params.cfl == 0.3
    assert sim.describe()["damping"] == 5.0
    sim = parse_scene(TINY + '\n[solver]\nconservative = false\nfluid_pressure = "galerkin"\n'
                      'filter = 0.2\n').build()  # both away from their defaults
    assert not sim.params.conservative and sim.params.fluid_pressure == "galerkin" and sim.params.filter == 0.2
    assert sim.describe()["fluid_pressure"] == "galerkin" and not sim.describe()["conservative"]


def _err(tmp_path, text):
    p = write_tiny(tmp_path, text, "bad.toml")
    with pytest.raises(SceneError) as e:
        load_scene(p)
    msg = str(e.value)
    print(msg)
    assert str(p) in msg, msg
    return e.value, msg


CASES = [
    # (description, edit of TINY, expected key path, expected words)
    ("unknown top-level key", lambda s: s.replace("dim = 2", "dim = 2\nresolutoin = 3"),
     "resolutoin", "unknown key"),
    ("unknown key in a body", lambda s: s.replace("hydrostatic = true", "hydrostatic = true\nradius = 2"),
     "bodies[0].radius", "unknown key"),
    ("misspelt required key", lambda s: s.replace("spacing = 0.05", "spacng = 0.05"),
     "spacing", "missing (required); the file has 'spacng': did you mean 'spacing'?"),
    ("misspelt optional key", lambda s: s.replace("hydrostatic = true", "hydrostatc = true"),
     "bodies[0].hydrostatc", "unknown key (did you mean 'hydrostatic'?"),
    ("wrong type", lambda s: s.replace("spacing = 0.05", 'spacing = "fine"'),
     "spacing", "expected a number"),
    ("wrong vector length", lambda s: s.replace("hi = [0.6, 0.4]", "hi = [0.6, 0.4, 1.0]"),
     "domain.hi", "array of 2 numbers"),
    ("missing key", lambda s: s.replace("end_time = 0.1", ""), "end_time", "missing"),
    ("missing material parameter", lambda s: s.replace("poisson_ratio = 0.3", ""),
     "materials.rubber.poisson_ratio", "missing"),
    ("bad material parameter", lambda s: s.replace("poisson_ratio = 0.3", "poisson_ratio = 0.7"),
     "materials.rubber.poisson_ratio", "poisson_ratio must be in"),
    ("unknown material parameter", lambda s: s.replace("poisson_ratio = 0.3", "poisson_ratio = 0.3\nyoung = 3"),
     "materials.rubber.young", "unknown parameter of NeoHookean"),
    ("unknown material type", lambda s: s.replace('type = "Fluid"', 'type = "Water"'),
     "materials.water.type", "unknown material type"),
    ("undefined material", lambda s: s.replace('material = "rubber"', 'material = "steel"'),
     "bodies[1].material", "unknown material 'steel'"),
    ("bad choice", lambda s: s.replace('walls = "separate"', 'walls = "bouncy"'),
     "domain.walls", "expected one of"),
    ("bad solver option", lambda s: s + "\n[solver]\nblending = 2.0\n",
     "solver.blending", "blending"),
    ("negative damping", lambda s: s + "\n[solver]\ndamping = -1.0\n",
     "solver.damping", "expected >= 0"),
    ("unknown fluid pressure", lambda s: s + '\n[solver]\nfluid_pressure = "sph"\n',
     "solver.fluid_pressure", "number_density"),
    ("conservative not a boolean", lambda s: s + "\n[solver]\nconservative = 1\n",
     "solver.conservative", "conservative"),
    ("bad shape", lambda s: s.replace('shape = "sphere"', 'shape = "cone"'),
     "bodies[1].shape", "expected one of"),
    ("negative radius", lambda s: s.replace("radius = 0.08", "radius = -0.08"),
     "bodies[1].radius", "expected > 0"),
    ("mesh in 2D", lambda s: s.replace('shape = "sphere"', 'shape = "mesh"'),
     "bodies[1].shape", "dim = 3"),
    ("bad output field", lambda s: s.replace("fps = 20", 'fps = 20\nfields = ["speed"]'),
     "output.fields", "unknown entries"),
]


@pytest.mark.parametrize("what,edit,key,words", CASES, ids=[c[0] for c in CASES])
def test_scene_errors_name_file_and_key(tmp_path, what, edit, key, words):
    text = edit(TINY)
    assert text != TINY
    err, msg = _err(tmp_path, text)
    assert err.key == key, msg
    assert f": {key}: " in msg and words in msg, msg


def test_toml_syntax_error_names_file(tmp_path):
    err, msg = _err(tmp_path, TINY.replace("dim = 2", "dim = = 2"))
    assert "not valid TOML" in msg and "line" in msg


def test_missing_file():
    with pytest.raises(SceneError, match="cannot read"):
        load_scene("/nonexistent/scene.toml")


def test_new_material_types_plug_in_by_name():
    """A material class registered (or exported by mlsrk) is usable by its name."""
    from dataclasses import dataclass
    from mlsrk.scene_file import register_material, _REGISTERED

    @dataclass(frozen=True)
    class Goo(mlsrk.Fluid):
        pass

    register_material("Goo", Goo)
    try:
        s = parse_scene(TINY.replace('type = "Fluid"', 'type = "Goo"'), "goo.toml")
        assert type(s.materials["water"]) is Goo
    finally:
        del _REGISTERED["Goo"]


def test_several_collider_centers():
    s = parse_scene(TINY.replace('[[colliders]]\nshape = "box"\nlo = [0.5, 0.0]\nhi = [0.6, 0.1]',
                                 '[[colliders]]\nshape = "cylinder"\nradius = 0.02\n'
                                 'centers = [[0.3, 0.35], [0.4, 0.35]]'), "c.toml")
    assert len(s.colliders[0]["shapes"]) == 2
    assert len(s.build()._colliders) == 2


MIXED = """
dim = 2
spacing = 0.05
end_time = 0.02

[domain]
lo = [0, 0]
hi = [0.6, 0.4]

[materials.sand]
type = "Sand"

[materials.water]
type = "Fluid"
density = 1000.0
bulk_modulus = 2e5

[materials.wet_sand]
type = "Mixture"
phases = ["sand", "water"]
rule = "linear"

[phase_field]
kappa = 1e-6
mobility = 0.05
free_energy = "quadratic"
mobility_model = "constant"

[[bodies]]
material = "wet_sand"
shape = "box"
lo = [0, 0]
hi = [0.3, 0.2]
concentration = [1, 0]

[[bodies]]
material = "wet_sand"
shape = "box"
lo = [0.3, 0]
hi = [0.6, 0.2]
concentration = [0, 1]
"""


def test_mixture_and_phase_field_from_a_scene_file():
    scene = parse_scene(MIXED, "mixed.toml")
    sim = scene.build()
    assert isinstance(sim.phase_field, mlsrk.PhaseField) and sim.phase_field.kappa == 1e-6
    totals0 = sim.phase_field_totals()
    np.testing.assert_allclose(totals0, [0.06, 0.06])
    sim.advance(scene.end_time)
    np.testing.assert_allclose(sim.phase_field_totals(), totals0, rtol=1e-12)
    assert sim.timings["phase_field"] > 0
    near = np.abs(sim.positions[:, 0] - 0.3) < 0.05  # the columns beside the interface mixed
    assert np.all((sim.concentrations[near, 1] > 0.1) & (sim.concentrations[near, 1] < 0.9))


@pytest.mark.parametrize("edit,key,words", [
    (lambda s: s.replace('phases = ["sand", "water"]', 'phases = ["sand", "oil"]'),
     "materials.wet_sand.phases", "unknown phase material 'oil'"),
    (lambda s: s.replace("kappa = 1e-6\n", ""), "phase_field.kappa", "missing"),
    (lambda s: s.replace("mobility = 0.05", "mobility = -1.0"), "phase_field.mobility", "mobility"),
    (lambda s: s.replace('free_energy = "quadratic"', 'free_energy = "quadratic"\nwidth = 3'),
     "phase_field.width", "unknown key"),
    (lambda s: s.replace("concentration = [0, 1]", "concentration = [0.5, 0.6]"),
     "bodies[1].concentration", "sum to 1"),
    (lambda s: s.replace('material = "wet_sand"\nshape = "box"\nlo = [0, 0]',
                         'material = "water"\nshape = "box"\nlo = [0, 0]'),
     "bodies[0].concentration", "only for Mixture"),
])
def test_mixture_scene_errors(tmp_path, edit, key, words):
    text = edit(MIXED)
    assert text != MIXED
    err, msg = _err(tmp_path, text)
    assert err.key == key, msg
    assert words in msg, msg


def test_material_names_follow_the_simulation_order():
    """Labels of the material field: the snowball scene lists snow before packed_snow,
    but its first body (the ball, packed_snow) makes packed_snow material 0; a Mixture's
    phases come before it."""
    for name, expect in (("snowball", ["packed_snow", "snow"]),
                         ("starch_dissolution", ["starch", "water", "starch_in_water"])):
        scene = scenes.load(name)
        sim = scene.build(resolution=0.5, threads=1)
        assert scene.material_names() == expect
        assert [scene.materials[n] for n in expect] == sim.materials
        assert scene.describe()["material_names"] == expect
