#!/usr/bin/env bash
# Run the rod tests under MuJoCo 3.x in a second virtual environment: the "cable" backend (MuJoCo 4
# removed the composite cable, so its tests skip in the main venv) and the "chain" rod with its
# ideal sleeve, which must hold on both major versions, and the MJCF export of the envs.
# Usage: bash scripts/test_mujoco3.sh [VENV_DIR]   (default .venv-mj3, created if absent)
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${1:-.venv-mj3}"
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
fi
if ! "$VENV/bin/python" -c "import mujoco, softarm_env, hypothesis, sys; sys.exit(int(mujoco.__version__.split('.')[0]) >= 4)" 2>/dev/null; then
    "$VENV/bin/pip" install -q -e '.[dev]' 'mujoco<4'
fi
"$VENV/bin/python" -m pytest -q -n 2 tests/test_models_cable.py tests/test_models.py tests/test_models_chain.py tests/test_models_sleeve_ideal.py tests/test_model_export.py
