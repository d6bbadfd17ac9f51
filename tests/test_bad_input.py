"""Catalogue of bad inputs (issue 14): every mistake a user can make through the Python
API, a scene file, the command line or a damaged file ends in a clear error (its type,
and a message naming the culprit: the parameter and its value, or the file and key),
never in a crash, a hang, a silently wrong run or a destroyed file. Fault tests at the
end: a full disk (ulimit -f), two writers of one results file, a run killed with -9.

Scenes are tiny (tens of particles) so that the whole file runs in well under a minute."""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
import warnings

import h5py
import numpy as np
import pytest

import mlsrk
from mlsrk import MlsrkWarning
from mlsrk.checkpoint import CheckpointError, load_checkpoint, read_checkpoint_meta
from mlsrk.cli import main
from mlsrk.output import FrameWriter, ResultsError, read_results
from mlsrk.scene_file import SceneError, load_scene

from _scene_util import TINY, write_tiny

HERE = os.path.dirname(os.path.abspath(__file__))
DOM = ((0.0, 0.0), (0.6, 0.4))
inf, nan = math.inf, math.nan


def W():
    return mlsrk.Fluid(density=1000.0, bulk_modulus=2e5)


def sim2(**kw):
    kw.setdefault("threads", 1)
    kw.setdefault("domain", DOM)
    return mlsrk.Simulation(dim=2, spacing=0.05, **kw)


def water(**kw):
    s = sim2(**kw)
    s.add(mlsrk.Box((0, 0), (0.2, 0.3)), W())
    return s


def stepped(edit):
    """A tiny water column, one step, the state edited through a view, then a step."""
    def run():
        s = water()
        s.step()
        edit(s)
        s.step()
    return run


def mixture_sim(pf):
    s = sim2(phase_field=pf)
    s.add(mlsrk.Box((0, 0), (0.2, 0.3)), mlsrk.Mixture((W(), W())), concentration=[0.5, 0.5])
    return s


def call(f, *a, **k):
    return lambda: f(*a, **k)


def check(exc_info, words):
    msg = str(exc_info.value)
    print(type(exc_info.value).__name__, msg)
    for w in words:
        assert w in msg, f"{w!r} not in: {msg}"


# --------------------------------------------------------------------------------- API
API = [
    # Simulation(...)
    ("dim 4", call(mlsrk.Simulation, dim=4), ValueError, "dim", "4"),
    ("dim str", call(mlsrk.Simulation, dim="2"), ValueError, "dim", "'2'"),
    ("dim bool", call(mlsrk.Simulation, dim=True), ValueError, "dim", "True"),
    ("spacing 0", call(mlsrk.Simulation, spacing=0.0), ValueError, "spacing", "0.0"),
    ("spacing negative", call(mlsrk.Simulation, spacing=-0.01), ValueError, "spacing", "-0.01"),
    ("spacing nan", call(mlsrk.Simulation, spacing=nan), ValueError, "spacing", "nan"),
    ("spacing str", call(mlsrk.Simulation, spacing="0.01"), ValueError, "spacing", "'0.01'"),
    ("kernel_scale 0.5", call(sim2, kernel_scale=0.5), ValueError, "kernel_scale", "0.5", "0.9"),
    ("kernel_scale 0.1", call(sim2, kernel_scale=0.1), ValueError, "kernel_scale", "0.1"),
    ("kernel_scale 5", call(sim2, kernel_scale=5.0), ValueError, "kernel_scale", "5.0"),
    ("regularization negative", call(sim2, regularization=-1e-3), ValueError, "regularization", "-0.001"),
    ("guard inf", call(sim2, guard=inf), ValueError, "guard", "inf"),
    ("blending 1.5", call(sim2, blending=1.5), ValueError, "blending", "1.5"),
    ("cfl 0", call(sim2, cfl=0.0), ValueError, "cfl", "0.0"),
    ("cfl 2", call(sim2, cfl=2.0), ValueError, "cfl", "2.0"),
    ("dt_max 0", call(sim2, dt_max=0.0), ValueError, "dt_max", "0.0"),
    ("mass_floor 0", call(sim2, mass_floor=0.0), ValueError, "mass_floor", "0.0"),
    ("contact_distance negative", call(sim2, contact_distance=-1.0), ValueError, "contact_distance", "-1.0"),
    ("reorder_interval 2.5", call(sim2, reorder_interval=2.5), ValueError, "reorder_interval", "2.5"),
    ("reorder_interval negative", call(sim2, reorder_interval=-1), ValueError, "reorder_interval", "-1"),
    ("shifting negative", call(sim2, shifting=-1.0), ValueError, "shifting", "-1.0"),
    ("damping nan", call(sim2, damping=nan), ValueError, "damping", "nan"),
    ("threads 2.7", call(sim2, threads=2.7), ValueError, "threads", "2.7"),
    ("threads 0", call(sim2, threads=0), ValueError, "threads", "0"),
    ("threads str", call(sim2, threads="4"), ValueError, "threads", "'4'"),
    ("threads bool", call(sim2, threads=True), ValueError, "threads", "True"),
    ("gravity nan", call(sim2, gravity=(nan, -9.81)), ValueError, "gravity", "nan"),
    ("gravity inf", call(sim2, gravity=(0.0, -inf)), ValueError, "gravity", "inf"),
    ("gravity 3 in 2D", call(sim2, gravity=(0, 0, -9.81)), ValueError, "gravity", "2 finite numbers"),
    ("gravity str", call(sim2, gravity="down"), ValueError, "gravity", "'down'"),
    ("domain short", call(sim2, domain=((0, 0), (1,))), ValueError, "domain hi", "(1,)"),
    ("domain nan", call(sim2, domain=((0, 0), (nan, 1))), ValueError, "domain hi", "nan"),
    ("domain hi below lo", call(sim2, domain=((1, 1), (0, 0))), ValueError, "domain", "hi > lo"),
    ("domain str", call(sim2, domain="box"), ValueError, "domain", "'box'"),
    ("periodic length", call(sim2, periodic=[True]), ValueError, "periodic", "[True]"),
    ("periodic str", call(sim2, periodic=["no", "no"]), ValueError, "periodic[0]", "'no'"),
    ("periodic without domain", call(mlsrk.Simulation, periodic=[True, False]), ValueError, "periodic", "domain"),
    ("periodic too short", call(sim2, domain=((0, 0), (0.2, 1)), periodic=[True, False]), ValueError, "periodic axis 0", "0.2"),
    ("walls choice", call(sim2, walls="bouncy"), ValueError, "walls", "'bouncy'"),
    ("wall_friction negative", call(sim2, wall_friction=-0.1), ValueError, "wall_friction", "-0.1"),
    ("phase_field str", call(sim2, phase_field="pf"), ValueError, "phase_field", "'pf'"),
    ("set_num_threads 1.5", call(mlsrk.set_num_threads, 1.5), ValueError, "n", "1.5"),
    # materials
    ("Fluid density 0", call(mlsrk.Fluid, density=0.0, bulk_modulus=1e5), ValueError, "density", "0.0"),
    ("Fluid density negative", call(mlsrk.Fluid, density=-1000.0, bulk_modulus=1e5), ValueError, "density", "-1000.0"),
    ("Fluid density str", call(mlsrk.Fluid, density="1000", bulk_modulus=1e5), ValueError, "density", "'1000'"),
    ("Fluid bulk_modulus nan", call(mlsrk.Fluid, density=1000.0, bulk_modulus=nan), ValueError, "bulk_modulus", "nan"),
    ("Fluid viscosity negative", call(mlsrk.Fluid, density=1e3, bulk_modulus=1e5, viscosity=-1.0), ValueError, "viscosity", "-1.0"),
    ("Fluid gamma 0.5", call(mlsrk.Fluid, density=1e3, bulk_modulus=1e5, gamma=0.5), ValueError, "gamma", "0.5"),
    ("Fluid volume_correction 2", call(mlsrk.Fluid, density=1e3, bulk_modulus=1e5, volume_correction=2.0), ValueError, "volume_correction", "2.0"),
    ("Fluid tension str", call(mlsrk.Fluid, density=1e3, bulk_modulus=1e5, tension="yes"), ValueError, "tension", "'yes'"),
    ("NeoHookean poisson 0.7", call(mlsrk.NeoHookean, density=1e3, youngs_modulus=1e5, poisson_ratio=0.7), ValueError, "poisson_ratio must be in (-1.0, 0.5), got 0.7"),
    ("NeoHookean poisson 0.5", call(mlsrk.NeoHookean, density=1e3, youngs_modulus=1e5, poisson_ratio=0.5), ValueError, "poisson_ratio", "0.5"),
    ("NeoHookean E 0", call(mlsrk.NeoHookean, density=1e3, youngs_modulus=0.0, poisson_ratio=0.3), ValueError, "youngs_modulus", "0.0"),
    ("Sand friction_angle 95", call(mlsrk.Sand, friction_angle=95.0), ValueError, "friction_angle", "95.0"),
    ("Sand friction_angle 0", call(mlsrk.Sand, friction_angle=0.0), ValueError, "friction_angle", "0.0"),
    ("Sand cohesion negative", call(mlsrk.Sand, cohesion=-1.0), ValueError, "cohesion", "-1.0"),
    ("Sand mu(I) half given", call(mlsrk.Sand, dynamic_friction_angle=40.0), ValueError, "grain_diameter", "40.0"),
    ("Sand dynamic below static", call(mlsrk.Sand, dynamic_friction_angle=20.0, grain_diameter=1e-3), ValueError, "dynamic_friction_angle", "20.0"),
    ("Sand volume_correction str", call(mlsrk.Sand, volume_correction="on"), ValueError, "volume_correction", "'on'"),
    ("Snow theta_c 1.5", call(mlsrk.Snow, theta_c=1.5), ValueError, "theta_c", "1.5"),
    ("VonMises yield_stress 0", call(mlsrk.VonMises, yield_stress=0.0), ValueError, "yield_stress", "0.0"),
    ("Mixture no phases", call(mlsrk.Mixture, ()), ValueError, "phases", "0"),
    ("Mixture snow and fluid", lambda: mlsrk.Mixture((mlsrk.Snow(), W())), ValueError, "phases", "Snow"),
    ("Mixture rule", lambda: mlsrk.Mixture((W(), W()), rule="avg"), ValueError, "rule", "'avg'"),
    ("Mixture yield_threshold 1", lambda: mlsrk.Mixture((W(), W()), yield_threshold=1.0), ValueError, "yield_threshold", "1.0"),
    ("PhaseField kappa 0", call(mlsrk.PhaseField, kappa=0.0, mobility=1.0), ValueError, "kappa", "0.0"),
    ("PhaseField mobility negative", call(mlsrk.PhaseField, kappa=1e-6, mobility=-1.0), ValueError, "mobility", "-1.0"),
    ("PhaseField free_energy", call(mlsrk.PhaseField, kappa=1e-6, mobility=1.0, free_energy="quartic"), ValueError, "free_energy", "'quartic'"),
    ("PhaseField phases 5", call(mlsrk.PhaseField, kappa=1e-6, mobility=1.0, phases=5), ValueError, "phases", "5"),
    ("PhaseField safety 0", call(mlsrk.PhaseField, kappa=1e-6, mobility=1.0, safety=0.0), ValueError, "safety", "0.0"),
    # shapes and colliders
    ("Box lo above hi", call(mlsrk.Box, (0, 1), (1, 0)), ValueError, "lo < hi", "axis 1"),
    ("Box nan", call(mlsrk.Box, (0, 0), (1, nan)), ValueError, "hi", "nan"),
    ("Sphere radius 0", call(mlsrk.Sphere, (0, 0), 0.0), ValueError, "radius", "0.0"),
    ("Sphere center str", call(mlsrk.Sphere, "c", 1.0), ValueError, "center", "'c'"),
    ("Cylinder 2D height", call(mlsrk.Cylinder, (0, 0), 1.0, 2.0), ValueError, "height", "2.0"),
    ("Cylinder axis 3", call(mlsrk.Cylinder, (0, 0, 0), 1.0, 1.0, 3), ValueError, "axis", "3"),
    ("Plane normal up", call(mlsrk.Plane, (0, 0), "up"), ValueError, "normal", "'up'"),
    ("Plane normal zero", call(mlsrk.Plane, (0, 0), (0, 0)), ValueError, "normal", "(0, 0)"),
    ("Plane point and normal", call(mlsrk.Plane, (0, 0, 0), (0, 1)), ValueError, "point", "(0, 0, 0)"),
    ("collider contact", lambda: water().add_collider(mlsrk.Sphere((0.4, 0.2), 0.05), contact="bouncy"), ValueError, "contact", "'bouncy'"),
    ("collider friction", lambda: water().add_collider(mlsrk.Sphere((0.4, 0.2), 0.05), friction=-0.1), ValueError, "friction", "-0.1"),
    ("collider velocity 3 in 2D", lambda: water().add_collider(mlsrk.Sphere((0.4, 0.2), 0.05), velocity=(1, 2, 3)), ValueError, "velocity", "(1, 2, 3)"),
    ("collider velocity nan", lambda: water().add_collider(mlsrk.Sphere((0.4, 0.2), 0.05), velocity=(nan, 0)), ValueError, "velocity", "nan"),
    ("collider shape str", lambda: water().add_collider("sphere"), ValueError, "collider shape", "'sphere'"),
    ("collider inside str", lambda: water().add_collider(mlsrk.Sphere((0.4, 0.2), 0.05), inside="yes"), ValueError, "inside", "'yes'"),
    ("collider 3D in 2D", lambda: water().add_collider(mlsrk.Sphere((0.4, 0.2, 0.1), 0.05)), ValueError, "3D", "2D"),
    # bodies
    ("add velocity 3 in 2D", lambda: sim2().add(mlsrk.Box((0, 0), (0.2, 0.3)), W(), velocity=(1, 2, 3)), ValueError, "velocity", "(1, 2, 3)"),
    ("add velocity nan", lambda: sim2().add(mlsrk.Box((0, 0), (0.2, 0.3)), W(), velocity=(nan, 0)), ValueError, "velocity", "nan"),
    ("add velocity str", lambda: sim2().add(mlsrk.Box((0, 0), (0.2, 0.3)), W(), velocity="fast"), ValueError, "velocity", "'fast'"),
    ("add jitter 0.5", lambda: sim2().add(mlsrk.Box((0, 0), (0.2, 0.3)), W(), jitter=0.5), ValueError, "jitter", "0.5"),
    ("add seed negative", lambda: sim2().add(mlsrk.Box((0, 0), (0.2, 0.3)), W(), seed=-1), ValueError, "seed", "-1"),
    ("add seed float", lambda: sim2().add(mlsrk.Box((0, 0), (0.2, 0.3)), W(), seed=1.5), ValueError, "seed", "1.5"),
    ("add kinematic str", lambda: sim2().add(mlsrk.Box((0, 0), (0.2, 0.3)), W(), kinematic="yes"), ValueError, "kinematic", "'yes'"),
    ("add material str", lambda: sim2().add(mlsrk.Box((0, 0), (0.2, 0.3)), "water"), ValueError, "material", "'water'"),
    ("add 3D shape", lambda: sim2().add(mlsrk.Box((0, 0, 0), (0.2, 0.3, 0.1)), W()), ValueError, "3D", "2D"),
    ("add shape str", lambda: sim2().add("box", W()), ValueError, "shape", "'box'"),
    ("body outside the domain", lambda: sim2().add(mlsrk.Box((0.7, 0.0), (0.9, 0.2)), W()), ValueError, "body 0", "outside the domain"),
    ("body through a wall", lambda: sim2().add(mlsrk.Box((0.5, 0.0), (0.8, 0.2)), W(), name="slab"), ValueError, "slab", "outside the domain", "0.6"),
    ("bodies overlapping", lambda: water().add(mlsrk.Sphere((0.1, 0.15), 0.08), W()), ValueError, "body 1", "overlaps body 0", "Difference"),
    ("concentration on a Fluid", lambda: sim2().add(mlsrk.Box((0, 0), (0.2, 0.3)), W(), concentration=[1, 0]), ValueError, "concentration", "Fluid"),
    ("concentration sum", lambda: sim2().add(mlsrk.Box((0, 0), (0.2, 0.3)), mlsrk.Mixture((W(), W())), concentration=[0.5, 0.6]), ValueError, "concentration", "sum to 1"),
    ("positions nan", lambda: sim2().add_particles([[0.1, nan]], 1e-3, W()), ValueError, "positions", "nan"),
    ("volumes negative", lambda: sim2().add_particles([[0.1, 0.1]], -1e-3, W()), ValueError, "volumes", "-0.001"),
    ("positions shape", lambda: sim2().add_particles([[0.1, 0.1, 0.1]], 1e-3, W()), ValueError, "positions", "(1, 3)"),
    ("lattice too large", lambda: mlsrk.Simulation(dim=3, spacing=1e-4, domain=((0,) * 3, (1,) * 3)).add(mlsrk.Box((0,) * 3, (1, 1, 0.5)), W()), ValueError, "spacing=0.0001", "particles"),
    ("add after a step", lambda: (lambda s: (s.step(), s.add(mlsrk.Box((0.3, 0), (0.4, 0.1)), W())))(water()), ValueError, "before the first step"),
    # stepping
    ("step dt 0", lambda: water().step(0.0), ValueError, "dt", "0.0"),
    ("step dt negative", lambda: water().step(-1e-3), ValueError, "dt", "-0.001"),
    ("step dt nan", lambda: water().step(nan), ValueError, "dt", "nan"),
    ("step dt str", lambda: water().step("0.1"), ValueError, "dt", "'0.1'"),
    ("step without particles", lambda: sim2().step(), ValueError, "no particles"),
    ("advance nan", lambda: water().advance(nan), ValueError, "until", "nan"),
    ("advance inf", lambda: water().advance(inf), ValueError, "until", "inf"),
    ("advance -1", lambda: water().advance(-1.0), ValueError, "until", "-1.0"),
    ("advance into the past", lambda: (lambda s: (s.advance(0.02), s.advance(0.01)))(water()), ValueError, "until", "0.01", "0.02"),
    ("advance str", lambda: water().advance("1"), ValueError, "until", "'1'"),
    ("time step collapsed (density 1e-300)", lambda: (lambda s: (s.add(mlsrk.Box((0, 0), (0.2, 0.3)), mlsrk.Fluid(density=1e-300, bulk_modulus=2e5)), s.advance(1.0)))(sim2()), ValueError, "1e-300", "time steps", "MAX_STEPS"),
    ("run until nan", lambda: water().run(nan, progress=False), ValueError, "until", "nan"),
    ("run until now", lambda: water().run(0.0, progress=False), ValueError, "until", "0.0"),
    ("run fps 0", lambda: water().run(0.1, fps=0.0, progress=False), ValueError, "fps", "0.0"),
    ("run fps 1e9", lambda: water().run(1.0, fps=1e9, progress=False), ValueError, "fps=1000000000.0", "MAX_FRAMES"),
    ("run fps inf", lambda: water().run(1.0, fps=inf, progress=False), ValueError, "fps", "inf"),
    ("run unknown field", lambda: water().run(0.1, fields=["speed"], progress=False), ValueError, "fields", "'speed'"),
    ("run fields str", lambda: water().run(0.1, fields="velocity", progress=False), ValueError, "fields", "'velocity'"),
    ("collider 500 m/s", lambda: (lambda s: (s.add_collider(mlsrk.Sphere((0.45, 0.1), 0.05), velocity=(-500.0, 0.0)), s.step()))(water()), ValueError, "collider 0", "500 m/s", "dt_max"),
    ("body inside a solid collider", lambda: (lambda s: (s.add_collider(mlsrk.Sphere((0.1, 0.15), 0.08), name="peg"), s.step()))(water()), ValueError, "body 0", "inside the solid peg"),
    ("body outside its container", lambda: (lambda s: (s.add_collider(mlsrk.Box((0.0, 0.0), (0.1, 0.4)), inside=True), s.advance(0.01)))(water()), ValueError, "body 0", "outside the container collider 0"),
    ("phase field euler huge mobility", lambda: mixture_sim(mlsrk.PhaseField(kappa=1e-3, mobility=1e9, integrator="euler")).step(), ValueError, "mobility=1000000000.0", "evaluations per time step"),
    ("phase field rkl2 huge mobility", lambda: mixture_sim(mlsrk.PhaseField(kappa=1e-3, mobility=1e15)).advance(0.01), ValueError, "mobility=1000000000000000.0", "evaluations"),
    # writes through the state views, checked before the next step
    ("positions view nan", stepped(lambda s: s.positions.__setitem__((3, 0), nan)), ValueError, "sim.positions", "nan"),
    ("positions view inf", stepped(lambda s: s.positions.__setitem__((0, 1), inf)), ValueError, "sim.positions", "inf"),
    ("velocities view nan", stepped(lambda s: s.velocities.__setitem__((2, 1), nan)), ValueError, "sim.velocities", "nan"),
    ("rest_volumes view negative", stepped(lambda s: s.rest_volumes.__setitem__(1, -1e-3)), ValueError, "sim.rest_volumes", "-0.001"),
    ("masses view zero", stepped(lambda s: s.masses.__setitem__(1, 0.0)), ValueError, "sim.masses", "0.0"),
    ("material id out of range", stepped(lambda s: s.material_ids.__setitem__(0, 5)), ValueError, "sim.material_ids", "5"),
    ("material id negative", stepped(lambda s: s.material_ids.__setitem__(0, -1)), ValueError, "sim.material_ids", "-1"),
    ("duplicate ids", stepped(lambda s: s.ids.__setitem__(0, s.ids[1])), ValueError, "sim.ids", "appears 2 times"),
    ("id out of range", stepped(lambda s: s.ids.__setitem__(0, 10**6)), ValueError, "sim.ids", "1000000"),
    ("positions view nan before advance", lambda: (lambda s: (s.positions.__setitem__((0, 0), nan), s.advance(0.01)))(water()), ValueError, "sim.positions", "nan"),
    ("positions view nan before run", lambda: (lambda s: (s.positions.__setitem__((0, 0), nan), s.run(0.01, progress=False)))(water()), ValueError, "sim.positions", "nan"),
    # misspelt keywords: the name, the closest allowed one, all of them
    ("misspelt Simulation keyword", lambda: mlsrk.Simulation(filtr=0.3), TypeError, "'filtr'", "did you mean 'filter'", "allowed: dim"),
    ("misspelt material keyword", lambda: mlsrk.Fluid(density=1000.0, bulk_modulous=1e5), TypeError, "Fluid()", "'bulk_modulous'", "did you mean 'bulk_modulus'", "gamma"),
    ("misspelt NeoHookean keyword", lambda: mlsrk.NeoHookean(poisson=0.3), TypeError, "NeoHookean()", "did you mean 'poisson_ratio'"),
    ("misspelt shape keyword", lambda: mlsrk.Box(lo=(0, 0), high=(1, 1)), TypeError, "Box()", "'high'", "allowed: lo, hi"),
    ("misspelt add keyword", lambda: water().add(mlsrk.Box((0, 0), (0.1, 0.1)), mlsrk.Fluid(density=1000.0, bulk_modulus=1e5), jiter=0.1), TypeError, "Simulation.add()", "did you mean 'jitter'"),
    ("misspelt collider keyword", lambda: water().add_collider(mlsrk.Box((0, 0), (0.1, 0.1)), contac="slip"), TypeError, "did you mean 'contact'"),
    ("misspelt run keyword", lambda: water().run(0.01, fsp=30), TypeError, "Simulation.run()", "did you mean 'fps'"),
    ("misspelt phase-field keyword", lambda: mlsrk.PhaseField(kapa=1e-3), TypeError, "PhaseField()", "did you mean 'kappa'"),
]


@pytest.mark.parametrize("fn,exc,words", [pytest.param(c[1], c[2], c[3:], id=c[0]) for c in API])
def test_api(fn, exc, words):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MlsrkWarning)
        with pytest.raises(exc) as e:
            fn()
    check(e, words)


def test_memory_is_checked_before_allocating(monkeypatch):
    """A request larger than the machine's memory is refused before sampling: 10^6
    particles need ~1.7 GB; pretend 100 MB are free."""
    monkeypatch.setattr(mlsrk._validate, "available_memory", lambda: 100_000_000)
    s = mlsrk.Simulation(dim=2, spacing=1e-3, domain=((0, 0), (1, 1)))
    calls = []
    monkeypatch.setattr(mlsrk.shapes, "sample", lambda *a, **k: calls.append(a))
    with pytest.raises(ValueError) as e:
        s.add(mlsrk.Box((0, 0), (1, 1)), W())
    check(e, ["body 0", "spacing=0.001", "GB of memory", "100 MB available"])
    assert not calls and s.num_particles == 0


# ------------------------------------------------------------------------- warnings
WARN = [
    ("friction_angle in radians", lambda: mlsrk.Sand(friction_angle=0.6), "friction_angle=0.6", "34.38"),
    ("dynamic_friction_angle in radians", lambda: mlsrk.Sand(friction_angle=0.5, dynamic_friction_angle=0.6, grain_diameter=1e-3), "dynamic_friction_angle=0.6"),
    ("threads above the cores", lambda: sim2(threads=1000), "threads=1000", "cores"),
    ("set_num_threads above the cores", lambda: mlsrk.set_num_threads(1000), "n=1000", "cores"),
    ("step dt beyond stable", lambda: water().step(dt=1.0), "step(dt=1.0)", "stable time step"),
]


@pytest.mark.parametrize("fn,words", [pytest.param(c[1], c[2:], id=c[0]) for c in WARN])
def test_warnings(fn, words):
    with pytest.warns(MlsrkWarning) as rec:
        fn()
    msg = " ".join(str(r.message) for r in rec)
    print(msg)
    for w in words:
        assert w in msg, msg
    mlsrk.set_num_threads(1)


def test_thread_count_is_capped_to_the_cores():
    with pytest.warns(MlsrkWarning):
        s = sim2(threads=1000)
    assert s.threads == mlsrk._validate.cpu_count()
    mlsrk.set_num_threads(1)


def test_explicit_dt_beyond_stable_warns_once_and_energy_is_not_silent():
    s = mlsrk.Simulation(dim=2, spacing=0.05, domain=DOM, threads=1)
    s.add(mlsrk.Box((0.1, 0.1), (0.3, 0.3)),
          mlsrk.NeoHookean(density=1000.0, youngs_modulus=1e5, poisson_ratio=0.3))
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        try:
            for _ in range(20):
                s.step(dt=1.0)
        except mlsrk.DivergenceError:
            pass
    assert sum(issubclass(r.category, MlsrkWarning) for r in rec) == 1


# ------------------------------------------------------------------------ scene files
BOX_COLLIDER = 'shape = "box"\nlo = [0.5, 0.0]\nhi = [0.6, 0.1]'
SCENE = [
    # (id, old, new, key, words); parse or build errors, each a SceneError naming the key
    ("name with ..", 'name = "tiny"', 'name = "../../x/y"', "name", "'../../x/y'"),
    ("name absolute", 'name = "tiny"', 'name = "/tmp/evil"', "name", "'/tmp/evil'"),
    ("name hidden", 'name = "tiny"', 'name = ".tiny"', "name", "'.tiny'"),
    ("name empty", 'name = "tiny"', 'name = ""', "name", "''"),
    ("dim 4", "dim = 2", "dim = 4", "dim", "4"),
    ("spacing 0", "spacing = 0.05", "spacing = 0.0", "spacing", "0.0"),
    ("spacing nan", "spacing = 0.05", "spacing = nan", "spacing", "nan"),
    ("end_time inf", "end_time = 0.1", "end_time = inf", "end_time", "inf"),
    ("end_time negative", "end_time = 0.1", "end_time = -1.0", "end_time", "-1.0"),
    ("kernel_scale 0.5", "[domain]", "[solver]\nkernel_scale = 0.5\n\n[domain]", "solver.kernel_scale", "0.5"),
    ("gravity nan", "[domain]", "[solver]\ngravity = [nan, -9.81]\n\n[domain]", "solver.gravity", "nan"),
    ("gravity 3 entries", "[domain]", "[solver]\ngravity = [0.0, 0.0, -9.81]\n\n[domain]", "solver.gravity", "2 numbers"),
    ("cfl 2", "[domain]", "[solver]\ncfl = 2.0\n\n[domain]", "solver.cfl", "2.0"),
    ("reorder_interval 2.5", "[domain]", "[solver]\nreorder_interval = 2.5\n\n[domain]", "solver.reorder_interval", "2.5"),
    ("domain hi below lo", "hi = [0.6, 0.4]", "hi = [-0.6, 0.4]", "domain.hi", "hi > lo"),
    ("domain lo nan", "lo = [0.0, 0.0]\nhi = [0.6, 0.4]", "lo = [nan, 0.0]\nhi = [0.6, 0.4]", "domain.lo", "nan"),
    ("poisson_ratio 0.7", "poisson_ratio = 0.3", "poisson_ratio = 0.7", "materials.rubber.poisson_ratio", "poisson_ratio must be in (-1.0, 0.5), got 0.7"),
    ("density negative", "density = 1000.0", "density = -1000.0", "materials.water.density", "-1000.0"),
    ("velocity 3 entries", "velocity = [-0.5, 0.0]", "velocity = [-0.5, 0.0, 1.0]", "bodies[1].velocity", "2 numbers"),
    ("velocity nan", "velocity = [-0.5, 0.0]", "velocity = [nan, 0.0]", "bodies[1].velocity", "nan"),
    ("jitter 0.6", "hydrostatic = true", "hydrostatic = true\njitter = 0.6", "bodies[0].jitter", "0.6"),
    ("body outside the domain", "center = [0.42, 0.2]", "center = [0.9, 0.2]", "bodies[1]", "outside the domain"),
    ("body through a wall", "center = [0.42, 0.2]", "center = [0.57, 0.2]", "bodies[1]", "outside the domain"),
    ("bodies overlapping", "center = [0.42, 0.2]", "center = [0.2, 0.2]", "bodies[1]", "overlaps bodies[0]"),
    ("body inside a collider", BOX_COLLIDER, 'shape = "box"\nlo = [0.3, 0.1]\nhi = [0.55, 0.32]', "bodies[1]", "inside the solid colliders[0]"),
    ("collider 500 m/s", BOX_COLLIDER, BOX_COLLIDER + "\nvelocity = [-500.0, 0.0]", "colliders[0]", "500 m/s"),
    ("plane normal up", BOX_COLLIDER, 'shape = "plane"\npoint = [0.0, 0.0]\nnormal = "up"', "colliders[0].normal", "'up'"),
    ("collider contact", BOX_COLLIDER, BOX_COLLIDER + '\ncontact = "glue"', "colliders[0].contact", "'glue'"),
    ("fps 0", "fps = 20", "fps = 0", "output.fps", "0"),
    ("checkpoint_every -1", "checkpoint_every = 1", "checkpoint_every = -1", "output.checkpoint_every", "-1"),
    ("unknown output field", "fps = 20", 'fps = 20\nfields = ["speed"]', "output.fields", "'speed'"),
    ("movie avi", 'movie = "gif"', 'movie = "avi"', "output.movie", "'avi'"),
    ("phase_field mobility", "[output]", "[phase_field]\nkappa = 1e-6\nmobility = -1.0\n\n[output]", "phase_field.mobility", "-1.0"),
    ("friction_angle 95", 'type = "NeoHookean"', 'type = "Sand"\nfriction_angle = 95.0', "materials.rubber.friction_angle", "95.0"),
]


@pytest.mark.parametrize("old,new,key,words", [pytest.param(*c[1:4], c[4:], id=c[0]) for c in SCENE])
def test_scene_file(tmp_path, old, new, key, words):
    assert old in TINY
    p = write_tiny(tmp_path, TINY.replace(old, new, 1), "bad.toml")
    with pytest.raises(SceneError) as e:
        load_scene(p).build()
    check(e, [str(p), f": {key}: ", *words])
    assert e.value.key == key


def test_scene_file_not_toml_or_utf8_or_missing(tmp_path):
    for text, words in ((b"dim = = 2", ["not valid TOML", "line"]), (b"\xff\xfe dim", ["not UTF-8"])):
        p = tmp_path / "x.toml"
        p.write_bytes(text)
        with pytest.raises(SceneError) as e:
            load_scene(p)
        check(e, [str(p), *words])
    with pytest.raises(SceneError) as e:
        load_scene(tmp_path / "missing.toml")
    check(e, ["missing.toml", "cannot read"])


def test_scene_file_radians_warn(tmp_path):
    p = write_tiny(tmp_path, TINY.replace('type = "NeoHookean"', 'type = "Sand"\nfriction_angle = 0.6'))
    with pytest.warns(MlsrkWarning, match="friction_angle=0.6"):
        load_scene(p)


# -------------------------------------------------------------------- damaged files
def truncate(src, dst, frac=0.5):
    data = open(src, "rb").read()
    open(dst, "wb").write(data[:int(len(data) * frac)])


def edit_h5(src, dst, fn):
    shutil.copyfile(src, dst)
    with h5py.File(dst, "r+") as f:
        fn(f)


def flip_in_dataset(src, dst, name, frac=0.5):
    """Flips one bit in the stored bytes of a dataset's first chunk (the data itself)."""
    shutil.copyfile(src, dst)
    with h5py.File(dst, "r") as f:
        ds = f[name]
        info = ds.id.get_chunk_info(0) if ds.chunks else None
        off = info.byte_offset if info is not None else ds.id.get_offset()
        size = info.size if info is not None else ds.id.get_storage_size()
    with open(dst, "r+b") as fh:
        fh.seek(off + int(size * frac))
        b = fh.read(1)
        fh.seek(off + int(size * frac))
        fh.write(bytes([b[0] ^ 0x10]))


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """One run of the tiny scene (results and checkpoint) and damaged copies of both."""
    tmp = tmp_path_factory.mktemp("bad")
    scene = write_tiny(tmp)
    out = tmp / "out"
    assert main(["run", str(scene), "--out", str(out), "--threads", "1", "--quiet",
                 "--movie", "none", "--until", "0.1"]) == 0
    res, ck = out / "tiny.vtkhdf", out / "tiny.checkpoint.h5"
    d = tmp / "damaged"
    d.mkdir()
    truncate(res, d / "truncated.h5")
    truncate(ck, d / "truncated.checkpoint.h5")
    (d / "text.h5").write_text("not HDF5 at all\n")
    (d / "empty.h5").write_bytes(b"")
    edit_h5(res, d / "zero_points.h5", lambda f: f["VTKHDF/NumberOfPoints"].__setitem__(1, 0))
    edit_h5(res, d / "big_points.h5", lambda f: f["VTKHDF/NumberOfPoints"].__setitem__(1, 1 << 40))
    edit_h5(res, d / "offsets.h5", lambda f: f["VTKHDF/Steps/PointOffsets"].__setitem__(2, 7))
    edit_h5(res, d / "nsteps.h5", lambda f: f["VTKHDF/Steps"].attrs.__setitem__("NSteps", -3))
    edit_h5(res, d / "times.h5", lambda f: f["VTKHDF/Steps/Values"].__setitem__(2, 0.0))
    edit_h5(res, d / "scene_json.h5", lambda f: f["mlsrk"].attrs.__setitem__("scene", np.bytes_("{oops")))
    edit_h5(res, d / "fields_json.h5", lambda f: f["mlsrk"].attrs.__setitem__("fields", np.bytes_("[1,")))
    flip_in_dataset(res, d / "flipped_points.h5", "VTKHDF/Points")
    flip_in_dataset(res, d / "flipped_velocity.h5", "VTKHDF/PointData/velocity")

    def ck_edit(name, fn):
        edit_h5(ck, d / f"{name}.checkpoint.h5", fn)
    ck_edit("nan", lambda f: f["particles/positions"].__setitem__((3, 0), np.nan))
    ck_edit("dup", lambda f: f["particles/ids"].__setitem__(0, f["particles/ids"][1]))
    ck_edit("material", lambda f: f["particles/material"].__setitem__(0, 9))
    ck_edit("mass", lambda f: f["particles/masses"].__setitem__(0, -1.0))
    ck_edit("meta", lambda f: f.attrs.__setitem__("meta", np.bytes_("{not json")))
    ck_edit("missing", lambda f: f["particles"].__delitem__("velocities"))
    ck_edit("time", lambda f: f.attrs.__setitem__("time", np.nan))
    flip_in_dataset(ck, d / "flipped.checkpoint.h5", "particles/positions")
    return {"tmp": tmp, "scene": scene, "out": out, "res": res, "ck": ck, "d": d}


RESULTS_DAMAGE = [
    ("truncated", ["truncated"]), ("text", ["not a readable HDF5"]), ("empty", ["not a readable HDF5"]),
    ("zero_points", ["frame 1 has 0 particles"]), ("big_points", ["damaged"]),
    ("offsets", ["PointOffsets"]), ("nsteps", ["NSteps = -3"]), ("times", ["times"]),
    ("scene_json", ["/mlsrk attributes"]), ("fields_json", ["/mlsrk attributes"]),
    ("flipped_points", ["cannot read frame 0"]), ("flipped_velocity", ["cannot read frame 0"]),
]


@pytest.mark.parametrize("name,words", RESULTS_DAMAGE, ids=[c[0] for c in RESULTS_DAMAGE])
def test_damaged_results(made, name, words):
    p = made["d"] / f"{name}.h5"
    with pytest.raises(ResultsError) as e:
        r = read_results(p)
        for k in range(r.num_frames):
            r.frame(k)
    check(e, [str(p), *words])


CKPT_DAMAGE = [
    ("truncated", CheckpointError, ["not a readable checkpoint"]),
    ("nan", CheckpointError, ["particles/positions", "not finite"]),
    ("dup", CheckpointError, ["particles/ids", "times"]),
    ("material", CheckpointError, ["particles/material", "9"]),
    ("mass", CheckpointError, ["particles/masses", "> 0"]),
    ("meta", CheckpointError, ["meta is not JSON"]),
    ("missing", CheckpointError, ["particles/velocities"]),
    ("time", CheckpointError, ["time", "nan"]),
    ("flipped", CheckpointError, ["damaged checkpoint"]),
]


@pytest.mark.parametrize("name,exc,words", CKPT_DAMAGE, ids=[c[0] for c in CKPT_DAMAGE])
def test_damaged_checkpoint_leaves_the_simulation_alone(made, name, exc, words):
    sim = load_scene(made["scene"]).build(threads=1)
    before = sim.positions.copy()
    p = made["d"] / f"{name}.checkpoint.h5"
    with pytest.raises(exc) as e:
        load_checkpoint(sim, p)
    check(e, [str(p), *words])
    np.testing.assert_array_equal(sim.positions, before)
    assert sim.time == 0.0


def test_results_file_is_not_a_checkpoint(made):
    with pytest.raises(CheckpointError) as e:
        read_checkpoint_meta(made["res"])
    check(e, [str(made["res"]), "not an mlsrk checkpoint"])


def test_random_bit_flips_never_give_wrong_frames(made, tmp_path):
    """One bit flipped at 40 places across the results file: reading it (every frame)
    either gives the original data bit for bit (the flip hit unused bytes) or an error
    naming the file; never other frames, and never a crash (run in a child process)."""
    script = textwrap.dedent(f"""
        import json, sys, numpy as np
        from mlsrk.output import read_results, ResultsError
        src = {str(made['res'])!r}
        ref = read_results(src)
        want = [ref.frame(k) for k in range(ref.num_frames)]
        data = open(src, "rb").read()
        out = []
        for i in range(40):
            pos = (i * 7919 + 13) % len(data) if i else len(data) // 2
            b = bytearray(data)
            b[pos] ^= 1 << (i % 8)
            p = {str(tmp_path / 'f.h5')!r}
            open(p, "wb").write(bytes(b))
            try:
                r = read_results(p)
                got = [r.frame(k) for k in range(r.num_frames)]
                same = (r.num_frames == ref.num_frames and all(
                    g.keys() == w.keys() and all(np.array_equal(g[n], w[n]) for n in w)
                    for g, w in zip(got, want)) and r.attributes == ref.attributes)
                out.append("same" if same else f"DIFFERENT at byte {{pos}}")
            except ResultsError as e:
                out.append("error" if p in str(e) else f"UNNAMED {{e}}")
        print(json.dumps(out))
    """)
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    outcome = json.loads(r.stdout.strip().splitlines()[-1])
    print(outcome)
    assert all(o in ("same", "error") for o in outcome), outcome
    assert outcome.count("error") >= 5


# ------------------------------------------------------------------------- command line
def run_cli(argv, capsys):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


CLI = [
    # (id, argv with {scene} {out} {res} {d} {tmp}, words in stderr)
    ("run --until inf", ["run", "{scene}", "--until", "inf"], ["--until", "'inf'"]),
    ("run --until nan", ["run", "{scene}", "--until", "nan"], ["--until", "'nan'"]),
    ("run --until -1", ["run", "{scene}", "--until", "-1"], ["--until", "'-1'"]),
    ("run --until 0", ["run", "{scene}", "--until", "0"], ["--until", "'0'"]),
    ("run --fps 1e9", ["run", "{scene}", "--fps", "1e9", "--out", "{tmp}/fps"], ["fps=1000000000.0", "frames"]),
    ("run --fps inf", ["run", "{scene}", "--fps", "inf"], ["--fps", "'inf'"]),
    ("run --resolution 0", ["run", "{scene}", "--resolution", "0"], ["--resolution", "'0'"]),
    ("run --resolution abc", ["run", "{scene}", "--resolution", "abc"], ["--resolution", "'abc'"]),
    ("run --threads 2.7", ["run", "{scene}", "--threads", "2.7"], ["--threads", "'2.7'"]),
    ("run --threads 0", ["run", "{scene}", "--threads", "0"], ["--threads", "'0'"]),
    ("run --checkpoint-every -1", ["run", "{scene}", "--checkpoint-every", "-1"], ["--checkpoint-every", "'-1'"]),
    ("run --checkpoint-every 1.5", ["run", "{scene}", "--checkpoint-every", "1.5"], ["--checkpoint-every", "'1.5'"]),
    ("run --out is a file", ["run", "{scene}", "--out", "{scene}"], ["output folder is a file", "tiny.toml"]),
    ("run --out below a file", ["run", "{scene}", "--out", "{scene}/sub"], ["is a file", "tiny.toml"]),
    ("run --out not creatable", ["run", "{scene}", "--out", "/proc/mlsrk_out"], ["/proc/mlsrk_out"]),
    ("run unknown scene", ["run", "no_such_scene"], ["unknown scene 'no_such_scene'"]),
    ("run scene name with ..", ["run", "{tmp}/evil.toml"], ["evil.toml", "name", "'../../x/y'"]),
    ("run --resume without checkpoint", ["run", "{scene}", "--out", "{tmp}/none", "--resume"], ["no checkpoint", "tiny.checkpoint.h5"]),
    ("run --resume truncated", ["run", "{scene}", "--resume", "{d}/truncated.checkpoint.h5"], ["truncated.checkpoint.h5", "not a readable checkpoint"]),
    ("run --resume nan position", ["run", "{scene}", "--resume", "{d}/nan.checkpoint.h5"], ["nan.checkpoint.h5", "particles/positions"]),
    ("run --resume duplicate ids", ["run", "{scene}", "--resume", "{d}/dup.checkpoint.h5"], ["dup.checkpoint.h5", "particles/ids"]),
    ("run --resume meta not JSON", ["run", "{scene}", "--resume", "{d}/meta.checkpoint.h5"], ["meta.checkpoint.h5", "JSON"]),
    ("run --resume results file", ["run", "{scene}", "--resume", "{res}"], ["tiny.vtkhdf", "not an mlsrk checkpoint"]),
    ("run --resume other fps", ["run", "{scene}", "--out", "{out}", "--resume", "--fps", "7", "--until", "0.2"], ["--fps 7.0", "checkpoint's 20.0"]),
    ("run --resume until past", ["run", "{scene}", "--out", "{out}", "--resume", "--until", "0.05"], ["end time 0.05", "current time 0.1"]),
    ("render --width 100000", ["render", "{res}", "--width", "100000"], ["--width", "'100000'"]),
    ("render --width 0", ["render", "{res}", "--width", "0"], ["--width", "'0'"]),
    ("render --frame 9999", ["render", "{res}", "--png", "{tmp}/x.png", "--frame", "9999"], ["frame", "9999", "3 frames"]),
    ("render --frame -9999", ["render", "{res}", "--png", "{tmp}/x.png", "--frame", "-9999"], ["frame", "-9999"]),
    ("render --every 0", ["render", "{res}", "--every", "0"], ["--every", "'0'"]),
    ("render --fps inf", ["render", "{res}", "--fps", "inf"], ["--fps", "'inf'"]),
    ("render --elevation 100", ["render", "{res}", "--elevation", "100"], ["--elevation", "'100'"]),
    ("render truncated", ["render", "{d}/truncated.h5", "--gif", "{tmp}/t.gif"], ["truncated.h5"]),
    ("render bit-flipped", ["render", "{d}/flipped_points.h5", "--gif", "{tmp}/f.gif"], ["flipped_points.h5", "cannot read frame"]),
    ("render 0-particle frame", ["render", "{d}/zero_points.h5", "--gif", "{tmp}/z.gif"], ["zero_points.h5", "0 particles"]),
    ("render missing file", ["render", "{tmp}/nope.h5"], ["nope.h5"]),
    ("info truncated results", ["info", "{d}/truncated.h5"], ["truncated.h5"]),
    ("info damaged results", ["info", "{d}/offsets.h5"], ["offsets.h5", "PointOffsets"]),
    ("info checkpoint meta not JSON", ["info", "{d}/meta.checkpoint.h5"], ["meta.checkpoint.h5", "JSON"]),
    ("info text file", ["info", "{d}/text.h5"], ["text.h5"]),
    ("export damaged", ["export", "{d}/times.h5", "--ply", "{tmp}/ply"], ["times.h5", "times"]),
    ("export --every 0", ["export", "{res}", "--ply", "{tmp}/ply", "--every", "0"], ["--every", "'0'"]),
]


@pytest.mark.parametrize("argv,words", [pytest.param(c[1], c[2], id=c[0]) for c in CLI])
def test_cli(made, capsys, argv, words):
    (made["tmp"] / "evil.toml").write_text(TINY.replace('name = "tiny"', 'name = "../../x/y"'))
    before = {p: p.read_bytes() for p in (made["res"], made["ck"])}
    fill = {k: str(v) for k, v in made.items()}
    argv = [a.format(**fill) for a in argv] + (["--quiet"] if argv[0] in ("run", "render") else [])
    try:
        code, _, err = run_cli(argv, capsys)
    except SystemExit as e:  # argparse
        code, err = e.code, capsys.readouterr().err
    print(err)
    assert code not in (0, None), err
    assert "Traceback" not in err
    assert "error:" in err
    lines = [x for x in err.splitlines() if x.strip() and not x.startswith("usage:")
             and not x.startswith(" ")]
    assert len(lines) == 1, err  # one line (after argparse's usage)
    for w in words:
        assert w in err, f"{w!r} not in {err}"
    for p, data in before.items():  # nothing written over the good run's files
        assert p.read_bytes() == data, p
    assert not os.path.exists("/tmp/x/y.h5")


# ------------------------------------------------------------ nothing destroyed
def small_results(path):
    s = water()
    s.run(0.02, fps=100, output=str(path), progress=False)
    return path.read_bytes()


@pytest.mark.parametrize("bad", [
    dict(until=0.0), dict(until=nan), dict(fps=0.0), dict(fields=["nope"]), dict(fps=1e9),
], ids=["until now", "until nan", "fps 0", "unknown field", "fps 1e9"])
def test_bad_run_leaves_existing_results_untouched(tmp_path, bad):
    p = tmp_path / "o.h5"
    data = small_results(p)
    kw = dict(until=0.05, fps=30.0, progress=False, output=str(p))
    kw.update(bad)
    with pytest.raises(ValueError):
        water().run(**kw)
    assert p.read_bytes() == data
    assert sorted(os.listdir(tmp_path)) == ["o.h5"]


def test_rerun_replaces_results_only_with_a_complete_first_frame(tmp_path):
    p = tmp_path / "o.h5"
    small_results(p)
    s = water()
    s.run(0.01, fps=100, output=str(p), progress=False)
    assert read_results(p).num_frames == 2 and sorted(os.listdir(tmp_path)) == ["o.h5"]


def test_scene_name_cannot_leave_the_output_folder(tmp_path, capsys):
    scene = write_tiny(tmp_path, TINY.replace('name = "tiny"', 'name = "../escaped"'))
    code, _, err = run_cli(["run", scene, "--out", tmp_path / "o", "--quiet"], capsys)
    assert code == 2 and "name" in err
    assert not (tmp_path / "escaped.h5").exists() and not (tmp_path / "o").exists()


def test_damaged_resume_leaves_results_untouched(made, tmp_path, capsys):
    out = tmp_path / "out"
    shutil.copytree(made["out"], out)
    shutil.copyfile(made["d"] / "nan.checkpoint.h5", out / "tiny.checkpoint.h5")
    before = (out / "tiny.vtkhdf").read_bytes()
    code, _, err = run_cli(["run", made["scene"], "--out", out, "--resume", "--quiet",
                            "--until", "0.2", "--movie", "none"], capsys)
    assert code == 2 and "particles/positions" in err
    assert (out / "tiny.vtkhdf").read_bytes() == before


# ------------------------------------------------------------------- fault tests
FULL_DISK = textwrap.dedent("""
    import os, resource, signal, sys, threading, time
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # writes past the limit fail with EFBIG
    limit, out = sys.argv[1], sys.argv[2]
    if limit.startswith("+"):  # the disk fills up once 3 frames are checkpointed
        def fill():
            from mlsrk.checkpoint import read_checkpoint_meta
            ck = os.path.join(out, "tiny.checkpoint.h5")
            while True:
                try:
                    if read_checkpoint_meta(ck)["meta"]["frames_written"] >= 3:
                        break
                except Exception:
                    pass
                time.sleep(0.002)
            size = os.path.getsize(os.path.join(out, "tiny.vtkhdf"))
            resource.setrlimit(resource.RLIMIT_FSIZE, (size + int(limit), resource.RLIM_INFINITY))
        threading.Thread(target=fill, daemon=True).start()
    else:
        resource.setrlimit(resource.RLIMIT_FSIZE, (int(limit), resource.RLIM_INFINITY))
    from mlsrk.cli import main
    sys.exit(main(sys.argv[3:]))
""")


def full_disk_run(tmp_path, limit, until):
    scene = write_tiny(tmp_path)
    out = tmp_path / "out"
    argv = ["run", str(scene), "--out", str(out), "--threads", "1", "--quiet", "--movie",
            "none", "--until", str(until)]
    r = subprocess.run([sys.executable, "-c", FULL_DISK, str(limit), str(out)] + argv,
                       capture_output=True, text=True, timeout=120, cwd=HERE)
    print(r.stdout[-500:], r.stderr[-1500:])
    assert "Traceback" not in r.stderr and "Segmentation" not in r.stderr
    return r, out, argv


def test_full_disk_refused_up_front(tmp_path):
    """ulimit -f 250 kB: the 60 frames of the run cannot fit; refused before writing."""
    r, out, _ = full_disk_run(tmp_path, 250_000, 3.0)
    assert r.returncode == 1 and "tiny.vtkhdf" in r.stderr and "file-size limit" in r.stderr
    assert "60 frames" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not os.path.exists(out / "tiny.vtkhdf") and not os.path.exists(out / "tiny.checkpoint.h5")


def test_disk_filling_up_during_a_run_ends_it_cleanly(tmp_path):
    """The file-size limit drops to 45 kB above the results file once 3 frames are
    checkpointed (as if the disk filled up): the run stops with a one-line error naming
    the file (no segfault), the frames written and the last checkpoint stay readable, and
    --resume (without the limit) finishes the run."""
    r, out, argv = full_disk_run(tmp_path, "+45000", 3.0)
    assert r.returncode == 1, r.stderr
    assert "tiny.vtkhdf" in r.stderr and "file-size limit" in r.stderr and "--resume" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    res = read_results(out / "tiny.vtkhdf")
    assert 3 <= res.num_frames < 61
    res.frame(res.num_frames - 1)
    meta = read_checkpoint_meta(out / "tiny.checkpoint.h5")
    assert 3 <= meta["meta"]["frames_written"] <= res.num_frames
    assert not [f for f in os.listdir(out) if ".tmp-" in f]
    assert main(argv[:-2] + ["--until", f"{meta['time'] + 0.1:.10g}", "--resume"]) == 0
    assert read_results(out / "tiny.vtkhdf").num_frames == meta["meta"]["frames_written"] + 2


def test_checkpoint_on_a_full_disk_keeps_the_previous_one(tmp_path):
    s = water()
    p = tmp_path / "c.h5"
    s.save_checkpoint(p, meta={"n": 1})
    script = textwrap.dedent(f"""
        import resource, signal, sys
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (3000, resource.RLIM_INFINITY))
        sys.path.insert(0, {HERE!r})
        from test_bad_input import water
        try:
            water().save_checkpoint({str(p)!r}, meta={{"n": 2}})
        except OSError as e:
            print("OSError", e)
    """)
    for patch in ("", "import mlsrk.output; mlsrk.output.check_disk_space = lambda *a, **k: None"):
        # without the patch the size check refuses; with it the write itself fails (EFBIG)
        code = script.replace("from test_bad_input import water", patch + "\nfrom test_bad_input import water")
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
        print(r.stdout, r.stderr[-1000:])
        assert r.returncode == 0, r.stderr
        assert "OSError" in r.stdout and "c.h5" in r.stdout, r.stdout
        assert read_checkpoint_meta(p)["meta"] == {"n": 1}
        assert os.listdir(tmp_path) == ["c.h5"]


def test_two_writers_second_refuses_before_touching_anything(tmp_path):
    p = tmp_path / "o.h5"
    first = FrameWriter(p, 2)
    first.write_frame(0.0, np.zeros((3, 2)), {"m": np.ones(3)})
    before = p.read_bytes()
    with pytest.raises(BlockingIOError) as e:
        FrameWriter(p, 2)
    check(e, [str(p), "another mlsrk process", str(os.getpid())])
    with pytest.raises(BlockingIOError):
        FrameWriter.reopen(p, keep_frames=0)
    with pytest.raises(BlockingIOError):
        water().run(0.01, output=str(p), progress=False)
    assert p.read_bytes() == before
    first.write_frame(1.0, np.ones((3, 2)), {"m": np.ones(3)})
    first.close()
    assert read_results(p).num_frames == 2
    FrameWriter(p, 2).close()  # the lock is gone with the first writer


WRITER = textwrap.dedent("""
    import sys, numpy as np
    from mlsrk.output import FrameWriter
    w = FrameWriter(sys.argv[1], 2)
    w.write_frame(0.0, np.zeros((3, 2)), {"m": np.ones(3)})
    print("ready", flush=True)
    sys.stdin.readline()
    w.write_frame(1.0, np.ones((3, 2)), {"m": np.ones(3)})
    w.close()
""")


def test_second_cli_run_refuses_while_another_process_writes(tmp_path, capsys):
    """Another process holds OUT/tiny.vtkhdf open for writing: `mlsrk run` into OUT refuses
    with a one-line error (exit 2) before it touches anything; the other writer then
    finishes its file."""
    scene = write_tiny(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    other = subprocess.Popen([sys.executable, "-c", WRITER, str(out / "tiny.vtkhdf")],
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert other.stdout.readline().strip() == "ready"
        before = (out / "tiny.vtkhdf").read_bytes()
        code, _, err = run_cli(["run", scene, "--out", out, "--threads", "1", "--quiet",
                                "--movie", "none"], capsys)
        print(err)
        assert code == 2 and "another mlsrk process" in err and "tiny.vtkhdf" in err
        assert str(other.pid) in err and len(err.strip().splitlines()) == 1
        assert (out / "tiny.vtkhdf").read_bytes() == before
        assert not (out / "tiny.checkpoint.h5").exists()
        other.stdin.write("go\n")
        other.stdin.flush()
    finally:
        other.communicate(timeout=60)
    assert other.returncode == 0
    assert read_results(out / "tiny.vtkhdf").num_frames == 2


def test_killed_run_resumes(tmp_path):
    """kill -9 in the middle of a run, then --resume: the results equal an uninterrupted
    run's (one thread)."""
    scene = write_tiny(tmp_path)
    base = [sys.executable, "-m", "mlsrk", "run", str(scene), "--threads", "1", "--quiet",
            "--movie", "none"]
    out = tmp_path / "killed"
    proc = subprocess.Popen(base + ["--out", str(out), "--until", "20"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    ck = out / "tiny.checkpoint.h5"
    deadline = time.time() + 60
    while not ck.exists() or read_checkpoint_meta(ck)["meta"]["frames_written"] < 3:
        assert time.time() < deadline and proc.poll() is None
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    t = read_checkpoint_meta(ck)["time"]
    until = f"{t + 0.1:.10g}"
    r = subprocess.run(base + ["--out", str(out), "--until", until, "--resume"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    r = subprocess.run(base + ["--out", str(tmp_path / "ref"), "--until", until],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    a, b = read_results(out / "tiny.vtkhdf"), read_results(tmp_path / "ref" / "tiny.vtkhdf")
    np.testing.assert_array_equal(a.times, b.times)
    np.testing.assert_array_equal(a.frame(-1)["positions"], b.frame(-1)["positions"])
