"""A ``gearmon`` command as its own process, started as from a terminal, its output read as it comes
(the tests that send it Ctrl-C: ``test_user_input``, ``test_ctrl_c_process``)."""

from __future__ import annotations

import contextlib
import os
import queue
import signal
import subprocess
import sys
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: The folder holding the gearmon package under test: first on the child's PYTHONPATH.
ROOT = Path(__file__).resolve().parents[1]


def _default_sigint() -> None:  # pragma: no cover - runs in the child, before exec
    """``preexec_fn``: SIGINT at its default in the child, so that Python installs its own handler there,
    as from a terminal (a SIG_IGN inherited from the test process would make Ctrl-C do nothing:
    tests/conftest.py)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _pump(stream: Any, put: Any) -> None:
    for line in stream:
        put(line.rstrip("\n"))
    put(None)


@dataclass(frozen=True)
class Child:
    """The running process, its stdout lines as they come (``None`` once it closes) and its stderr lines."""

    proc: subprocess.Popen[str]
    lines: queue.Queue[str | None]
    err: list[str | None]

    def stderr(self) -> list[str]:
        """The stderr lines so far, empty ones left out."""
        return [line for line in self.err if line]


@contextlib.contextmanager
def gearmon_child(argv: list[str], cwd: Path, timeout: float) -> Iterator[Child]:
    """``python -m gearmon.cli ARGV`` in ``cwd``, stdout and stderr read by threads; on exit a process still
    running is killed and the readers are joined (each within ``timeout`` [s], a limit on a hang)."""
    env = dict(os.environ, PYTHONUNBUFFERED="1", PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(
        [sys.executable, "-m", "gearmon.cli", *argv],
        cwd=cwd, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=_default_sigint,
    )  # fmt: skip
    child = Child(proc, queue.Queue(), [])
    pumps = [
        threading.Thread(target=_pump, args=(proc.stdout, child.lines.put)),
        threading.Thread(target=_pump, args=(proc.stderr, child.err.append)),
    ]
    for t in pumps:
        t.start()
    try:
        yield child
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for t in pumps:
            t.join(timeout)
