"""Shared fixtures: the paper's published values and the project's shared folder."""

from __future__ import annotations

import atexit
import shutil
import tempfile
from pathlib import Path
from typing import Any

import pytest
from hypothesis import settings
from hypothesis.configuration import set_hypothesis_home_dir

# tests write nothing outside temporary directories: no example database, and hypothesis's own
# cache in a temporary home removed at exit
_HYPOTHESIS_HOME = tempfile.mkdtemp(prefix="gearmon-hypothesis-")
atexit.register(shutil.rmtree, _HYPOTHESIS_HOME, ignore_errors=True)
set_hypothesis_home_dir(_HYPOTHESIS_HOME)
settings.register_profile("gearmon", database=None, deadline=None)
settings.load_profile("gearmon")

#: ``shared/`` sits beside the clone (``../shared``), for the session and for CI alike.
SHARED = Path(__file__).resolve().parents[1].parent / "shared"


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    """The project's shared folder; tests that need it skip with the reason when it is absent."""
    if not SHARED.is_dir():
        pytest.skip(f"shared folder not found at {SHARED}")
    return SHARED


@pytest.fixture(autouse=True, scope="session")
def _calibration_cache_in_tmp(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Calibrations cached by the code under test go to a temporary folder, never ~/.cache; a fleet
    database opened without ``--db`` goes to a temporary file, never ~/.local/share."""
    import os

    os.environ["GEARMON_CACHE"] = str(tmp_path_factory.mktemp("gearmon-cache"))
    os.environ["GEARMON_DB"] = str(tmp_path_factory.mktemp("gearmon-db") / "fleet.db")


@pytest.fixture(scope="session")
def degradation() -> list[dict[str, Any]]:
    """Issue 5's degradation scenario, 200 simulated landings of the 737 (``tests/scenario.py``)."""
    from scenario import run_scenario

    return run_scenario()
