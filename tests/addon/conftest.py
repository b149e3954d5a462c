"""Fixtures for the Blender-extension tests: build the zip once, run one sandboxed Blender worker."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import sc_harness  # noqa: E402

REPO = sc_harness.REPO
HOST_PLATFORM = "linux-x64"


@pytest.fixture(scope="session")
def extension_zip(tmp_path_factory):
    """The host-platform zip built by scripts/build_extension.py (Blender's builder + validate)."""
    out = tmp_path_factory.mktemp("dist")
    r = subprocess.run(
        [
            sys.executable,
            str(REPO / "scripts" / "build_extension.py"),
            "--platform",
            HOST_PLATFORM,
            "--output-dir",
            str(out),
        ],
        capture_output=True,
        text=True,
        cwd=str(REPO),
    )
    if r.returncode == 3:
        text = r.stdout + r.stderr
        offline = any(
            s in text
            for s in (
                "Could not fetch URL",
                "NewConnectionError",
                "Name or service not known",
                "Temporary failure in name resolution",
                "Network is unreachable",
                "ConnectTimeout",
                "Max retries exceeded",
            )
        )
        if offline and not os.environ.get("CI"):  # under CI a missing wheel fails, it never skips
            pytest.skip("pip cannot reach the package index to fetch the pygeodesic wheel:\n" + text[-1500:])
    assert r.returncode == 0, f"build_extension.py failed ({r.returncode}):\n{r.stdout}\n{r.stderr}"
    zips = sorted(out.glob("surface_coords-*-linux_x64.zip"))
    assert len(zips) == 1, f"expected one linux-x64 zip in {out}, found {zips}"
    return zips[0]


@pytest.fixture(scope="session")
def blender_worker(extension_zip, tmp_path_factory):
    user_dir = tmp_path_factory.mktemp("blender_user")
    w = sc_harness.BlenderWorker(extension_zip, user_dir, tmp_path_factory.mktemp("logs") / "worker.log")
    w.start()
    yield w
    w.stop()


@pytest.fixture
def blender(blender_worker):
    return blender_worker


@pytest.fixture(scope="session")
def zip_without_wheel(extension_zip, tmp_path_factory):
    """The linux-x64 zip with its pygeodesic wheels left out: what Blender runs on a platform whose
    wheel is missing (the environments have no pygeodesic of their own either)."""

    def no_wheels(text):
        return re.sub(r"(?ms)^wheels\s*=\s*\[.*?\]\n?", "", text)

    return sc_harness.zip_variant(
        extension_zip,
        tmp_path_factory.mktemp("nowheel") / extension_zip.name,
        manifest=no_wheels,
        drop=lambda n: n.startswith("wheels/"),
    )


@pytest.fixture(scope="session")
def blender_without_wheel(zip_without_wheel, tmp_path_factory):
    """A second sandboxed Blender worker with the wheel-less zip installed."""
    w = sc_harness.BlenderWorker(
        zip_without_wheel,
        tmp_path_factory.mktemp("blender_user_nowheel"),
        tmp_path_factory.mktemp("logs") / "worker_nowheel.log",
    )
    w.start()
    yield w
    w.stop()
