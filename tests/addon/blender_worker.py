"""The Blender side of sc_harness: install + enable the extension, then run test bodies on request."""

import importlib.util
import os
import sys
import traceback

# The protocol uses the original stdout; everything Blender or the tests print goes to stderr.
_proto_out = os.fdopen(os.dup(1), "wb")
os.dup2(2, 1)
_proto_in = sys.stdin.buffer
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import sc_harness  # noqa: E402

MODULES = {}


def install(zip_path):
    # before Blender adds the extensions' site-packages: a pygeodesic that is not the bundled wheel
    spec = importlib.util.find_spec("pygeodesic")
    beside = None if spec is None else (spec.origin or str(list(spec.submodule_search_locations or [])))
    import bpy

    res = bpy.ops.extensions.package_install_files(
        filepath=zip_path, repo="user_default", enable_on_install=True
    )
    mod = "bl_ext.user_default.surface_coords"
    enabled = mod in {a.module for a in bpy.context.preferences.addons}
    if res != {"FINISHED"} or not enabled:
        raise RuntimeError(f"install returned {res}; enabled={enabled}")
    return {
        "module": mod,
        "user_dir": os.environ["BLENDER_USER_RESOURCES"],
        "addons": sorted(a.module for a in bpy.context.preferences.addons),
        "version": bpy.app.version_string,
        "python": sys.version.split()[0],
        "numpy": __import__("numpy").__version__,
        "pygeodesic_beside": beside,
    }


def load(path):
    if path not in MODULES:
        name = "scw_" + os.path.splitext(os.path.basename(path))[0]
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
        MODULES[path] = mod
    return MODULES[path]


def main():
    try:
        info = install(sys.argv[1])
    except Exception:
        sc_harness.send(_proto_out, ("error", traceback.format_exc()))
        return 1
    sc_harness.send(_proto_out, ("ready", info))
    import sc_blender

    while True:
        try:
            msg = sc_harness.recv(_proto_in)
        except EOFError:
            return 0
        if msg[0] == "quit":
            return 0
        _, path, name, kwargs = msg
        try:
            sc_blender.reset_scene()
            getattr(load(path), name)(**kwargs)
            sc_harness.send(_proto_out, ("ok", None))
        except (Exception, AssertionError):
            tb = traceback.format_exc()
            sc_harness.send(_proto_out, ("fail", tb))
            continue
        except BaseException as ex:  # pytest.skip() raises a BaseException subclass
            if type(ex).__name__ == "Skipped":
                sc_harness.send(_proto_out, ("skip", str(ex)))
                continue
            raise
        sys.stdout.flush()
        sys.stderr.flush()


if __name__ == "__main__":
    sys.exit(main())
