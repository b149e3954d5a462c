# SPDX-License-Identifier: GPL-3.0-or-later
"""Whether the geodesic library (pygeodesic, bundled in the zip as one wheel per platform and Python
line) loads in this Blender.

The extension registers without it (``core`` imports pygeodesic lazily); then the panel shows
:func:`missing`'s sentence, every operator that computes geodesics refuses in ``poll`` with it (the
tooltip of the grayed-out button, or the ``RuntimeError`` a script gets) and the ones that do not
(set polygon, clear) still work and warn. Checked again each time the add-on is enabled.
"""

from __future__ import annotations

import importlib
import platform
import sys

# the platforms the zips carry a pygeodesic wheel for (blender_manifest.toml)
SERVED = ("linux-x64", "windows-x64", "macos-arm64", "macos-x64")

_state: dict = {}


def blender_platform() -> str:
    """This machine in Blender's platform names (``linux-x64``, ``windows-arm64``, ``macos-arm64``...)."""
    machine = platform.machine().lower()
    arch = {"x86_64": "x64", "amd64": "x64", "arm64": "arm64", "aarch64": "arm64"}.get(machine, machine)
    system = {"linux": "linux", "win32": "windows", "darwin": "macos"}.get(sys.platform, sys.platform)
    return f"{system}-{arch}"


def check() -> str | None:
    """Try to load pygeodesic now; return (and remember) :func:`missing`'s answer."""
    try:
        importlib.import_module("pygeodesic.geodesic")
    except Exception as ex:  # ImportError, or OSError/ImportError from a binary for another platform
        py = "{}.{}".format(*sys.version_info[:2])
        _state["missing"] = (
            f"Geodesic library missing for this platform ({blender_platform()}, Python {py}): "
            f"Surface Coordinates cannot compute here. Its zips carry pygeodesic for "
            f"{', '.join(SERVED)}; install the zip made for your platform"
        )
        _state["detail"] = f"{type(ex).__name__}: {ex}"
        print(f"Surface Coordinates: {_state['missing']} ({_state['detail']})")
    else:
        _state["missing"] = None
        _state["detail"] = ""
    return _state["missing"]


def missing() -> str | None:
    """None when pygeodesic loads; else one sentence saying it is missing for this platform."""
    if "missing" not in _state:
        check()
    return _state["missing"]


def poll(cls) -> bool:
    """For an operator's ``poll``: False, with the reason as poll message, when it needs geodesics
    (``cls.needs_geodesics``, default True) and the library is missing."""
    why = missing() if getattr(cls, "needs_geodesics", True) else None
    if why:
        cls.poll_message_set(why)
        return False
    return True


def warn_if_missing(op) -> None:
    """An operator that works without geodesics still says that the library is missing."""
    why = missing()
    if why:
        op.report({'WARNING'}, why)


def draw_notice(layout) -> bool:
    """Draw the missing-library notice at the top of a panel; True when it was drawn."""
    why = missing()
    if not why:
        return False
    box = layout.box()
    box.alert = True
    box.label(text=f"Geodesic library missing for this platform ({blender_platform()})", icon='ERROR')
    box.label(text="pygeodesic did not load: Compute and the applications are off.")
    box.label(text="Install the zip made for your platform: " + ", ".join(SERVED))
    return True
