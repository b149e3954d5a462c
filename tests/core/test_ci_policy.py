"""With CI set a skipped test fails (missing data must not turn CI green); locally it skips and the
run prints why. Checked on a throw-away test file in a subprocess with the policy plugin."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("where", ["test", "module"])
@pytest.mark.parametrize("ci", [None, "true"])
def test_a_skip_fails_under_ci_and_prints_its_reason_locally(tmp_path, ci, where):
    body = (
        "import pytest\n\ndef test_needs_data():\n    pytest.skip('shared mesh spot.obj not found')\n"
        if where == "test"
        else "import pytest\npytest.skip('shared mesh spot.obj not found', allow_module_level=True)\n\n"
        "def test_needs_data():\n    pass\n"
    )
    (tmp_path / "test_needs_data.py").write_text(body)
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    if ci:
        env["CI"] = ci
    env["PYTHONPATH"] = str(TESTS) + os.pathsep + env.get("PYTHONPATH", "")
    r = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "ci_policy", "-p", "no:cacheprovider", str(tmp_path)],
        capture_output=True,
        text=True,
        env=env,
        cwd=str(tmp_path),
    )
    out = r.stdout + r.stderr
    assert "shared mesh spot.obj not found" in out, out
    if ci:
        # a failed test (exit 1), or a module that errors at collection (exit 2): never green
        assert r.returncode == (1 if where == "test" else 2) and "skipped with CI set" in out, out
        assert ("1 failed" if where == "test" else "1 error") in out, out
    else:
        # skipped, reason printed (a run whose only module is skipped ran no test: exit 5)
        assert r.returncode == (0 if where == "test" else 5) and "1 skipped" in out and "SKIPPED" in out, out
