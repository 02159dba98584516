"""A throw-away PostgreSQL server for the tests and the fleet benchmark.

:class:`PgServer` runs ``initdb`` into a fresh temporary folder, starts the server with ``pg_ctl``
on loopback (``127.0.0.1``, a free port, and a Unix socket in the same folder) and stops it and
removes the folder at :meth:`PgServer.stop` (also registered with :mod:`atexit`, and done by a
watchdog shell when this process dies without either, e.g. a pytest-xdist worker killed). Nothing
is written outside that folder. PostgreSQL refuses to run as root, so when this process is root the
folder is handed to the ``postgres`` user and every server command runs through
``runuser -u postgres --``. Each process (each pytest-xdist worker) starts its own server.

The binaries are looked up in ``$GEARMON_PG_BIN``, then ``PATH``, then Debian's
``/usr/lib/postgresql/<major>/bin`` (the ``postgresql`` package puts them there, off ``PATH``);
:class:`PgServerError` says what is missing when they are not found.

Authentication: ``trust`` for every role over the socket and loopback, except the role
:data:`PASSWORD_ROLE`, which must give its password (SCRAM) over loopback, so that a wrong password
can be tested.

Used by ``tests/conftest.py`` (fixtures ``pg_server``, ``pg_url``) and ``scripts/bench_fleet.py``.
"""

from __future__ import annotations

import atexit
import contextlib
import glob
import itertools
import os
import pwd
import shlex
import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path

#: the role that must authenticate with a password over loopback (the wrong-password tests)
PASSWORD_ROLE = "gearmon_pw"

#: the server's superuser (``initdb -U``), whoever runs it
SUPERUSER = "postgres"

_HBA = f"""\
# gearmon test server (tests/pgserver.py)
local all all trust
host all {PASSWORD_ROLE} 127.0.0.1/32 scram-sha-256
host all all 127.0.0.1/32 trust
"""


class PgServerError(RuntimeError):
    """The throw-away server cannot be started (binaries missing, initdb or pg_ctl failed)."""


def find_bindir() -> Path:
    """The folder holding ``initdb``, ``pg_ctl`` and ``postgres``.

    Returns
    -------
    Path
        ``$GEARMON_PG_BIN`` if set, else the folder of ``pg_ctl`` on ``PATH`` (symbolic links
        resolved), else the newest ``/usr/lib/postgresql/<major>/bin``.

    Raises
    ------
    PgServerError
        When none holds the three programs.
    """
    candidates: list[Path] = []
    if os.environ.get("GEARMON_PG_BIN"):
        candidates.append(Path(os.environ["GEARMON_PG_BIN"]))
    on_path = shutil.which("pg_ctl")
    if on_path:
        candidates.append(Path(on_path).resolve().parent)
    debian = sorted(
        glob.glob("/usr/lib/postgresql/*/bin"), key=lambda p: int(Path(p).parent.name) if Path(p).parent.name.isdigit() else 0
    )
    candidates.extend(Path(p) for p in reversed(debian))
    for folder in candidates:
        if all((folder / name).is_file() for name in ("initdb", "pg_ctl", "postgres")):
            return folder
    raise PgServerError(
        "PostgreSQL server binaries (initdb, pg_ctl, postgres) not found in $GEARMON_PG_BIN, on PATH or in "
        "/usr/lib/postgresql/*/bin; install Debian's 'postgresql' package (.ci/run does) or set GEARMON_PG_BIN"
    )


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class PgServer:
    """A PostgreSQL server in a temporary folder, on loopback, for one process.

    Parameters
    ----------
    durable
        Keep PostgreSQL's crash-safe defaults (``fsync``, ``full_page_writes``, synchronous commit).
        False (the tests' setting) turns them off: faster, and still transactional for the clients
        (only a crash of the server itself, which the tests never cause, could lose data).
    """

    def __init__(self, *, durable: bool = False) -> None:
        self.durable = durable
        self.bindir = find_bindir()
        self.root: Path | None = None
        self.port = 0
        self._counter = itertools.count(1)
        self._as_postgres = os.geteuid() == 0
        self._watchdog: subprocess.Popen[bytes] | None = None

    # -- paths and commands ---------------------------------------------------------------------------
    @property
    def datadir(self) -> Path:
        assert self.root is not None
        return self.root / "data"

    @property
    def socket_dir(self) -> Path:
        assert self.root is not None
        return self.root

    def _cmd(self, *args: str) -> list[str]:
        cmd = [str(self.bindir / args[0]), *args[1:]]
        return ["runuser", "-u", "postgres", "--", *cmd] if self._as_postgres else cmd

    def _run(self, *args: str, timeout: float = 60) -> None:
        proc = subprocess.run(self._cmd(*args), cwd=self.root, capture_output=True, text=True, timeout=timeout)
        if proc.returncode != 0:
            tail = (proc.stderr or proc.stdout).strip().splitlines()[-5:]
            raise PgServerError(f"{args[0]} failed (exit {proc.returncode}): {' | '.join(tail)}")

    # -- life cycle -----------------------------------------------------------------------------------
    def start(self) -> PgServer:
        """initdb into a new temporary folder and start the server; returns self."""
        self.root = Path(tempfile.mkdtemp(prefix="gearmon-pg-"))
        atexit.register(self.stop)
        if self._as_postgres:
            try:
                pw = pwd.getpwnam("postgres")
            except KeyError:
                raise PgServerError(
                    "running as root needs the 'postgres' user (Debian's postgresql package creates it)"
                ) from None
            os.chown(self.root, pw.pw_uid, pw.pw_gid)
        self._run(
            "initdb",
            "-D",
            str(self.datadir),
            "-U",
            SUPERUSER,
            "-A",
            "trust",
            "-E",
            "UTF8",
            "--locale=C",
            "--no-instructions",
            timeout=120,
        )
        (self.datadir / "pg_hba.conf").write_text(_HBA)
        settings = [
            "listen_addresses = '127.0.0.1'",
            f"unix_socket_directories = '{self.socket_dir}'",
            "max_connections = 60",
            "log_min_messages = warning",
        ]
        if not self.durable:
            settings += ["fsync = off", "full_page_writes = off", "synchronous_commit = off"]
        with (self.datadir / "postgresql.conf").open("a") as f:
            f.write("\n# tests/pgserver.py\n" + "\n".join(settings) + "\n")
        last: PgServerError | None = None
        for _ in range(5):  # a free port can be taken by another process between the probe and the start
            self.port = _free_port()
            try:
                self._run(
                    "pg_ctl",
                    "-D",
                    str(self.datadir),
                    "-l",
                    str(self.root / "server.log"),
                    "-o",
                    f"-p {self.port}",
                    "-w",
                    "-t",
                    "60",
                    "start",
                    timeout=90,
                )
                self._start_watchdog()
                return self
            except PgServerError as exc:
                last = exc
        log = (
            (self.root / "server.log").read_text(errors="replace").strip().splitlines()[-3:]
            if (self.root / "server.log").exists()
            else []
        )
        raise PgServerError(f"{last}; server log: {' | '.join(log)}")

    def _start_watchdog(self) -> None:
        """A shell that stops the server and removes its folder once this process is gone, however it ended
        (atexit does not run after SIGKILL or an unhandled SIGTERM, e.g. a pytest-xdist worker killed)."""
        assert self.root is not None
        stop = [str(self.bindir / "pg_ctl"), "-D", str(self.datadir), "-m", "immediate", "-w", "stop"]
        if self._as_postgres:
            stop = ["runuser", "-u", "postgres", "--", *stop]
        script = (
            f"while kill -0 {os.getpid()} 2>/dev/null; do sleep 1; done; "
            f"{shlex.join(stop)} >/dev/null 2>&1; rm -rf {shlex.quote(str(self.root))}"
        )
        self._watchdog = subprocess.Popen(
            ["sh", "-c", script],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )

    def stop(self) -> None:
        """Stop the server (immediately; the data is thrown away) and remove its folder."""
        if self._watchdog is not None:
            self._watchdog.kill()
            self._watchdog.wait()
            self._watchdog = None
        if self.root is None:
            return
        root, self.root = self.root, None
        if (root / "data" / "postmaster.pid").exists():
            with contextlib.suppress(Exception):
                cmd = [str(self.bindir / "pg_ctl"), "-D", str(root / "data"), "-m", "immediate", "-w", "stop"]
                if self._as_postgres:
                    cmd = ["runuser", "-u", "postgres", "--", *cmd]
                subprocess.run(cmd, cwd=root, capture_output=True, timeout=60)
        shutil.rmtree(root, ignore_errors=True)

    # -- databases ------------------------------------------------------------------------------------
    def url(self, dbname: str = "postgres", *, user: str = SUPERUSER, password: str | None = None) -> str:
        """The ``postgresql://`` URL of one database on this server over loopback TCP."""
        auth = user if password is None else f"{user}:{password}"
        return f"postgresql://{auth}@127.0.0.1:{self.port}/{dbname}"

    def socket_url(self, dbname: str = "postgres") -> str:
        """The same database through the Unix socket (libpq's ``host=`` query parameter form)."""
        return f"postgresql:///{dbname}?host={self.socket_dir}&port={self.port}&user={SUPERUSER}"

    def execute(self, sql: str, dbname: str = "postgres") -> None:
        """Run one statement as the superuser, in autocommit (CREATE DATABASE needs it)."""
        import psycopg

        with psycopg.connect(self.url(dbname), autocommit=True, connect_timeout=10) as conn:
            conn.execute(sql)  # type: ignore[arg-type]  # test helper: trusted literal SQL

    def create_database(self, prefix: str = "t") -> str:
        """Create a fresh, empty database and return its ``postgresql://`` URL."""
        name = f"{prefix}_{os.getpid()}_{next(self._counter)}"
        self.execute(f"CREATE DATABASE {name}")
        return self.url(name)

    def wait_ready(self, timeout_s: float = 30) -> None:
        """Wait until the server accepts connections. [s]"""
        import psycopg

        deadline = time.monotonic() + timeout_s
        while True:
            try:
                with psycopg.connect(self.url(), connect_timeout=5):
                    return
            except psycopg.OperationalError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.1)
