"""Issue 27, acceptance 2: CI fails when a test skips.

``.ci/run`` runs the suite with ``GEARMON_FAIL_ON_SKIP=1``; ``tests/conftest.py`` then turns every
skip into a failure. Checked on a throw-away test file that skips (``skipif``, ``importorskip``,
``pytest.skip``) beside one that passes, run by pytest in a subprocess with this suite's hook: with
the variable, the three skips fail (a ``skipif`` at setup, which pytest counts as an error) and the
other passes (exit 1); without, 3 skipped and 1 passed (exit 0).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

SKIPPING = """
import pytest

@pytest.mark.skipif(True, reason="marked")
def test_marked():
    pass

def test_imported():
    pytest.importorskip("no_such_module_gearmon")

def test_called():
    pytest.skip("called")

def test_passes():
    assert 1 + 1 == 2
"""

HOOK = f"""
import importlib.util

_spec = importlib.util.spec_from_file_location("gearmon_tests_conftest", {str(ROOT / "tests" / "conftest.py")!r})
_suite = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_suite)
pytest_runtest_makereport = _suite.pytest_runtest_makereport
"""


@pytest.mark.parametrize(
    ("fail_on_skip", "code", "summary"), [("1", 1, "2 failed, 1 passed, 1 error"), ("", 0, "1 passed, 3 skipped")]
)
def test_a_skip_fails_under_ci(tmp_path: Path, fail_on_skip: str, code: int, summary: str) -> None:
    (tmp_path / "conftest.py").write_text(HOOK, encoding="utf-8")
    (tmp_path / "test_skipping.py").write_text(SKIPPING, encoding="utf-8")
    env = dict(os.environ, GEARMON_FAIL_ON_SKIP=fail_on_skip, PYTHONPATH=str(ROOT / "tests"))
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider", "-p", "no:xdist", str(tmp_path)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == code, proc.stdout + proc.stderr
    assert summary in proc.stdout.splitlines()[-1], proc.stdout
    if fail_on_skip:
        assert proc.stdout.count("does not allow") >= 3, proc.stdout


def test_ci_runs_the_suite_failing_on_skips() -> None:
    """``.ci/run``'s test command sets the variable the hook reads."""
    lines = [line.strip() for line in (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()]
    assert "GEARMON_FAIL_ON_SKIP=1 make test" in lines
