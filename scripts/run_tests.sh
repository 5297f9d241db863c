#!/usr/bin/env bash
# Set up, then run the test suite (one Blender process, one GPU context). pytest exits
# non-zero when a test fails and 5 when none ran: both fail this script.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup_venv.sh
exec .venv/bin/python -m pytest -q tests "$@"
