"""The Makefile's interpreters: each is looked for on the PATH, then under pyenv, a pyenv shim for a
version that is not installed does not count, and a missing one is named with what to install."""

import os
import shutil
import subprocess

import pytest
from sc_harness import REPO


def _real_pythons():
    """The interpreters the Makefile picks on this machine (base executables, not venvs)."""
    r = subprocess.run(["make", "-s", "pythons"], cwd=str(REPO), capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    found = dict(line.split(": ", 1) for line in r.stdout.splitlines())
    return {v: found[f"python{v}"].split(" (")[0] for v in ("3.13", "3.11")}


@pytest.fixture
def sandbox(tmp_path):
    """A copy of the Makefile and requirements, a PATH holding only make and sh, an empty pyenv root."""
    work = tmp_path / "repo"
    work.mkdir()
    for f in [REPO / "Makefile"] + sorted(REPO.glob("requirements*.txt")):
        shutil.copy2(f, work / f.name)
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for tool in ("make", "sh"):
        os.symlink(shutil.which(tool), bin_dir / tool)
    pyenv = tmp_path / "pyenv"
    (pyenv / "versions").mkdir(parents=True)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV", "MAKE"))}
    env.update(PATH=str(bin_dir), PYENV_ROOT=str(pyenv), HOME=str(tmp_path))

    def make(*args):
        r = subprocess.run(
            [str(bin_dir / "make"), "-s", *args],
            cwd=str(work),
            env=env,
            capture_output=True,
            text=True,
            timeout=120,
        )
        return r.returncode, r.stdout + r.stderr

    return work, bin_dir, pyenv, make


def test_missing_python_is_named_with_what_to_install(sandbox):
    work, _, _, make = sandbox
    code, out = make("pythons")
    assert code == 0 and "python3.13: not found" in out and "python3.11: not found" in out, out
    code, out = make("venv")
    assert code != 0, out
    assert "error: Python 3.13 not found; bpy 5.3.1 is a CPython 3.13 build" in out, out
    assert "pyenv install 3.13.0" in out and "apt-get install python3.13 python3.13-venv" in out, out
    assert "make PYTHON313=/path/to/python3.13" in out, out
    code, out = make(".venv-4.5/.installed")
    assert code != 0 and "error: Python 3.11 not found; bpy 4.5.17 is a CPython 3.11 build" in out, out
    assert "pyenv install 3.11.7" in out, out
    assert not (work / ".venv").exists() and not (work / ".venv-4.5").exists()


def test_python_is_found_on_the_path_then_under_pyenv(sandbox):
    _, bin_dir, pyenv, make = sandbox
    real = _real_pythons()
    for v, exe in real.items():
        if exe == "not found":
            pytest.fail(f"this machine has no Python {v} for `make test`") if os.environ.get(
                "CI"
            ) else pytest.skip(f"no Python {v} here")
    # under pyenv only (its 3.13.0 and some 3.11.x)
    for v, ver in (("3.13", "3.13.0"), ("3.11", "3.11.7")):
        d = pyenv / "versions" / ver / "bin"
        d.mkdir(parents=True)
        os.symlink(real[v], d / f"python{v}")
    # a pyenv shim on the PATH for a version pyenv does not have: it fails, so it does not count
    shim = bin_dir / "python3.11"
    shim.write_text("#!/bin/sh\necho \"pyenv: python3.11: command not found\" >&2\nexit 127\n")
    shim.chmod(0o755)
    code, out = make("pythons")
    assert code == 0, out
    assert f"python3.13: {pyenv}/versions/3.13.0/bin/python3.13 " in out, out
    assert f"python3.11: {pyenv}/versions/3.11.7/bin/python3.11 " in out, out
    # a working one on the PATH comes first
    os.symlink(real["3.13"], bin_dir / "python3.13")
    code, out = make("pythons")
    assert f"python3.13: {bin_dir}/python3.13 " in out, out
