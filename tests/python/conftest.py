"""What every Python test needs before it starts: the packaged archives (`packaged.py` names them), checked once
for the session so that a missing bundle is one line, not a failure per test; and the sweep's modules, which
`test_sweep.py` imports, on the path."""

import os
import sys

import pytest

from packaged import ARCHIVES, ROOT

sys.path.insert(0, str(ROOT / "sweep"))


def pytest_sessionstart(session):
    missing = [a for a in ARCHIVES if not os.path.exists(a)]
    if missing:
        pytest.exit(f"{', '.join(missing)} missing: run `cargo xtask bundle` first (or `cargo xtask test`)", returncode=2)
