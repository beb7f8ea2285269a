"""The LDraw parts library for tests: the shared subset, or skip (fail in CI) when it is missing."""

from __future__ import annotations

import os

import pytest

from circuitc.lego.library import default_library


def ldraw_library() -> str:
    """Return the LDraw library folder tests read, or skip (fail with CIRCUITC_REQUIRE_TOOLS=1)."""
    lib = default_library()
    if lib is not None and (lib / "parts").is_dir():
        return str(lib.resolve())
    if os.environ.get("CIRCUITC_REQUIRE_TOOLS") == "1":
        pytest.fail("no LDraw library (shared/data/ldraw or LDRAWDIR) (CIRCUITC_REQUIRE_TOOLS=1)")
    pytest.skip("no LDraw library")
