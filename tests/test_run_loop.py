"""One run loop: Simulation.run writes frames on the grid t = k/fps (Simulation.frame_times)
and the command line's runner runs through it, so both give the same frame times and the
same state; the runner and the checkpoints use the Simulation's public methods only."""

import ast
import os

import numpy as np
import pytest

import mlsrk
from mlsrk.runner import run_scene
from mlsrk.scene_file import parse_scene

from _scene_util import TINY

PKG = os.path.dirname(mlsrk.__file__)


def test_frame_grid_counts_from_zero():
    sim = parse_scene(TINY).build()
    assert sim.frame_times(0.1, 20) == [(k, k / 20) for k in range(1, 3)]
    assert sim.frame_times(0.11, 20)[-1] == (None, 0.11)
    sim.advance(0.013)  # between frames: the grid does not move
    assert [k for k, _ in sim.frame_times(0.1, 20)] == [1, 2]


def test_runner_and_run_write_the_same_frames(tmp_path):
    """run_scene and Simulation.run from the same scene: the same frame times and the same
    bits at the end (one thread)."""
    scene = parse_scene(TINY)
    files = run_scene(scene, until=0.03, fps=100, out_dir=tmp_path / "cli", threads=1,
                      progress=False, checkpoint_every=0, log=lambda *a: None)
    sim = scene.build(threads=1)
    summary = sim.run(0.03, fps=100, output=str(tmp_path / "api.vtkhdf"), progress=False)
    a, b = mlsrk.read_results(files.results), mlsrk.read_results(str(tmp_path / "api.vtkhdf"))
    np.testing.assert_array_equal(a.times, b.times)
    np.testing.assert_array_equal(a[-1].positions, b[-1].positions)
    assert files.summary.steps == summary.steps and summary.frames == 3


def test_on_frame_sees_every_frame():
    sim = parse_scene(TINY).build()
    seen = []
    sim.run(0.025, fps=100, progress=False, on_frame=lambda s, e: seen.append(e))
    assert [e.index for e in seen] == [1, 2, None]
    assert [e.last for e in seen] == [False, False, True]
    assert seen[-1].time == pytest.approx(0.025) and sim.time == seen[-1].time


@pytest.mark.parametrize("module", ["runner.py", "checkpoint.py", "cli.py"])
def test_only_public_simulation_methods_outside_it(module):
    """No `sim._...` (a private attribute of a Simulation) outside simulation.py."""
    with open(os.path.join(PKG, module), encoding="utf-8") as f:
        tree = ast.parse(f.read())
    private = [node.attr for node in ast.walk(tree)
               if isinstance(node, ast.Attribute) and node.attr.startswith("_")
               and isinstance(node.value, ast.Name) and node.value.id == "sim"]
    assert not private, private
