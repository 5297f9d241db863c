#!/usr/bin/env bash
# The main job: set up, then render every demo to out/ with a contact sheet and a timing table.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup_venv.sh
exec .venv/bin/python scripts/render_all.py "$@"
