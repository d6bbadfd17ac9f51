"""Per-particle fields are declared once, in the core's table (particles.hpp,
for_each_field, and particle_fields.hpp): the solver's views, Simulation's properties,
frames of results files (with their units), checkpoints and the scene files' [output]
fields all follow it."""

import numpy as np
import pytest

import mlsrk
from mlsrk import fields
from mlsrk.checkpoint import STATE_FIELDS as CHECKPOINT_FIELDS
from mlsrk.materials import MAX_PHASES
from mlsrk.scene_file import parse_scene

from _scene_util import TINY

SHAPES = {"scalar": lambda n, d: (n,), "vector": lambda n, d: (n, d),
          "matrix": lambda n, d: (n, d, d), "phases": lambda n, d: (n, MAX_PHASES)}


def mixed_sand(dim=2):
    sim = mlsrk.Simulation(dim=dim, spacing=0.05, domain=((0.0,) * dim, (0.5,) * dim))
    wet = mlsrk.Mixture((mlsrk.Sand(), mlsrk.Fluid(density=1000.0, bulk_modulus=1e5)))
    sim.add(mlsrk.Box((0.0,) * dim, (0.2,) * dim), wet, concentration=(0.7, 0.3))
    return sim


@pytest.mark.parametrize("dim", [2, 3])
def test_state_fields_are_views_of_the_declared_shape(dim):
    sim = mixed_sand(dim)
    n = sim.num_particles
    for f in fields.CORE_FIELDS:
        if not f["checkpoint"]:
            continue
        view = getattr(sim._solver, f["name"])
        assert view.shape == SHAPES[f["shape"]](n, dim), f["name"]
        assert view.dtype == np.dtype(f["dtype"]), f["name"]
        if f["name"] != "concentrations":  # Simulation's is cut to the scene's phases
            assert getattr(sim, f["name"]).base is not None, f["name"]  # a view, not a copy
        assert f["doc"], f["name"]


def test_frames_hold_the_table_fields_with_units(tmp_path):
    """A results file of a mixture scene holds every frame field of the table, plastic_J
    and concentration among them, with the table's units."""
    sim = mixed_sand()
    want = [f["frame_name"] for f in fields.CORE_FIELDS if f["frame_name"]]
    assert sim.field_names() == want
    sim.run(0.01, fps=200, output=str(tmp_path / "r.vtkhdf"), progress=False)
    res = mlsrk.read_results(str(tmp_path / "r.vtkhdf"))
    assert list(res.field_names) == want
    units = {f["frame_name"]: f["unit"].replace("^d", "²") for f in fields.CORE_FIELDS}
    for name, info in res.fields.items():
        assert info.units == units[name], name


def test_plain_scene_leaves_out_plastic_and_mixture_fields():
    sim = mlsrk.Simulation(dim=2, spacing=0.05)
    sim.add(mlsrk.Box((0, 0), (0.2, 0.2)), mlsrk.Fluid(density=1000.0, bulk_modulus=1e5))
    names = sim.field_names()
    assert "plastic_J" not in names and "concentration" not in names
    assert set(names) == {f["frame_name"] for f in fields.CORE_FIELDS
                          if f["frame_name"] and f["when"] == "always"}


def test_checkpoints_hold_the_state_fields(tmp_path):
    import h5py
    sim = mixed_sand()
    sim.save_checkpoint(tmp_path / "c.h5")
    with h5py.File(tmp_path / "c.h5") as f:
        assert tuple(f["particles"]) == tuple(sorted(fields.STATE_FIELDS))
    assert CHECKPOINT_FIELDS == fields.STATE_FIELDS


def test_scene_output_fields_accept_every_frame_field():
    """The scene file's [output] fields list is the table's (concentration included)."""
    s = parse_scene(TINY.replace("[output]\n",
                                 '[output]\nfields = ["velocity", "concentration", "plastic_J"]\n'))
    assert s.output["fields"] == ["velocity", "concentration", "plastic_J"]
