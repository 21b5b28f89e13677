#!/usr/bin/env bash
# Run the rod tests of the MuJoCo 3.x "cable" backend in a second virtual environment.
# MuJoCo 4 removed the composite cable, so these tests skip in the main venv; here they run.
# Usage: bash scripts/test_cable.sh [VENV_DIR]   (default .venv-mj3, created if absent)
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${1:-.venv-mj3}"
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
fi
if ! "$VENV/bin/python" -c "import mujoco, softarm_env, sys; sys.exit(int(mujoco.__version__.split('.')[0]) >= 4)" 2>/dev/null; then
    "$VENV/bin/pip" install -q -e '.[dev]' 'mujoco<4'
fi
"$VENV/bin/python" -m pytest -q tests/test_models_cable.py tests/test_models.py
