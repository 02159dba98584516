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


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """``make test`` runs on two processes (``pytest -n 2 --dist loadgroup``): each test file's tests
    stay on one process, so that its module fixtures (the sweeps) are computed once, and the tests
    of the 200-landing degradation scenario share one process, which computes it once."""
    for item in items:
        uses = "degradation" in getattr(item, "fixturenames", ())
        item.add_marker(pytest.mark.xdist_group("degradation" if uses else item.nodeid.split("::")[0]))


#: Set (to 1) by ``.ci/run``: a skipped test is a failed one there (a skip hides a missing feature or tool).
FAIL_ON_SKIP = "GEARMON_FAIL_ON_SKIP"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]) -> Any:
    """With ``$GEARMON_FAIL_ON_SKIP=1``, a skip (``skipif``, ``importorskip``, ``pytest.skip``) fails the test, saying why."""
    import os

    outcome = yield
    report = outcome.get_result()
    if os.environ.get(FAIL_ON_SKIP) == "1" and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = f"skipped, which ${FAIL_ON_SKIP}=1 (.ci/run) does not allow: {reason}"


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


@pytest.fixture(scope="session")
def pg_server() -> Any:
    """A throw-away PostgreSQL server for this test process (``tests/pgserver.py``): initdb into a
    temporary folder, loopback and a Unix socket, stopped and removed at the end of the session.
    Each pytest-xdist worker gets its own. Missing PostgreSQL binaries or psycopg FAIL the test (CI
    installs both; a skip would hide a missing feature)."""
    from pgserver import PgServer, PgServerError

    try:
        import psycopg  # noqa: F401
    except ImportError:
        pytest.fail("psycopg is not installed: pip install 'gearmon[scale]' (the test extra includes it)")
    try:
        server = PgServer().start()
    except PgServerError as exc:
        pytest.fail(f"cannot start the throw-away PostgreSQL server: {exc}")
    yield server
    server.stop()


@pytest.fixture
def pg_url(pg_server: Any) -> str:
    """A fresh, empty database on the session's PostgreSQL server: its ``postgresql://`` URL."""
    return str(pg_server.create_database())


def _os_sigint_ignored() -> bool:
    """Whether the process ignores SIGINT at the OS level (``sigaction``), whatever Python's handler
    table says: a C library can set SIG_IGN without Python knowing, and every process started after
    that inherits it. Linux' ``struct sigaction`` begins with the handler. [-]"""
    import ctypes
    import signal

    libc = ctypes.CDLL(None, use_errno=True)
    buf = ctypes.create_string_buffer(256)
    if libc.sigaction(int(signal.SIGINT), None, buf) != 0:
        return False
    return ctypes.c_void_p.from_buffer(buf).value == int(signal.SIG_IGN)


def _os_sigint_like_python() -> None:
    """Where the OS ignores SIGINT but Python's handler table does not say so (a C library set
    SIG_IGN behind Python's back), Python's handler is installed again, with the OS too."""
    import signal

    handler = signal.getsignal(signal.SIGINT)
    if handler not in (None, signal.SIG_IGN) and _os_sigint_ignored():
        signal.signal(signal.SIGINT, handler)


def _sigint_ignored_now() -> bool:
    """Whether SIGINT is ignored in this process, by Python's handler table or at the OS level. [-]"""
    import signal

    return signal.getsignal(signal.SIGINT) is signal.SIG_IGN or _os_sigint_ignored()


#: Whether this process started with SIGINT ignored: inherited, not set by a test. A shell without job
#: control starts its background jobs so (POSIX, 2.11 "Signals and Error Handling": ``cmd &`` from a
#: script or ``nohup ... &``), and Python keeps an inherited SIG_IGN: a suite started that way ran
#: every test, and every child they start, with Ctrl-C ignored. [-]
_SIGINT_IGNORED_AT_START = _sigint_ignored_now()
_said_inherited: list[bool] = []


@pytest.fixture(autouse=True)
def _sigint_handler_restored(request: pytest.FixtureRequest) -> Any:
    """Each test starts and leaves the process's SIGINT handling as Python's handler table says, and
    leaves the table as it found it. A SIGINT left ignored is inherited by every process the later
    tests start, whose Ctrl-C then does nothing (the tests that send Ctrl-C set their own premise).
    Warned once when the process started with SIGINT ignored, and before a test when an earlier test
    left it ignored though the process did not start so (checked before each test too: a module
    fixture's teardown runs after this fixture's)."""
    import signal
    import warnings

    handler = signal.getsignal(signal.SIGINT)
    if _SIGINT_IGNORED_AT_START:
        if not _said_inherited:
            _said_inherited.append(True)
            warnings.warn(
                "SIGINT was ignored when this test process started (inherited: a background job of a shell "
                "without job control); the Ctrl-C tests set their own premise",
                stacklevel=1,
            )
    elif _sigint_ignored_now():
        warnings.warn(f"SIGINT found ignored before {request.node.nodeid} (Python's table: {handler!r})", stacklevel=1)
    _os_sigint_like_python()
    before = signal.getsignal(signal.SIGINT)
    yield
    if signal.getsignal(signal.SIGINT) is not before:
        signal.signal(signal.SIGINT, before)
    _os_sigint_like_python()
