"""Built-in scenes: the scene files (*.toml) next to this module, listed by
`mlsrk scenes` and run by `mlsrk run NAME`. Copy one (`mlsrk scenes NAME > my.toml`) to
start a scene of your own."""

from __future__ import annotations

import os

from ..scene_file import Scene, load_scene

DIR = os.path.dirname(os.path.abspath(__file__))


def names() -> list:
    """Names of the built-in scenes, 'default' first."""
    found = sorted(f[:-5] for f in os.listdir(DIR) if f.endswith(".toml"))
    return sorted(found, key=lambda n: (n != "default", n))


def path(name: str) -> str:
    p = os.path.join(DIR, f"{name}.toml")
    if not os.path.isfile(p):
        from .._validate import closest
        close = closest(name, names())
        hint = f"did you mean {close!r}? " if close else ""
        raise ValueError(f"unknown scene {name!r}; {hint}built-in scenes: {', '.join(names())}")
    return p


def load(name: str) -> Scene:
    """The built-in scene `name`, parsed."""
    return load_scene(path(name))


def default_scene(resolution: float = 1.0, threads: int | None = None):
    """The default scene's Simulation and end time (s), for scripts."""
    scene = load("default")
    return scene.build(resolution=resolution, threads=threads), scene.end_time


# Kept for code that used the old dict of builders.
SCENES = {"default": default_scene}
