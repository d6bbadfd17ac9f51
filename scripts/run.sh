#!/usr/bin/env bash
# Installs mlsrk into ./.venv and runs the built-in default scene (results + preview in
# ./mlsrk_out). This is the README's main command.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PY" -m venv .venv
. .venv/bin/activate
python -m pip install --upgrade pip >/dev/null
python -m pip install .
mlsrk run "$@"
