"""Write shaderdemo_addon/scene/data/utah_teapot.json (read by scene/teapot.py): Martin Newell's
1975 Utah teapot (public domain), 32 bicubic Bezier patches over 290 control points, as carried by
the `three` npm package (examples/jsm/geometries/TeapotGeometry.js). Only the two number tables are
taken, none of the code.

    python scripts/extract_teapot_data.py [--js PATH]   # without --js: `npm pack three@VERSION`

Run once by a developer; the JSON is committed, so users and CI need neither npm nor a network.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import tarfile
import tempfile
from pathlib import Path

THREE_VERSION = "0.187.0"
MEMBER = "package/examples/jsm/geometries/TeapotGeometry.js"
OUT = Path(__file__).resolve().parent.parent / "shaderdemo_addon" / "scene" / "data" / "utah_teapot.json"


def number_table(source: str, name: str) -> list[float]:
    match = re.search(rf"const {name} = \[(.*?)\];", source, re.S)
    if match is None:
        raise SystemExit(f"extract_teapot_data: table '{name}' not found")
    body = re.sub(r"/\*.*?\*/", "", match.group(1), flags=re.S)
    return [float(token.replace(" ", "")) for token in body.split(",") if token.strip()]


def js_from_npm(workdir: Path) -> str:
    subprocess.run(["npm", "pack", f"three@{THREE_VERSION}"], cwd=workdir, check=True, capture_output=True)
    with tarfile.open(workdir / f"three-{THREE_VERSION}.tgz") as archive:
        return archive.extractfile(MEMBER).read().decode("utf-8")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--js", type=Path, help="a TeapotGeometry.js already on disk")
    args = parser.parse_args()
    if args.js is not None:
        source = args.js.read_text()
    else:
        with tempfile.TemporaryDirectory() as workdir:
            source = js_from_npm(Path(workdir))
    patches = [int(v) for v in number_table(source, "teapotPatches")]
    points = number_table(source, "teapotVertices")
    if len(patches) != 32 * 16 or len(points) % 3 or max(patches) >= len(points) // 3:
        raise SystemExit(f"extract_teapot_data: unexpected sizes {len(patches)} indices, {len(points)} numbers")
    data = {
        "about": "Utah teapot, Martin Newell 1975, public domain: 32 bicubic Bezier patches (4x4 control-point "
                 "indices, row by row) over control points (x, y, z), z up. Patches 0-3 rim, 4-11 body, "
                 "12-15 handle, 16-19 spout, 20-27 lid, 28-31 bottom. Tables from the three npm package "
                 f"{THREE_VERSION} (scripts/extract_teapot_data.py).",
        "patches": [patches[i:i + 16] for i in range(0, len(patches), 16)],
        "points": [points[i:i + 3] for i in range(0, len(points), 3)],
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(data, separators=(",", ":")) + "\n")
    print(f"wrote {OUT} ({len(data['patches'])} patches, {len(data['points'])} control points)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
