"""Material models are declared once, in the core's table (material_models.hpp): the
Python classes (fields, order, defaults, docs, paper) are generated from it, the core
checks their values (errors name the parameter, the value and the range), the scene files
take their parameters, and which phases may mix is one rule that Mixture and the solver
share. A toy row run through the class generator gets a class like the built-in ones."""

import dataclasses
import itertools
import math

import pytest

import mlsrk
from mlsrk import _core, materials
from mlsrk.materials import MODELS
from mlsrk.scene_file import parse_scene

from _scene_util import TINY

EXAMPLE = {"Fluid": dict(density=1000.0, bulk_modulus=1e5),
           "NeoHookean": dict(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3)}


def make(name, **kw):
    return getattr(mlsrk, name)(**{**EXAMPLE.get(name, {}), **kw})


@pytest.mark.parametrize("name", list(MODELS))
def test_class_follows_the_table(name):
    cls, model = getattr(mlsrk, name), MODELS[name]
    fields = dataclasses.fields(cls)
    assert [f.name for f in fields] == [p["name"] for p in model["params"]]
    for f, p in zip(fields, model["params"]):
        if p["required"]:
            assert f.default is dataclasses.MISSING, f.name
        else:
            assert f.default == p["default"] or (f.default is None and p["default"] is None), f.name
        assert p["doc"] and p["name"] in cls.__doc__
    assert cls.paper == model["paper"] and (not model["paper"] or model["paper"] in cls.__doc__)
    assert cls in materials.MODEL_CLASSES and (cls in materials.PLASTIC) == model["plastic"]
    assert cls.fluid == model["fluid"] == (name == "Fluid")  # the laws' flags (material_laws.hpp)
    assert cls.flows == model["flows"] == (name != "NeoHookean")
    m = make(name)
    assert m.to_core().kind == model["kind"] and m.sound_speed == m.to_core().sound_speed()


@pytest.mark.parametrize("name,param", [(m, p["name"]) for m in MODELS for p in MODELS[m]["params"]
                                        if p["kind"] == "real"])
def test_out_of_range_value_names_parameter_value_and_range(name, param):
    info = next(p for p in MODELS[name]["params"] if p["name"] == param)
    bad = info["lo"] if info["lo_open"] else info["lo"] - 1.0
    kw = {param: bad}
    if param in ("dynamic_friction_angle", "grain_diameter"):
        kw = {"dynamic_friction_angle": 40.0, "grain_diameter": 1e-3, **kw}
    with pytest.raises(ValueError) as e:
        make(name, **kw)
    msg = str(e.value)
    print(msg)
    assert msg.startswith(param) and repr(float(bad)) in msg


@pytest.mark.parametrize("name", list(MODELS))
def test_every_parameter_is_a_scene_key(name):
    m = make(name)
    keys = "\n".join(f"{k} = {str(v).lower() if isinstance(v, bool) else v}"
                     for k, v in dataclasses.asdict(m).items() if v is not None)
    text = TINY.replace('[materials.water]\ntype = "Fluid"\ndensity = 1000.0\nbulk_modulus = 2.0e5\n',
                        f'[materials.water]\ntype = "{name}"\n{keys}\n')
    scene = parse_scene(text)
    assert scene.materials["water"] == m


def test_one_mixing_rule():
    """Mixture (Python) and Solver.add_material (C++) accept the same phase pairs: the core's
    may_join_mixture."""
    for a, b in itertools.product(MODELS, repeat=2):
        pa, pb = make(a), make(b, density=900.0)
        try:
            mix = mlsrk.Mixture((pa, pb))
            python_ok = True
        except ValueError:
            python_ok = False
        sim = mlsrk.Simulation(dim=2, spacing=0.05)
        ia, ib = (sim._solver.add_material(p.to_core()) for p in (pa, pb))
        kind = (pa if not isinstance(pa, mlsrk.Fluid) else pb).to_core().kind
        core = pa.to_core()
        core.kind, core.phases, core.phase_material = kind, 2, [ia, ib, 0, 0]
        try:
            sim._solver.add_material(core)
            core_ok = True
        except ValueError:
            core_ok = False
        rule = all(_core.may_join_mixture(kind, p.to_core().kind) for p in (pa, pb))
        assert python_ok == core_ok == rule, (a, b, python_ok, core_ok, rule)


def test_a_toy_row_becomes_a_material_class():
    """What the table gives Python for a new row: a dataclass with the row's fields,
    defaults, docs and paper (its to_core needs the row in the core's table)."""
    row = {"name": "ToyGel", "paper": "toy_gel_2026", "kind": _core.MaterialKind.NeoHookean,
           "plastic": False, "fluid": False, "flows": False, "granular": False, "fluid_phases": True, "doc": "A toy gel.",
           "params": [dict(MODELS["NeoHookean"]["params"][0]),
                      {"name": "stiffness", "required": False, "default": 2.0, "lo": 0.0,
                       "hi": math.inf, "lo_open": True, "hi_open": False, "unit": "Pa",
                       "doc": "how stiff", "kind": "real", "optional": False,
                       "true_value": math.nan}]}
    cls = materials._material_class(row)
    assert cls.__name__ == "ToyGel" and cls.paper == "toy_gel_2026"
    assert [f.name for f in dataclasses.fields(cls)] == ["density", "stiffness"]
    assert "stiffness: how stiff (Pa, > 0; default 2.0)" in cls.__doc__
    with pytest.raises(ValueError, match="unknown material model ToyGel"):
        cls(density=1.0)  # until the row is in material_models.hpp
