#!/usr/bin/env python3
"""Build the Surface Coordinates extension zips into dist/ (``make extension``).

Steps:
1. fetch the pygeodesic wheels the manifest lists into ``wheels/`` (gitignored) with pip;
2. stage the extension files (manifest, ``__init__.py``, ``addon/``, ``core/``, ``wheels/``,
   ``LICENSE`` if present) into ``build/extension``;
3. run Blender's own extension builder (``blender_ext.py build --split-platforms``) from the
   installed ``bpy`` package -- no Blender binary needed -- and ``validate`` every zip.

``--platform linux-x64`` (repeatable) builds only the given platforms (tests use the host's).
Exit code 3 means the wheels could not be fetched (pip could not reach the package index).
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MANIFEST = ROOT / "blender_manifest.toml"
WHEELS = ROOT / "wheels"
STAGE = ROOT / "build" / "extension"
DIST = ROOT / "dist"
EXIT_NO_WHEELS = 3

# Wheel platform tag (the last part of the file name) -> the pip --platform to ask for.
PIP_PLATFORM = {
    "manylinux_2_17_x86_64.manylinux2014_x86_64": "manylinux2014_x86_64",
    "win_amd64": "win_amd64",
    "macosx_10_9_universal2": "macosx_10_9_universal2",
    "macosx_10_9_x86_64": "macosx_10_9_x86_64",
    "macosx_10_13_x86_64": "macosx_10_13_x86_64",
    "macosx_11_0_arm64": "macosx_11_0_arm64",
}


# sha256 of every wheel the manifest lists, as published on PyPI: a fresh machine bundles the same bytes
WHEEL_SHA256 = {
    "pygeodesic-0.1.11-cp311-cp311-manylinux_2_17_x86_64.manylinux2014_x86_64.whl": "054242d85e7c7ed0c65d8de94aebb869c0a29b0b1719bfbc4f321088159e5255",  # noqa: E501
    "pygeodesic-0.1.11-cp313-cp313-manylinux_2_17_x86_64.manylinux2014_x86_64.whl": "667dbfc3692b0d205140275157e6275d05910de9b3cecadff2d439ebb5386e8d",  # noqa: E501
    "pygeodesic-0.1.11-cp311-cp311-win_amd64.whl": "e8aad25facf737ce70669e6bf16056426ae0f786721f272077ee6fbc2dfdff1c",  # noqa: E501
    "pygeodesic-0.1.11-cp313-cp313-win_amd64.whl": "a76e838faf172001a12ca4cab6f6df17fc5e8cba13dd2317675df83e8a14c9ae",  # noqa: E501
    "pygeodesic-0.1.11-cp311-cp311-macosx_11_0_arm64.whl": "a6bde2fef5e06e6d3579bae9273dde166e068abd67616c76b96be10cd70ef9e9",  # noqa: E501
    "pygeodesic-0.1.11-cp313-cp313-macosx_11_0_arm64.whl": "4ebb75522b7e668a056ae33958d912dfbf5f6926048eb581cd1411c109a60475",  # noqa: E501
    "pygeodesic-0.1.11-cp311-cp311-macosx_10_9_x86_64.whl": "02228e385e8ae35d520f9de8872063f88a1faf475e396a3363617b83a2fb51d3",  # noqa: E501
    "pygeodesic-0.1.11-cp313-cp313-macosx_10_13_x86_64.whl": "223e77235d0cefafb9b37ab2bcd8b99f94d4f819dfcf18c32e6f83d270eaf614",  # noqa: E501
}


def sha256(path: Path) -> str:
    import hashlib

    return hashlib.sha256(path.read_bytes()).hexdigest()


def blender_ext_script() -> Path:
    import importlib.util

    spec = importlib.util.find_spec("bpy")
    if spec is None or spec.origin is None:
        sys.exit("error: the bpy package is not installed (run `make venv`)")
    hits = sorted(Path(spec.origin).parent.glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    if not hits:
        sys.exit("error: blender_ext.py not found inside the bpy package")
    return hits[-1]


def wheel_platforms(wheel_name: str) -> list[str]:
    """Blender platforms served by a wheel file name (same rules as blender_ext.py)."""
    tag = Path(wheel_name).stem.split("-", 4)[4].split("-")[-1]
    out = []
    for part in tag.split("."):
        if part.startswith(("manylinux", "musllinux", "linux")):
            out.append("linux-x64" if part.endswith("x86_64") else "linux-arm64")
        elif part.startswith("win"):
            out.append("windows-x64" if part.endswith("amd64") else "windows-arm64")
        elif part.startswith("macosx"):
            if part.endswith("universal2"):
                out += ["macos-x64", "macos-arm64"]
            elif part.endswith("arm64"):
                out.append("macos-arm64")
            else:
                out.append("macos-x64")
    return sorted(set(out))


def fetch_wheels(wheels: list[str]) -> bool:
    WHEELS.mkdir(exist_ok=True)
    ok = True
    for rel in wheels:
        name = Path(rel).name
        if (WHEELS / name).exists():
            continue
        dist, version, py, abi, plat = Path(name).stem.split("-", 4)
        cmd = [
            sys.executable,
            "-m",
            "pip",
            "download",
            "--quiet",
            "--no-deps",
            "--only-binary=:all:",
            "--platform",
            PIP_PLATFORM.get(plat, plat),
            "--python-version",
            py[2] + "." + py[3:],
            "--implementation",
            "cp",
            "--abi",
            abi,
            f"{dist}=={version}",
            "-d",
            str(WHEELS),
        ]
        print("fetching", name, flush=True)
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0 or not (WHEELS / name).exists():
            sys.stderr.write(f"error: could not fetch {name} with pip:\n{r.stdout}{r.stderr}\n")
            ok = False
    return ok


def check_wheels(wheels: list[str]) -> bool:
    """Every wheel to bundle has the sha256 pinned in WHEEL_SHA256 (a mismatching file is removed)."""
    ok = True
    for rel in wheels:
        name = Path(rel).name
        want = WHEEL_SHA256.get(name)
        if want is None:
            print(
                f"error: no sha256 pinned for {name}: add it to WHEEL_SHA256 in {Path(__file__).name}",
                file=sys.stderr,
            )
            ok = False
        elif (got := sha256(WHEELS / name)) != want:
            print(f"error: {name} has sha256 {got}, expected {want}; removed it, run again", file=sys.stderr)
            (WHEELS / name).unlink()
            ok = False
    return ok


def staged_manifest(text: str, platforms: list[str], wheels: list[str]) -> str:
    plat = "platforms = [" + ", ".join(f'"{p}"' for p in platforms) + "]"
    text = re.sub(r"(?m)^platforms\s*=\s*\[[^\]]*\]", plat, text)
    whl = "wheels = [\n" + "".join(f'  "{w}",\n' for w in wheels) + "]"
    return re.sub(r"(?ms)^wheels\s*=\s*\[.*?\]", whl, text)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "--platform",
        action="append",
        default=[],
        help="build only this Blender platform (e.g. linux-x64); repeatable",
    )
    ap.add_argument("--output-dir", default=str(DIST), help="where the zips go (default dist/)")
    args = ap.parse_args(argv)

    text = MANIFEST.read_text(encoding="utf-8")
    manifest = tomllib.loads(text)
    platforms = list(manifest["platforms"])
    if args.platform:
        unknown = sorted(set(args.platform) - set(platforms))
        if unknown:
            print(f"error: platform(s) {unknown} not in the manifest {platforms}", file=sys.stderr)
            return 2
        platforms = [p for p in platforms if p in args.platform]
    wheels = [w for w in manifest.get("wheels", []) if set(wheel_platforms(w)) & set(platforms)]
    for p in platforms:
        if not any(p in wheel_platforms(w) for w in wheels):
            print(f"error: no pygeodesic wheel listed for {p}", file=sys.stderr)
            return 2

    if not fetch_wheels(wheels):
        return EXIT_NO_WHEELS
    if not check_wheels(wheels):
        return 1

    if STAGE.exists():
        shutil.rmtree(STAGE)
    STAGE.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".*")
    (STAGE / "blender_manifest.toml").write_text(staged_manifest(text, platforms, wheels), encoding="utf-8")
    shutil.copy2(ROOT / "__init__.py", STAGE / "__init__.py")
    for pkg in ("addon", "core"):
        shutil.copytree(ROOT / pkg, STAGE / pkg, ignore=ignore)
    for extra in ("LICENSE", "LICENSE.txt", "LICENSE.md"):
        if (ROOT / extra).exists():
            shutil.copy2(ROOT / extra, STAGE / extra)
    (STAGE / "wheels").mkdir()
    for w in wheels:
        shutil.copy2(WHEELS / Path(w).name, STAGE / "wheels" / Path(w).name)

    out = Path(args.output_dir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    version = manifest["version"]
    for p in platforms:
        old = out / f"{manifest['id']}-{version}-{p.replace('-', '_')}.zip"
        if old.exists():
            old.unlink()
    tool = blender_ext_script()
    r = subprocess.run(
        [
            sys.executable,
            str(tool),
            "build",
            "--source-dir",
            str(STAGE),
            "--output-dir",
            str(out),
            "--split-platforms",
        ]
    )
    if r.returncode != 0:
        print("error: blender_ext.py build failed", file=sys.stderr)
        return r.returncode
    for p in platforms:
        z = out / f"{manifest['id']}-{version}-{p.replace('-', '_')}.zip"
        if not z.exists():
            print(f"error: expected {z} was not built", file=sys.stderr)
            return 1
        r = subprocess.run([sys.executable, str(tool), "validate", str(z)])
        if r.returncode != 0:
            print(f"error: {z.name} failed validation", file=sys.stderr)
            return r.returncode
        print("built and validated", z.relative_to(ROOT) if z.is_relative_to(ROOT) else z)
    return 0


if __name__ == "__main__":
    sys.exit(main())
