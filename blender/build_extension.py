"""Build the Blender extension's .zip: ``make blender-extension`` (run by .venv-blender's Python, which has bpy).

The way Blender's extension manual bundles Python packages: lieshape's wheel (built from this checkout) and the
wheels of its runtime dependencies, downloaded unmodified from the package index for Blender's CPython 3.11 and each
platform asked for, go into ``wheels/``; the manifest's ``wheels`` list names them; Blender's own builder
(``blender_ext.py build``, shipped inside the bpy wheel) validates the manifest and writes the zip.

Left out: numpy (Blender ships numpy 1.26 and its modules are built against it) and usd-core (Blender ships its own
USD Python bindings, ``pxr``; a second USD in one process would clash; lieshape imports pxr only to write a stage).

    python blender/build_extension.py OUTPUT_DIR [--platforms linux-x64 windows-x64 macos-arm64 ...]
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT / "blender" / "lieshape_blender"
PYTHON_VERSION = "3.11"  # Blender 4.2 - 5.0
SHIPPED_BY_BLENDER = {"numpy", "usd-core"}
PLATFORM_TAGS = {  # Blender's platform names -> the wheel platform tags pip may pick for it
    "linux-x64": ["manylinux_2_28_x86_64", "manylinux_2_17_x86_64", "manylinux2014_x86_64", "manylinux1_x86_64"],
    "windows-x64": ["win_amd64"],
    "macos-arm64": [f"macosx_{v}_0_arm64" for v in (11, 12, 13, 14)],
    "macos-x64": [f"macosx_{v}_x86_64" for v in ("10_9", "10_15", "11_0", "12_0", "13_0")],
}


def requirement_name(requirement: str) -> str:
    for stop in "<>=!~;[ ":
        requirement = requirement.split(stop)[0]
    return requirement.strip().lower().replace("_", "-")


def runtime_requirements() -> list[str]:
    """lieshape's core dependencies (pyproject.toml) less the ones Blender ships."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    return [r for r in project["dependencies"] if requirement_name(r) not in SHIPPED_BY_BLENDER]


def run(*cmd: str) -> None:
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)


def build(out: Path, platforms: list[str]) -> Path:
    stage = out / "stage" / "lieshape"
    if stage.exists():
        shutil.rmtree(stage)
    shutil.copytree(SOURCE, stage, ignore=shutil.ignore_patterns("__pycache__", "wheels", "*.pyc"))
    wheels = stage / "wheels"
    wheels.mkdir()
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check"]
    run(*pip, "wheel", "--quiet", "--no-deps", "--wheel-dir", str(wheels), str(ROOT))
    constraints = out / "stage" / "constraints.txt"
    constraints.write_text("numpy<2\n")  # what Blender's numpy 1.26 takes
    for platform in platforms:
        tags = [a for tag in PLATFORM_TAGS[platform] for a in ("--platform", tag)]
        run(*pip, "download", "--quiet", "--dest", str(wheels), "--only-binary=:all:", "--python-version",
            PYTHON_VERSION, *tags, "-c", str(constraints), *runtime_requirements())  # fmt: skip
    for whl in list(wheels.glob("*.whl")):
        if requirement_name(whl.name.split("-")[0]) in SHIPPED_BY_BLENDER:
            whl.unlink()
    names = sorted(f"./wheels/{w.name}" for w in wheels.glob("*.whl"))
    manifest = (stage / "blender_manifest.toml").read_text()
    listed = "wheels = [\n" + "".join(f'  "{n}",\n' for n in names) + "]"
    manifest = manifest.replace("wheels = []", listed).replace(
        'platforms = ["linux-x64"]', "platforms = [" + ", ".join(f'"{p}"' for p in platforms) + "]"
    )
    (stage / "blender_manifest.toml").write_text(manifest)
    builder = next(Path(p) for p in sys.path if (Path(p) / "bpy").is_dir()) / "bpy"
    cli = next(builder.glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    zip_path = out / f"lieshape-{tomllib.loads(manifest)['version']}-{'_'.join(platforms)}.zip"
    run(sys.executable, str(cli), "build", "--source-dir", str(stage), "--output-filepath", str(zip_path))
    size = sum(w.stat().st_size for w in wheels.glob("*.whl"))
    print(
        f"{zip_path}: {len(names)} wheels, {size / 2**20:.0f} MiB of wheels, "
        f"zip {zip_path.stat().st_size / 2**20:.0f} MiB"
    )
    return zip_path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("output", type=Path)
    parser.add_argument("--platforms", nargs="+", default=["linux-x64"], choices=sorted(PLATFORM_TAGS))
    args = parser.parse_args(argv)
    build(args.output.resolve(), args.platforms)
    return 0


if __name__ == "__main__":
    sys.exit(main())
