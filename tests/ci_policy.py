"""Skips under CI (a pytest plugin, loaded by tests/conftest.py for both suites).

With the environment variable ``CI`` set (as .ci/run's caller does), a skipped test *fails*: missing
shared meshes, a pygeodesic wheel that cannot be fetched, a Blender worker that skips — CI must not
be green with tests that did not run. Locally a skip stays a skip, and its reason is printed in
the run's summary (``-rs`` is switched on).
"""

from __future__ import annotations

import os

import pytest


def ci_is_set() -> bool:
    """True when the ``CI`` variable says we run in CI (any value but empty, 0, false, no)."""
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


def pytest_configure(config):
    chars = config.option.reportchars or ""
    if not any(c in chars for c in "saA"):
        config.option.reportchars = chars + "s"


def _fail_instead(rep) -> None:
    reason = rep.longrepr[2] if isinstance(rep.longrepr, tuple) else str(rep.longrepr)
    rep.outcome = "failed"
    rep.longrepr = (
        f"skipped with CI set, so this fails (CI must run every test; provide what is missing): {reason}"
    )


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    rep = outcome.get_result()
    if rep.skipped and not hasattr(rep, "wasxfail") and ci_is_set():
        _fail_instead(rep)


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    """A whole module skipped at import (``pytest.skip(..., allow_module_level=True)``,
    ``importorskip``) fails too."""
    outcome = yield
    rep = outcome.get_result()
    if rep.skipped and ci_is_set():
        _fail_instead(rep)
