"""Packaging: the zip Blender's own builder makes, its validation, install and enable in a sandbox."""

import re
import subprocess
import sys
import tomllib
import zipfile

from sc_harness import REPO, in_blender

PYGEODESIC = "0.1.11"
HOST_WHEELS = [
    f"wheels/pygeodesic-{PYGEODESIC}-{t}-{t}-manylinux_2_17_x86_64.manylinux2014_x86_64.whl"
    for t in ("cp311", "cp313")
]


def test_manifest_declares_extension_identity_and_wheels_for_both_python_lines_per_platform():
    m = tomllib.loads((REPO / "blender_manifest.toml").read_text())
    assert (m["schema_version"], m["id"], m["type"]) == ("1.0.0", "surface_coords", "add-on")
    # 4.5.0: the oldest Blender tested here; every release from 4.2.13 on filters wheels by Python tag
    assert m["name"] == "Surface Coordinates" and m["blender_version_min"] == "4.5.0"
    assert m["license"] == ["SPDX:GPL-3.0-or-later"]
    assert set(m["platforms"]) == {"linux-x64", "windows-x64", "macos-arm64", "macos-x64"}
    sys.path.insert(0, str(REPO / "scripts"))
    import build_extension

    for plat in m["platforms"]:
        served = sorted(w for w in m["wheels"] if plat in build_extension.wheel_platforms(w))
        tags = [
            re.search(rf"pygeodesic-{re.escape(PYGEODESIC)}-(cp3\d+)-(cp3\d+)-", w).groups() for w in served
        ]
        # Blender 4.5 LTS runs Python 3.11, 5.1 and newer 3.13: one wheel each, on every platform
        assert tags == [("cp311", "cp311"), ("cp313", "cp313")], f"{plat}: {served}"
    # each bundled file is pinned by its hash
    assert {w.rsplit("/", 1)[-1] for w in m["wheels"]} == set(build_extension.WHEEL_SHA256)


def test_zip_holds_only_the_extension_and_passes_blender_validate(extension_zip):
    names = zipfile.ZipFile(extension_zip).namelist()
    assert "blender_manifest.toml" in names and "__init__.py" in names
    assert any(n.startswith("addon/") for n in names) and "core/__init__.py" in names
    assert sorted(n for n in names if n.startswith("wheels/")) == HOST_WHEELS
    import hashlib

    sys.path.insert(0, str(REPO / "scripts"))
    import build_extension

    for n in HOST_WHEELS:
        data = zipfile.ZipFile(extension_zip).read(n)
        assert hashlib.sha256(data).hexdigest() == build_extension.WHEEL_SHA256[n.split("/")[-1]], n
    assert not [n for n in names if n.startswith(("tests/", "scripts/", "bench/", ".")) or "__pycache__" in n]
    manifest = zipfile.ZipFile(extension_zip).read("blender_manifest.toml").decode()
    assert 'platforms = ["linux-x64"]' in manifest
    sys.path.insert(0, str(REPO / "scripts"))
    import build_extension

    r = subprocess.run(
        [sys.executable, str(build_extension.blender_ext_script()), "validate", str(extension_zip)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stdout + r.stderr


def test_addon_code_uses_relative_imports_and_never_edits_sys_path():
    for path in list((REPO / "addon").rglob("*.py")) + [REPO / "__init__.py"]:
        text = path.read_text()
        assert "sys.path" not in text, path
        assert not re.search(r"^\s*(import|from)\s+(core|addon)\b", text, re.M), f"absolute import in {path}"
        assert not re.search(r"^\s*import\s+(urllib|requests|socket|http)", text, re.M), f"network in {path}"
        assert not re.search(r"[\"']bl_ext\.", text), f"hard-coded package name in {path}"
    for path in (REPO / "core").rglob("*.py"):
        assert not re.search(r"^\s*(import|from)\s+bpy\b", path.read_text(), re.M), (
            f"core imports bpy: {path}"
        )


@in_blender
def test_extension_installs_into_sandbox_and_registers_operators():
    import os
    import sys

    import bpy
    import sc_blender as B

    assert B.PKG in {a.module for a in bpy.context.preferences.addons}
    user = os.environ["BLENDER_USER_RESOURCES"]
    assert os.path.isdir(os.path.join(user, "extensions", "user_default", "surface_coords", "core"))
    py = "python{}.{}".format(*sys.version_info[:2])
    site = os.path.join(user, "extensions", ".local", "lib", py, "site-packages", "pygeodesic")
    assert os.path.isdir(site), f"the bundled pygeodesic wheel was not installed for {py}"
    for op in (
        "mesh.surface_coords_compute",
        "mesh.surface_coords_decal",
        "mesh.surface_coords_colors",
        "mesh.surface_coords_show",
        "object.surface_coords_correspond",
    ):
        mod, name = op.split(".")
        rna = getattr(getattr(bpy.ops, mod), name).get_rna_type()
        assert rna.identifier, op
        cls = getattr(bpy.types, f"{mod.upper()}_OT_{name}")
        assert cls.bl_options == {"REGISTER", "UNDO"}, op
    assert B.ext("addon.preferences").ADDON_ID == B.PKG
    prefs = bpy.context.preferences.addons[B.PKG].preferences
    assert (prefs.planar, prefs.tangent, prefs.iso_lines) == ("mean_value", "project", 20)


@in_blender
def test_every_operator_runs_with_defaults_alone():
    import bpy
    import sc_blender as B

    a = B.grid(10, 10, name="A")
    b = B.grid(10, 10, name="B")
    for ob in (a, b):
        B.edit_select(
            ob,
            [
                B.nearest_vertex(ob, p)
                for p in ((-0.5, -0.5, 0), (0.5, -0.5, 0), (0.5, 0.5, 0), (-0.5, 0.5, 0))
            ],
        )
        for op in (
            "surface_coords_compute",
            "surface_coords_decal",
            "surface_coords_colors",
            "surface_coords_show",
        ):
            assert getattr(bpy.ops.mesh, op)() == {"FINISHED"}, op
        bpy.ops.object.mode_set(mode="OBJECT")
    B.activate(a)
    b.select_set(True)
    bpy.context.view_layer.objects.active = b
    assert bpy.ops.object.surface_coords_correspond() == {"FINISHED"}


def test_every_platform_zip_is_built_and_validated_by_blenders_builder_with_both_wheels(tmp_path):
    """`make extension`: one zip per platform, each with that platform's cp311 and cp313 wheels, built
    and validated by this Blender's own builder."""
    import os

    r = subprocess.run(
        [sys.executable, str(REPO / "scripts" / "build_extension.py"), "--output-dir", str(tmp_path)],
        capture_output=True,
        text=True,
        cwd=str(REPO),
        timeout=900,
    )
    if r.returncode == 3 and not os.environ.get("CI"):
        import pytest

        pytest.skip(
            "pip cannot reach the package index to fetch the wheels:\n" + (r.stdout + r.stderr)[-1500:]
        )
    assert r.returncode == 0, r.stdout + r.stderr
    expect = {
        "linux_x64": {
            "cp311-cp311-manylinux_2_17_x86_64.manylinux2014_x86_64",
            "cp313-cp313-manylinux_2_17_x86_64.manylinux2014_x86_64",
        },
        "windows_x64": {"cp311-cp311-win_amd64", "cp313-cp313-win_amd64"},
        "macos_arm64": {"cp311-cp311-macosx_11_0_arm64", "cp313-cp313-macosx_11_0_arm64"},
        "macos_x64": {"cp311-cp311-macosx_10_9_x86_64", "cp313-cp313-macosx_10_13_x86_64"},
    }
    version = tomllib.loads((REPO / "blender_manifest.toml").read_text())["version"]
    assert sorted(p.name for p in tmp_path.glob("*.zip")) == sorted(
        f"surface_coords-{version}-{p}.zip" for p in expect
    )
    for plat, tags in expect.items():
        z = zipfile.ZipFile(tmp_path / f"surface_coords-{version}-{plat}.zip")
        wheels = {
            n[len(f"wheels/pygeodesic-{PYGEODESIC}-") : -len(".whl")]
            for n in z.namelist()
            if n.startswith("wheels/")
        }
        assert wheels == tags, (plat, wheels)
        assert f'platforms = ["{plat.replace("_", "-")}"]' in z.read("blender_manifest.toml").decode()
        assert f"built and validated {tmp_path / z.filename.split('/')[-1]}" in r.stdout, r.stdout[-2000:]
