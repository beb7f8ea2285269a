"""External tools for tests: skip when missing, fail instead in CI.

Tests that need an external tool (a cross compiler, ABC, Yosys, Chromium) call
:func:`require_tool`. It skips when the tool is missing, except with
``CIRCUITC_REQUIRE_TOOLS=1`` (set by ``.ci/run``), where a missing tool fails the test, so a
missing toolchain can never pass silently.
"""

from __future__ import annotations

import importlib
import os
import shutil
import subprocess

import pytest


def require_tool(name: str) -> str:
    """Return the path of the executable *name*, or skip (fail in CI) when it is missing."""
    path = shutil.which(name)
    if path:
        return path
    message = f"{name} is not installed"
    if os.environ.get("CIRCUITC_REQUIRE_TOOLS") == "1":
        pytest.fail(f"{message} (CIRCUITC_REQUIRE_TOOLS=1)")
    pytest.skip(message)


def require_module(name: str):
    """Return the imported module *name*, or skip (fail in CI) when it cannot be imported: one
    that comes with the system, not with pip (``tkinter``: Debian's ``python3-tk``)."""
    try:
        return importlib.import_module(name)
    except ImportError:
        message = f"the Python module {name} is not installed"
    if os.environ.get("CIRCUITC_REQUIRE_TOOLS") == "1":
        pytest.fail(f"{message} (CIRCUITC_REQUIRE_TOOLS=1)")
    pytest.skip(message)


def require_enki() -> None:
    """Skip (fail in CI) when g++ or libenki-dev, which the Enki stage builds against, is missing."""
    from circuitc.transfer import enki

    if enki.enki_available():
        return
    message = f"{enki.ENKI_PACKAGE} or g++ is not installed"
    if os.environ.get("CIRCUITC_REQUIRE_TOOLS") == "1":
        pytest.fail(f"{message} (CIRCUITC_REQUIRE_TOOLS=1)")
    pytest.skip(message)


#: headless Chromium as root on a machine without network: no sandbox, no background traffic
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def chromium(tmp_path, *args) -> subprocess.CompletedProcess:
    """Run headless Chromium with a fresh profile under *tmp_path*; return the finished process."""
    exe = require_tool("chromium")
    profile = tmp_path / "chromium-profile"
    profile.mkdir(exist_ok=True)
    return subprocess.run([exe, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", *args], capture_output=True,
                          text=True, timeout=120)
