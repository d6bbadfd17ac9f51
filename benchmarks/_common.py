"""Shared helpers for benchmark scripts: commit id, JSON records, machine description."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "out")


def commit() -> str:
    try:
        return subprocess.check_output(["git", "rev-parse", "--short", "HEAD"], cwd=HERE,
                                       text=True, stderr=subprocess.DEVNULL).strip()
    except Exception:
        return "unknown"


def machine() -> dict:
    return {"cpus": os.cpu_count(), "machine": platform.machine(), "python": platform.python_version()}


def write_json(name: str, records: list) -> str:
    os.makedirs(OUT, exist_ok=True)
    path = os.path.join(OUT, name)
    with open(path, "w") as f:
        json.dump({"machine": machine(), "records": records}, f, indent=1)
    return path


def run_peer(case: str, driver: str, resolution: int, *, method: str | None = None,
             options: dict | None = None, threads: int = 1, timeout: float | None = None) -> dict:
    """Runs one benchmarks/peers driver in its own process and returns its RECORD."""
    cmd = [sys.executable, os.path.join(HERE, "peers", driver), "--case", case,
           "--resolution", str(resolution), "--threads", str(threads)]
    if method:
        cmd += ["--method", method]
    for k, v in (options or {}).items():
        cmd += ["--option", f"{k}={json.dumps(v)}"]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    for line in out.stdout.splitlines():
        if line.startswith("RECORD "):
            return json.loads(line[len("RECORD "):])
    raise RuntimeError(f"{' '.join(cmd)} gave no record: {out.stderr[-2000:]}")
