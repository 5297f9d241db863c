"""Build and validate the installable extension zip with Blender's own extension tool.

    python scripts/build_extension.py [--out-dir dist]

Stages blender_manifest.toml + the shaderdemo_addon package into one folder (Blender
wants the manifest beside __init__.py), then runs the `blender_ext.py` that ships in
the bpy wheel (`build`, then `validate`) — the same code as
`blender --command extension build`.
"""

from __future__ import annotations

import argparse
import importlib.util
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PACKAGE = REPO / "shaderdemo_addon"
MANIFEST = REPO / "blender_manifest.toml"


def blender_ext_tool() -> Path:
    spec = importlib.util.find_spec("bpy")
    if spec is None or spec.origin is None:
        raise SystemExit("build_extension: the bpy module is not installed (pip install bpy==5.0.1)")
    bpy_root = Path(spec.origin).parent
    matches = sorted(bpy_root.glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    if not matches:
        raise SystemExit(f"build_extension: blender_ext.py not found under {bpy_root}")
    return matches[-1]


def build(out_dir: Path) -> Path:
    """Returns the path of the validated zip."""
    tool = blender_ext_tool()
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="shaderdemo_ext_") as staging:
        source = Path(staging) / "shaderdemo"
        shutil.copytree(PACKAGE, source, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        shutil.copy2(MANIFEST, source / MANIFEST.name)
        license_file = REPO / "LICENSE"
        if license_file.exists():
            shutil.copy2(license_file, source / "LICENSE")
        before = set(out_dir.glob("*.zip"))
        subprocess.run([sys.executable, str(tool), "build", "--source-dir", str(source),
                        "--output-dir", str(out_dir)], check=True)
    built = sorted(set(out_dir.glob("shaderdemo-*.zip")) - before) or sorted(out_dir.glob("shaderdemo-*.zip"))
    if not built:
        raise SystemExit("build_extension: blender_ext.py built no zip")
    zip_path = max(built, key=lambda p: p.stat().st_mtime)
    subprocess.run([sys.executable, str(tool), "validate", str(zip_path)], check=True)
    return zip_path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", default=str(REPO / "dist"))
    args = parser.parse_args()
    zip_path = build(Path(args.out_dir))
    print(f"build_extension: built and validated {zip_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
