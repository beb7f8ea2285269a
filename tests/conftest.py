"""Test-wide settings: slow runs, the toolchain policy and Hypothesis.

``@pytest.mark.slow`` tests run only with ``CIRCUITC_SLOW=1`` (CI sets it). Tests that need an
external tool use :func:`tests.toolchain.require_tool` (or ``require_module``, ``require_enki``),
which skip where it is missing. With ``CIRCUITC_REQUIRE_TOOLS=1`` (CI sets it) every skip but the
slow marker's is a failure, however it was asked for (``pytest.skip``, ``importorskip``, a mark),
so nothing can pass in CI by not running. In CI (``CI=true``) Hypothesis draws the same examples
every run, so a run's outcome depends on the commit alone.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

settings.register_profile("default", deadline=None)
settings.register_profile("ci", deadline=None, derandomize=True)
settings.load_profile("ci" if os.environ.get("CI") == "true" else "default")

SLOW_REASON = "slow: set CIRCUITC_SLOW=1 to run"


def pytest_collection_modifyitems(config, items):
    if os.environ.get("CIRCUITC_SLOW") == "1":
        return
    skip = pytest.mark.skip(reason=SLOW_REASON)
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Under ``CIRCUITC_REQUIRE_TOOLS=1``, report a skip (other than the slow marker's) as a failure."""
    outcome = yield
    report = outcome.get_result()
    if os.environ.get("CIRCUITC_REQUIRE_TOOLS") != "1" or not report.skipped or hasattr(report, "wasxfail"):
        return
    reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
    if SLOW_REASON in reason:
        return
    report.outcome = "failed"
    report.longrepr = f"skipped under CIRCUITC_REQUIRE_TOOLS=1, which allows no skips: {reason}"
