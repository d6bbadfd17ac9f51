"""Solver parameters are declared once, in the core's table (solver_params.hpp): the
Simulation's keyword arguments, the scene files' [solver] keys, results-file attributes and
docs/parameters.md all follow it, with the same defaults, and a bad value of any
parameter is refused naming the parameter, the value and its range."""

import inspect
import math
import os

import pytest

import mlsrk
from mlsrk import _core
from mlsrk.parameters import SOLVER_PARAMETERS, reference
from mlsrk.scene_file import SceneError, parse_scene

from _scene_util import TINY

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _other_value(row):
    """A valid value of the parameter different from its default."""
    if row["kind"] == "bool":
        return not row["default"]
    if row["kind"] == "choice":
        return next(c for c in row["choices"] if c != row["default"])
    hi = row["hi"] if math.isfinite(row["hi"]) else row["default"] + 10.0
    v = 0.5 * (row["default"] + hi)
    return int(v) + 1 if row["kind"] == "int" else v


def test_core_defaults_are_the_simulation_defaults():
    sig = inspect.signature(mlsrk.Simulation)
    core = _core.SolverParams()
    sim = mlsrk.Simulation()
    for name, row in SOLVER_PARAMETERS.items():
        assert sig.parameters[name].default == row["default"] == getattr(core, name), name
        assert getattr(sim.params, name) == row["default"], name
        assert name in mlsrk.Simulation.__doc__, name


@pytest.mark.parametrize("name", [n for n in SOLVER_PARAMETERS if n != "spacing"])
def test_every_parameter_is_a_scene_key_and_recorded(name):
    """Each parameter set in a scene's [solver] reaches the simulation and its
    describe() (the attributes of results files), with every other parameter recorded
    at its default."""
    value = _other_value(SOLVER_PARAMETERS[name])
    toml = repr(value).lower() if isinstance(value, bool) else (
        f'"{value}"' if isinstance(value, str) else repr(value))
    sim = parse_scene(TINY + f"\n[solver]\n{name} = {toml}\n").build()
    assert getattr(sim.params, name) == value
    d = sim.describe()
    assert d[name] == value
    assert all(k in d for k in SOLVER_PARAMETERS), [k for k in SOLVER_PARAMETERS if k not in d]


@pytest.mark.parametrize("name", [n for n, r in SOLVER_PARAMETERS.items()
                                  if r["kind"] in ("real", "int")])
def test_out_of_range_names_parameter_value_and_range(name):
    row = SOLVER_PARAMETERS[name]
    bad = row["lo"] - 1.0 if not row["lo_open"] else row["lo"]
    bad = int(bad) if row["kind"] == "int" else bad
    kw = {"spacing": bad} if name == "spacing" else {name: bad}
    with pytest.raises(ValueError) as e:
        mlsrk.Simulation(**kw)
    msg = str(e.value)
    print(msg)
    assert msg.startswith(name) and repr(bad) in msg and row["range"] in msg
    if name != "spacing":
        with pytest.raises(SceneError) as e:
            parse_scene(TINY + f"\n[solver]\n{name} = {bad!r}\n")
        assert f"solver.{name}" in str(e.value) and repr(bad) in str(e.value)


def test_unknown_keyword_is_refused():
    with pytest.raises(TypeError, match="bogus"):
        mlsrk.Simulation(bogus=1.0)


def test_docs_list_the_table():
    """docs/parameters.md is mlsrk.parameters.reference() (regenerate it with
    `python -c "import mlsrk.parameters as p; print(p.reference(), end='')"`)."""
    with open(os.path.join(ROOT, "docs", "parameters.md"), encoding="utf-8") as f:
        text = f.read()
    assert reference() in text
