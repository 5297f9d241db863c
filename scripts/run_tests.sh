#!/usr/bin/env bash
# Set up, then run the test suite against one Blender (one bpy process, one GPU context):
#   bash scripts/run_tests.sh [pytest args]                         Blender 5.0.1, in .venv
#   BLENDER_VERSION=4.5.17 bash scripts/run_tests.sh [pytest args]  Blender 4.5.17, in .venv-4.5.17
# pytest exits non-zero when a test fails and 5 when none ran: both fail this script.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=$(bash scripts/setup_venv.sh | tail -n 1)
echo "run_tests: Blender ${BLENDER_VERSION:-5.0.1} ($PY)"
exec "$PY" -m pytest -q tests "$@"
