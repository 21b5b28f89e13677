#!/usr/bin/env bash
# Fresh-machine set-up: OSMesa for headless rendering, a venv, and the package with all its extras
# (tests train tiny agents and run the benchmark's quick mode, the demo runs the shipped agents).
set -euo pipefail
venv="${1:-.venv}"

if ! ldconfig -p 2>/dev/null | grep -q libOSMesa; then
    if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
        apt-get update -qq && apt-get install -y -qq libosmesa6 >/dev/null
    else
        echo "warning: libOSMesa not found; install it (Debian/Ubuntu: apt-get install libosmesa6) for headless rendering" >&2
    fi
fi

python3 -m venv "$venv"
"$venv/bin/pip" install -q --upgrade pip
# torch==2.13.0 (train extra) is the CPU wheel this project's machines carry; see pyproject.
# The constraints pin the versions the shipped agents and recorded digests were made with.
"$venv/bin/pip" install -q -c scripts/constraints.txt -e ".[dev,train,bench,sweep]"
