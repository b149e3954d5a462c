"""Blender lines and platforms: the bundled wheel is what loads, pygeodesic's NumPy-2 fix
holds inside Blender, a platform without the library still registers and says so, and Blender's own
installer refuses a zip that is not for this Blender or this platform.

``make test`` runs this file under bpy 5.3.1, 5.2.4 and 4.5.17, in environments without pygeodesic.
"""

import os
import re
import subprocess
import sys

import pytest
from sc_harness import in_blender, zip_variant

MISSING = "Geodesic library missing for this platform"


def test_no_pygeodesic_is_installed_beside_blender(blender_worker):
    beside = blender_worker.ready_info["pygeodesic_beside"]
    if beside and not os.environ.get("CI"):
        pytest.skip(
            f"this Python has its own pygeodesic ({beside}), so the tests cannot show that the bundled "
            "wheel alone suffices; `make test` runs them in .venv-<line> without it"
        )
    assert beside is None, (
        f"pygeodesic is installed beside Blender ({beside}): the bundled wheel is not tested"
    )


@in_blender
def test_bundled_pygeodesic_wheel_is_what_loads_and_bounded_propagations_are_exact():
    import sysconfig

    import numpy as np
    import sc_blender as B

    geodesic = B.ext("core.distances.geodesic")
    geo = geodesic.load_pygeodesic()
    import pygeodesic

    user = os.path.realpath(os.environ["BLENDER_USER_RESOURCES"])
    site = os.path.join(
        user, "extensions", ".local", "lib", "python{}.{}".format(*sys.version_info[:2]), "site-packages"
    )
    for f in (pygeodesic.__file__, geo.__file__):
        assert os.path.realpath(f).startswith(site + os.sep), (
            f"{f} is not the wheel bundled in the zip ({site})"
        )
    # the binary Blender picked from the two bundled wheels is the one for this Python (cp311 / cp313)
    assert geo.__file__.endswith(sysconfig.get_config_var("EXT_SUFFIX")), geo.__file__
    from importlib.metadata import version

    assert version("pygeodesic") == "0.1.11"

    # core's defence of the int32 best_source overflow (NumPy 2 raises on it) acts on the bundled module
    assert isinstance(geo.numpy, geodesic.WideIndexNumpy)
    shapes = B.ext("core.mesh.shapes")
    V, F = shapes.grid(41, jitter=0.3)
    solver = geodesic.GeodesicSolver(V, F)
    raw = geo.PyGeodesicAlgorithmExact(np.ascontiguousarray(V, float), np.ascontiguousarray(F, np.int32))
    _, best = raw.geodesicDistances(np.array([0], dtype=np.int32), None, 0.2)
    assert np.asarray(best).dtype == np.int64
    for source, radius in ((0, 0.3), (820, 0.5), (1000, 0.15)):
        full = solver.distances(source)
        bounded = solver.distances(source, radius)
        reached = np.isfinite(bounded)
        assert reached[full <= radius].all() and (full <= radius).sum() > 10
        assert not reached.all()
        assert np.max(np.abs(bounded[reached] - full[reached])) <= 1e-12


# --- a platform where pygeodesic cannot load ------------------------------------------------------


def _captured(fn):
    """(fn(), everything printed to fd 1 and 2 meanwhile: Blender prints operator reports there)."""
    import ctypes
    import tempfile

    libc = ctypes.CDLL(None)
    with tempfile.TemporaryFile() as tmp:
        sys.stdout.flush()
        sys.stderr.flush()
        libc.fflush(None)
        saved = os.dup(1), os.dup(2)
        os.dup2(tmp.fileno(), 1)
        os.dup2(tmp.fileno(), 2)
        try:
            result = fn()
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            libc.fflush(None)
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
        tmp.seek(0)
        return result, tmp.read().decode("utf-8", "replace")


class _Layout:
    """Records the labels a panel draws (headless Blender has no UI to draw into)."""

    def __init__(self, log):
        self.log, self.enabled, self.alert, self.use_property_split = log, True, False, False

    def label(self, text="", icon="NONE"):
        self.log.append(text)

    def operator(self, *a, **k):
        return type("Props", (), {})()

    def operator_menu_enum(self, *a, **k):
        pass

    def prop(self, *a, **k):
        pass

    def box(self):
        return self

    def row(self, **k):
        return self

    def column(self, **k):
        return self

    def grid_flow(self, **k):
        return self


def _says_the_geodesic_library_is_missing():
    """Runs inside a Blender where pygeodesic cannot load (the add-on enabled): registered, the panel
    says so, every operator that needs geodesics refuses with that sentence and writes nothing, the
    four that do not (set polygon, reorder, clear, remove decal) work and warn."""
    import bpy
    import sc_blender as B

    assert B.PKG in {a.module for a in bpy.context.preferences.addons}
    lib = B.ext("addon.geodesic_library")
    why = lib.missing()
    assert why and why.startswith(MISSING) and "linux-x64" in why, why

    log = []
    bpy.types.VIEW3D_PT_surface_coords.draw(type("P", (), {"layout": _Layout(log)})(), bpy.context)
    assert log[0] == f"{MISSING} (linux-x64)", log
    assert any("Compute and the applications are off" in t for t in log), log

    ob = B.grid(10, 10, name="A")
    corners = [
        B.nearest_vertex(ob, p) for p in ((-0.5, -0.5, 0), (0.5, -0.5, 0), (0.5, 0.5, 0), (-0.5, 0.5, 0))
    ]
    before = {a.name for a in ob.data.attributes if not a.name.startswith(".")}
    B.edit_select(ob, corners)
    # every operator of the extension (as bpy.ops lists them): those that compute geodesics refuse
    ops = {
        f"{m}.{n}": getattr(bpy.types, f"{m.upper()}_OT_{n}")
        for m in dir(bpy.ops)
        for n in dir(getattr(bpy.ops, m))
        if n.startswith("surface_coords")
    }
    free = {i for i, c in ops.items() if not getattr(c, "needs_geodesics", True)}
    assert free == {
        "mesh.surface_coords_set_polygon",
        "mesh.surface_coords_clear",
        "mesh.surface_coords_reorder",
        "mesh.surface_coords_remove_decal",
        "object.surface_coords_bake_decals",
        "object.surface_coords_bake_colors",
    }
    assert len(ops) - len(free) >= 5, sorted(ops)
    for idname in sorted(set(ops) - free):
        mod, name = idname.split(".")
        op = getattr(getattr(bpy.ops, mod), name)
        assert not op.poll(), idname
        with pytest.raises(RuntimeError) as ex:
            op()
        assert MISSING in str(ex.value), (idname, str(ex.value))
    res, out = _captured(lambda: bpy.ops.mesh.surface_coords_set_polygon())
    assert res == {"FINISHED"} and MISSING in out, out
    bpy.ops.object.mode_set(mode="OBJECT")
    names = {a.name for a in ob.data.attributes if not a.name.startswith(".")}
    assert names == before | {"surface_coord_corner"}, (names, before)  # only the polygon, stored

    res, out = _captured(lambda: bpy.ops.mesh.surface_coords_reorder(first=1))
    assert res == {"FINISHED"} and MISSING in out, out
    res, out = _captured(lambda: bpy.ops.mesh.surface_coords_clear())
    assert res == {"FINISHED"} and MISSING in out, out
    assert "surface_coord_corner" not in ob.data.attributes
    # Remove Decal runs (decals placed elsewhere can be removed here): with none, it says so
    with pytest.raises(RuntimeError) as ex:
        bpy.ops.mesh.surface_coords_remove_decal()
    assert "Place a decal first" in str(ex.value), str(ex.value)


def _pygeodesic_hidden_state():
    return {k: v for k, v in sys.modules.items() if k == "pygeodesic" or k.startswith("pygeodesic.")}


def _forget_extension_modules(pkg):
    """So that the next enable imports the extension afresh, as when Blender starts."""
    for k in [k for k in sys.modules if k == pkg or k.startswith(pkg + ".")]:
        del sys.modules[k]


@in_blender
def test_extension_registers_and_says_the_geodesic_library_is_missing_when_it_is_hidden():
    import addon_utils
    import bpy
    import sc_blender as B

    saved = _pygeodesic_hidden_state()
    errors = []
    addon_utils.disable(B.PKG, default_set=True, handle_error=errors.append)
    _forget_extension_modules(B.PKG)
    try:
        for k in set(saved) | {"pygeodesic", "pygeodesic.geodesic"}:
            sys.modules[k] = None  # `import pygeodesic` now raises ImportError, as with no wheel
        res, out = _captured(lambda: addon_utils.enable(B.PKG, default_set=True, handle_error=errors.append))
        assert res is not None and not errors, errors
        assert "Traceback" not in out and MISSING in out, out  # one plain line in the console
        _says_the_geodesic_library_is_missing()
    finally:
        for k in set(saved) | {"pygeodesic", "pygeodesic.geodesic"}:
            sys.modules.pop(k, None)
        sys.modules.update(saved)
        if bpy.context.object is not None and bpy.context.object.mode != "OBJECT":
            bpy.ops.object.mode_set(mode="OBJECT")
        addon_utils.disable(B.PKG, default_set=True, handle_error=errors.append)
        _forget_extension_modules(B.PKG)
        addon_utils.enable(B.PKG, default_set=True, handle_error=errors.append)
    # enabled again with the library: back to work
    assert not errors, errors
    assert B.ext("addon.geodesic_library").missing() is None
    ob = B.grid(10, 10, name="C")
    B.edit_select(ob, [B.nearest_vertex(ob, p) for p in ((-0.5, -0.5, 0), (0.5, -0.5, 0), (0, 0.5, 0))])
    assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}


def _fresh_install_without_wheel():
    import sc_blender as B

    assert "pygeodesic" not in sys.modules
    with pytest.raises(ImportError):
        import pygeodesic  # noqa: F401
    assert B.ext("addon.geodesic_library").missing()
    _says_the_geodesic_library_is_missing()


def test_zip_without_its_wheel_installs_registers_and_says_the_library_is_missing(blender_without_wheel):
    """What a user gets from a zip whose pygeodesic wheel does not load on their platform."""
    if blender_without_wheel.ready_info["pygeodesic_beside"]:
        pytest.skip("this Python has its own pygeodesic: a wheel-less install still finds it")
    blender_without_wheel.call(__file__, "_fresh_install_without_wheel", {})


# --- Blender's installer refuses what is not for this Blender or this platform --------------------

INSTALL = r"""
import os, sys
import bpy
r = bpy.ops.extensions.package_install_files(
    filepath=sys.argv[1], repo="user_default", enable_on_install=True
)
d = os.path.join(os.environ["BLENDER_USER_RESOURCES"], "extensions", "user_default", "surface_coords")
print("INSTALLED" if os.path.isdir(d) else "NOT INSTALLED", bpy.app.version_string)
"""


def _install(zip_path, user_dir):
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(user_dir))
    r = subprocess.run(
        [sys.executable, "-c", INSTALL, str(zip_path)], env=env, capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout + r.stderr


def test_blender_older_than_the_minimum_gets_blenders_refusal_naming_the_versions(extension_zip, tmp_path):
    out = _install(extension_zip, tmp_path / "ok")  # the real zip installs here ...
    assert "\nINSTALLED " in "\n" + out, out[-3000:]
    version = re.search(r"INSTALLED (\S+)", out).group(1)
    # ... and the same zip asking for a Blender newer than this one is refused by Blender itself
    newer = zip_variant(
        extension_zip,
        tmp_path / "newer.zip",
        manifest=lambda t: re.sub(r'(?m)^blender_version_min = "[^"]*"', 'blender_version_min = "99.0.0"', t),
    )
    out = _install(newer, tmp_path / "newer")
    assert "NOT INSTALLED" in out, out[-3000:]
    assert re.search(
        rf"This Blender version \({re.escape(version)}\) doesn't meet the minimum supported version "
        r"\(99\.0\.0\)",
        out,
    ), out[-3000:]


def test_zip_for_another_platform_gets_blenders_refusal_naming_the_platforms(extension_zip, tmp_path):
    """What a linux-arm64 or windows-arm64 user sees with one of our zips (no pygeodesic wheel there)."""
    arm = zip_variant(
        extension_zip,
        tmp_path / "arm.zip",
        manifest=lambda t: re.sub(
            r'(?m)^platforms = \[[^\]]*\]', 'platforms = ["linux-arm64", "windows-arm64"]', t
        ),
    )
    out = _install(arm, tmp_path / "arm")
    assert "NOT INSTALLED" in out, out[-3000:]
    assert "This platform (linux-x64) isn't one of (linux-arm64, windows-arm64)" in out, out[-3000:]
