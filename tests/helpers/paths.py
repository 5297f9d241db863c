"""Where things are, for tests at any depth of tests/."""

from __future__ import annotations

from pathlib import Path

TESTS = Path(__file__).resolve().parent.parent
REPO = TESTS.parent
PACKAGE = REPO / "shaderdemo_addon"
DATA = TESTS / "data"  # the tests' data files (tests/data/)
HELPERS = TESTS / "helpers"
