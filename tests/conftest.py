"""Shared fixtures: the paper's published values and the project's shared folder."""

from __future__ import annotations

from pathlib import Path

import pytest

#: ``shared/`` sits beside the clone (``../shared``), for the session and for CI alike.
SHARED = Path(__file__).resolve().parents[1].parent / "shared"


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    """The project's shared folder; tests that need it skip with the reason when it is absent."""
    if not SHARED.is_dir():
        pytest.skip(f"shared folder not found at {SHARED}")
    return SHARED
