#!/usr/bin/env bash
# Installs mlsrk with its test tools into ./.venv and runs every test: pytest, then the
# C++ unit tests under ctest. This is the README's test command and what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PY" -m venv .venv
. .venv/bin/activate
python -m pip install --upgrade pip >/dev/null
python -m pip install ".[test]"
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
python -m pytest -q
cmake -S . -B build/ctest -G Ninja -DMLSRK_BUILD_TESTS=ON -DMLSRK_BUILD_PYTHON=OFF \
  -DPython_EXECUTABLE="$(command -v python)"
cmake --build build/ctest -j 2
ctest --test-dir build/ctest --output-on-failure
