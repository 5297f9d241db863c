#!/usr/bin/env bash
# Create the venv of one Blender version and install its pinned requirements:
#   BLENDER_VERSION=5.0.1 (default) -> .venv          from requirements-5.0.1.txt
#   BLENDER_VERSION=4.5.17          -> .venv-4.5.17   from requirements-4.5.17.txt  (and so on)
# A venv that already holds exactly those requirements is reused without calling pip (the bpy
# wheels are ~375 MB). Prints the venv's python path on its last line.
set -euo pipefail
cd "$(dirname "$0")/.."
BLENDER_VERSION="${BLENDER_VERSION:-5.0.1}"
REQUIREMENTS="requirements-$BLENDER_VERSION.txt"
if [ ! -f "$REQUIREMENTS" ]; then
  supported=$(ls requirements-*.txt | sed 's/^requirements-//; s/\.txt$//' | tr '\n' ' ')
  echo "setup_venv: no $REQUIREMENTS: BLENDER_VERSION must be one of: $supported" >&2
  exit 1
fi
if [ "$BLENDER_VERSION" = "5.0.1" ]; then VENV=.venv; else VENV=".venv-$BLENDER_VERSION"; fi
PYTHON="${PYTHON:-$(command -v python3.11 || true)}"
if [ -z "$PYTHON" ]; then
  echo "setup_venv: CPython 3.11 is required (the bpy wheels are built for it); set PYTHON=/path/to/python3.11" >&2
  exit 1
fi
STAMP="$VENV/.shaderdemo-requirements"
if [ -x "$VENV/bin/python" ] && [ -f "$STAMP" ] && cmp -s "$STAMP" "$REQUIREMENTS"; then
  echo "$VENV/bin/python"
  exit 0
fi
if [ ! -x "$VENV/bin/python" ]; then
  "$PYTHON" -m venv "$VENV"
fi
echo "setup_venv: installing $REQUIREMENTS into $VENV" >&2
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r "$REQUIREMENTS" >&2
cp "$REQUIREMENTS" "$STAMP"
echo "$VENV/bin/python"
