"""Finding the headless Chromium the browser tests drive (``.ci/run`` installs Debian's)."""

from __future__ import annotations

import os
import shutil

import pytest


def chromium() -> str:
    """The path of ``chromium``; the test is skipped when it is missing, except in CI
    (``CI=true``), where it fails: CI must install it."""
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        if os.environ.get("CI") == "true":
            pytest.fail("chromium is not installed; CI must install it (.ci/run)")
        pytest.skip("chromium is not installed (apt-get install chromium)")
    return path
