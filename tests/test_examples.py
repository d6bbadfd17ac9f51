"""Every script in examples/ runs end to end with tiny settings (so that examples never
rot): main() returns 0 and writes a readable results file with more than one frame and
a preview picture."""

import importlib.util
import pathlib

import numpy as np
import pytest

import mlsrk

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"

# Tiny settings per example: a few dozen to a few hundred particles, a few hundred steps.
TINY = {
    "dam_break_2d": ["--resolution", "0.25", "--until", "0.02", "--fps", "100"],
    "dam_break_3d": ["--resolution", "0.5", "--until", "0.01", "--fps", "200"],
    "elastic_block_drop": ["--resolution", "0.25", "--until", "0.03", "--fps", "100"],
    "galton_board": ["--resolution", "0.4", "--until", "0.02", "--fps", "100"],
    "elastic_into_fluid": ["--resolution", "0.4", "--until", "0.02", "--fps", "100"],
}
# The plasticity, mixture and phase-field examples (examples/_example.py's command line).
SECOND_GENERATION = ("snowball", "sand_column_collapse", "plastic_impact", "softening_front",
                     "mixture_dam_break", "starch_dissolution", "wet_paper_tear", "biscuit_dunk",
                     "sand_pile")
TINY.update({name: ["--resolution", "0.4", "--until", "0.05", "--fps", "60"]
             for name in SECOND_GENERATION})


def load(name):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_example_is_listed():
    scripts = {p.stem for p in EXAMPLES.glob("*.py") if not p.stem.startswith("_")}
    assert scripts == set(TINY), f"examples without a tiny setting (or stale entries): {scripts ^ set(TINY)}"


@pytest.mark.parametrize("name", sorted(TINY))
def test_example_runs(name, tmp_path, capsys):
    module = load(name)
    assert module.__doc__ and "Shows:" in module.__doc__, f"{name}: docstring must say what it shows"
    rc = module.main(TINY[name] + ["--out", str(tmp_path), "--threads", "1", "--quiet"])
    out = capsys.readouterr().out
    print(out)
    assert rc == 0
    results = sorted(tmp_path.glob("*.vtkhdf"))
    assert results, f"{name} wrote no results file in {tmp_path}"
    for path in results:
        res = mlsrk.read_results(path)
        assert res.num_frames > 1, f"{path.name}: {res.num_frames} frame(s)"
        first, last = res.frame(0), res.frame(-1)
        assert len(last["positions"]) == len(first["positions"]) > 0
        assert np.all(np.isfinite(last["positions"])) and np.all(np.isfinite(last["velocity"]))
        assert res.times[-1] > res.times[0]
    pngs = sorted(tmp_path.glob("*.png"))
    assert pngs and all(p.stat().st_size > 0 for p in pngs)
    assert (tmp_path / f"{name}.vtkhdf").exists() or name in ("galton_board",), name
    if name == "galton_board":  # both runs and the volume table
        assert len(results) == 2 and "Σ V start" in out
