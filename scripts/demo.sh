#!/usr/bin/env bash
# Set up a virtual environment with the project, then run the main job (slosh demo).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
.venv/bin/python -m pip install --quiet --disable-pip-version-check -e .
exec .venv/bin/slosh demo "$@"
