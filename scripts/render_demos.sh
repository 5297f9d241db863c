#!/usr/bin/env bash
# The main job: set up, then render every demo to out/ with a contact sheet and a timing table.
# BLENDER_VERSION=4.5.17 (or 4.2.23) renders with that Blender instead of 5.0.1 (scripts/setup_venv.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=$(bash scripts/setup_venv.sh | tail -n 1)
exec "$PY" scripts/render_all.py "$@"
