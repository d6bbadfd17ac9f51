"""A tiny scene (tens of particles, a few hundred steps) shared by the CLI tests."""

TINY = """
name = "tiny"
description = "tiny test scene"
dim = 2
spacing = 0.05
end_time = 0.1

[domain]
lo = [0.0, 0.0]
hi = [0.6, 0.4]
walls = "separate"

[materials.water]
type = "Fluid"
density = 1000.0
bulk_modulus = 2.0e5

[materials.rubber]
type = "NeoHookean"
density = 800.0
youngs_modulus = 1.0e5
poisson_ratio = 0.3

[[bodies]]
material = "water"
shape = "box"
lo = [0.0, 0.0]
hi = [0.2, 0.3]
hydrostatic = true

[[bodies]]
material = "rubber"
shape = "sphere"
center = [0.42, 0.2]
radius = 0.08
velocity = [-0.5, 0.0]

[[colliders]]
shape = "box"
lo = [0.5, 0.0]
hi = [0.6, 0.1]

[output]
fps = 20
checkpoint_every = 1
movie = "gif"
"""


def write_tiny(tmp_path, text=TINY, name="tiny.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p
