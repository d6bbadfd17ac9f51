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
