"""Quick version of benchmarks/run.py (issue 7): the harness runs mlsrk through its driver,
the record carries the fields the benchmark conventions ask for, the error equals the
validation module's own, and a peer that is not installed is skipped, not faked."""

import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RUN = os.path.join(ROOT, "benchmarks", "run.py")
FIELDS = ("case", "code", "method", "dim", "particles", "steps", "threads", "wall_seconds",
          "wall_scope", "error_metric", "error", "dt", "commit", "loadavg_start")


def test_harness_mlsrk_record(tmp_path):
    from mlsrk.validation import dam_break
    p = subprocess.run([sys.executable, RUN, "dam_break_2d", "--codes", "mlsrk", "--resolutions", "6",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    recs = json.load(open(tmp_path / "dam_break_2d_peers.json"))["records"]
    assert len(recs) == 1 and recs[0]["status"] == "ok", recs
    r = recs[0]
    missing = [f for f in FIELDS if f not in r]
    assert not missing, f"record lacks {missing}"
    ref = dam_break(2, 6, threads=1)
    assert r["particles"] == ref["particles"] == 72
    assert r["error"] == pytest.approx(ref["error"], rel=1e-9)
    assert (tmp_path / "dam_break_2d_peers.png").exists()


def test_missing_peer_is_skipped():
    # the driver run with `import taichi` made to fail, as on a machine without it
    driver = os.path.join(ROOT, "benchmarks", "peers", "taichi_mpm.py")
    code = ("import sys; sys.modules['taichi'] = None; p = sys.argv[1]; sys.argv = sys.argv[1:]; "
            "exec(compile(open(p).read(), p, 'exec'), {'__name__': '__main__', '__file__': p})")
    p = subprocess.run([sys.executable, "-c", code, driver, "--case", "dam_break_2d", "--resolution", "4"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 3, (p.returncode, p.stderr)
    assert "MISSING" in p.stderr and "RECORD" not in p.stdout


def _case_module():
    sys.path.insert(0, os.path.join(ROOT, "benchmarks", "peers"))
    import _case
    return _case


def test_taylor_green_metric_is_mlsrks():
    # The peers' Taylor–Green error must be mlsrk's l1: same exact field, same normalization.
    import numpy as np
    from mlsrk.validation.taylor_green import taylor_green_velocity
    tg = _case_module().TaylorGreen2D
    rng = np.random.default_rng(0)
    x = rng.random((500, 2))
    for t in (0.0, 0.5, 1.0):
        assert np.allclose(tg.velocity(x, t), taylor_green_velocity(x, t, 100.0), rtol=0, atol=1e-14)
    u = taylor_green_velocity(x, 1.0, 100.0) + 0.01 * rng.standard_normal((500, 2))
    b = -8.0 * np.pi ** 2 / 100.0
    ref = np.mean(np.linalg.norm(u - taylor_green_velocity(x, 1.0, 100.0), axis=1)) / np.exp(b)
    assert tg.error(x, u, 1.0)["error"] == pytest.approx(ref, rel=1e-12)


def test_harness_mlsrk_taylor_green_record(tmp_path):
    from mlsrk.validation import taylor_green
    p = subprocess.run([sys.executable, RUN, "taylor_green_2d", "--codes", "mlsrk", "--resolutions", "8",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    r = json.load(open(tmp_path / "taylor_green_2d_peers.json"))["records"][0]
    assert r["status"] == "ok" and not [f for f in FIELDS if f not in r]
    ref = taylor_green(8, t_end=1.0, threads=1)
    assert r["error"] == pytest.approx(ref["l1_t1"], rel=1e-9)


def test_plate_period_is_mlsrks():
    # Same zero-crossing rule as mlsrk.validation.oscillating_plate, same thin-plate period.
    import numpy as np
    import importlib
    op = importlib.import_module("mlsrk.validation.oscillating_plate")
    pl = _case_module().OscillatingPlate2D
    t = np.arange(0, 0.65, 0.002)
    y = 1e-2 * np.exp(-t) * np.sin(2 * np.pi * t / 0.27)
    assert pl.zero_crossings(t, y) == op._zero_crossings(t, y)
    assert pl.thin_plate_period() == pytest.approx(op.thin_plate_period(), rel=1e-12)
    assert pl.c0() == pytest.approx(op.bulk_sound_speed(), rel=1e-12)
    assert np.allclose(pl.mode_shape(t), op.mode_shape(t))
    assert pl.error(t, y)["period"] == pytest.approx(0.27, rel=2e-3)
