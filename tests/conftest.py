"""Shared by tests/core and tests/addon: the CI skip policy (:mod:`ci_policy`)."""

from ci_policy import pytest_configure, pytest_make_collect_report, pytest_runtest_makereport  # noqa: F401  (hooks)
