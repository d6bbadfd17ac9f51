"""What the built-in phase-field scenes claim to show, checked on a short part of each
run (issue 17: the sheet tears at the wet stripe, the biscuit breaks at the waterline).
Each against a control of the same scene without the water: what happens is the water's
doing, not the loading's."""

import re

import numpy as np
import pytest

import mlsrk
from mlsrk import scenes
from mlsrk.scene_file import parse_scene


def _scene(name, edit=None):
    with open(scenes.path(name), encoding="utf-8") as f:
        text = f.read()
    if edit is not None:
        new = edit(text)
        assert new != text
        text = new
    return parse_scene(text, f"{name}.toml")


def _widest_gap(x):
    """(position, width) of the widest gap between the sorted coordinates `x`."""
    xs = np.sort(x)
    d = np.diff(xs)
    k = int(np.argmax(d))
    return 0.5 * (xs[k] + xs[k + 1]), d[k]


@pytest.mark.parametrize("wet", [True, False])
def test_wet_paper_tears_at_the_stripe_first(wet):
    """By t = 0.1 s the pulled sheet has separated (a gap of more than 2 spacings with no
    particle across the whole thickness) inside the wet stripe, x in [0.525, 0.575]; the
    same sheet dry is still whole then (it tears later, at t ≈ 0.13 s, at its centre)."""
    edit = None if wet else lambda t: t.replace("concentration = [0.3, 0.7]", "concentration = [1, 0]")
    scene = _scene("wet_paper_tear", edit)
    sim = scene.build(threads=1)
    sim.advance(0.1)
    at, width = _widest_gap(sim.positions[:, 0])
    print(f"wet={wet}: widest gap {width:.4f} m at x = {at:.3f} m (spacing {sim.spacing})")
    if wet:
        assert width > 2 * sim.spacing and 0.525 <= at <= 0.575
    else:
        assert width < 1.5 * sim.spacing


@pytest.mark.parametrize("soaks", [True, False])
def test_biscuit_breaks_at_the_waterline(soaks):
    """By t = 0.4 s most of the biscuit that started under water (z < 0.11 m) has fallen
    more than 2 cm (71 % by 0.33 s in the full run, 97 % by 0.5 s), while every particle that started above it still hangs within 1 cm of
    where it was; without the phase field (no soaking: every concentration stays as it
    started) nothing falls."""
    edit = None if soaks else lambda t: re.sub(r"\[phase_field\].*?(?=\[\[bodies\]\])", "", t, flags=re.S)
    scene = _scene("biscuit_dunk", edit)
    sim = scene.build(threads=1)
    x0 = sim.positions.copy()
    ids0 = np.asarray(sim.ids).copy()
    # The biscuit (bodies[0]): the particles inside its box below the holder.
    biscuit = ids0[(x0[:, 0] > 0.18) & (x0[:, 0] < 0.22) & (x0[:, 1] > 0.05) & (x0[:, 1] < 0.19)]
    z0 = dict(zip(ids0, x0[:, 1]))
    sim.advance(0.4)
    z = dict(zip(np.asarray(sim.ids), sim.positions[:, 1]))
    start = np.array([z0[i] for i in biscuit])
    now = np.array([z[i] for i in biscuit])
    under, above = start < 0.11, start > 0.11
    fell = np.mean(now[under] < start[under] - 0.02)
    held = np.mean(np.abs(now[above] - start[above]) < 0.01)
    print(f"soaks={soaks}: fell {fell:.0%} of the dunked part, {held:.0%} of the rest hangs")
    assert held == 1.0
    assert fell > 0.6 if soaks else fell == 0.0
