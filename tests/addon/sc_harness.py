"""Run test bodies inside one long-lived headless Blender (bpy) process with the extension installed.

``bpy`` can be imported once per process and must see ``BLENDER_USER_RESOURCES`` before that, so the
pytest process never imports it: a worker subprocess does (``blender_worker.py``), installs the built
zip into a sandboxed user folder through ``bpy.ops.extensions.package_install_files`` and enables it.
Test functions decorated with :func:`in_blender` are then executed in the worker; their assertion
failures and tracebacks come back to pytest. A worker crash fails the test that caused it.
"""

from __future__ import annotations

import inspect
import os
import pickle
import struct
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
IN_WORKER = os.environ.get("SURFACE_COORDS_TEST_WORKER") == "1"
# longest a worker may take to start or to run one test body
TIMEOUT_S = float(os.environ.get("SURFACE_COORDS_TEST_TIMEOUT", "900"))


def shared_meshes_dir() -> Path:
    for cand in (REPO.parent / "shared" / "meshes", Path("/work/shared/meshes")):
        if cand.is_dir():
            return cand
    return REPO.parent / "shared" / "meshes"


def zip_variant(src: Path, dst: Path, manifest=None, drop=None) -> Path:
    """A copy of the extension zip ``src`` at ``dst`` with its manifest text passed through
    ``manifest(text) -> text`` and the members for which ``drop(name)`` is true left out (what
    another build, platform or Blender would get; the pytest side only, no bpy)."""
    import zipfile

    with zipfile.ZipFile(src) as zi, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zo:
        for info in zi.infolist():
            if drop is not None and drop(info.filename):
                continue
            data = zi.read(info.filename)
            if manifest is not None and info.filename == "blender_manifest.toml":
                data = manifest(data.decode("utf-8")).encode("utf-8")
            zo.writestr(info, data)
    return dst


def send(fh, obj):
    data = pickle.dumps(obj)
    fh.write(struct.pack("<Q", len(data)) + data)
    fh.flush()


def recv(fh):
    head = fh.read(8)
    if len(head) < 8:
        raise EOFError("worker closed the pipe")
    (n,) = struct.unpack("<Q", head)
    return pickle.loads(fh.read(n))


class BlenderWorker:
    def __init__(self, zip_path: Path, user_dir: Path, log_path: Path):
        self.zip_path, self.user_dir, self.log_path = zip_path, user_dir, log_path
        self.proc = None
        self.ready_info = None

    def start(self):
        env = dict(os.environ)
        env["SURFACE_COORDS_TEST_WORKER"] = "1"
        env["BLENDER_USER_RESOURCES"] = str(self.user_dir)
        self.log = open(self.log_path, "ab")
        self.proc = subprocess.Popen(
            [sys.executable, str(HERE / "blender_worker.py"), str(self.zip_path)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self.log,
            env=env,
            cwd=str(REPO),
        )
        kind, payload = self._recv()
        if kind != "ready":
            raise RuntimeError(f"Blender worker failed to start:\n{payload}\n{self.log_tail()}")
        self.ready_info = payload

    def log_tail(self, n=4000):
        try:
            return self.log_path.read_bytes()[-n:].decode("utf-8", "replace")
        except OSError:
            return ""

    def _recv(self):
        import select

        # a hung Blender fails its test instead of stalling CI (requests and answers alternate, so
        # nothing is left in the reader's buffer while we wait)
        ready, _, _ = select.select([self.proc.stdout], [], [], TIMEOUT_S)
        if not ready:
            self.proc.kill()
            self.proc.wait()
            self.proc = None
            return "crash", (
                f"Blender worker gave no answer in {TIMEOUT_S:.0f} s (SURFACE_COORDS_TEST_TIMEOUT): "
                f"killed\n--- worker log ---\n{self.log_tail()}"
            )
        try:
            return recv(self.proc.stdout)
        except (EOFError, pickle.UnpicklingError) as ex:
            code = self.proc.wait()
            self.proc = None
            return (
                "crash",
                f"Blender worker died (exit code {code}): {ex}\n--- worker log ---\n{self.log_tail()}",
            )

    def call(self, path: str, name: str, kwargs: dict):
        if self.proc is None:
            self.start()
        send(self.proc.stdin, ("call", path, name, kwargs))
        kind, payload = self._recv()
        if kind == "ok":
            return payload
        import pytest

        if kind == "skip":
            pytest.skip(payload)
        pytest.fail(payload, pytrace=False)

    def stop(self):
        if self.proc is not None:
            try:
                send(self.proc.stdin, ("quit",))
                self.proc.wait(timeout=30)
            except Exception:
                self.proc.kill()
            self.proc = None


def in_blender(fn):
    """Run this test's body inside the Blender worker (the pytest process only forwards the call)."""
    if IN_WORKER:
        return fn
    path = inspect.getsourcefile(fn)
    params = list(inspect.signature(fn).parameters.values())

    def wrapper(blender, **kwargs):
        blender.call(path, fn.__name__, kwargs)

    wrapper.__name__ = fn.__name__
    wrapper.__qualname__ = fn.__qualname__
    wrapper.__doc__ = fn.__doc__
    wrapper.__module__ = fn.__module__
    wrapper.__signature__ = inspect.Signature(
        [inspect.Parameter("blender", inspect.Parameter.POSITIONAL_OR_KEYWORD)] + params
    )
    if hasattr(fn, "pytestmark"):
        wrapper.pytestmark = list(fn.pytestmark)
    return wrapper
