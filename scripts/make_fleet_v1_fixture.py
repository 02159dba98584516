#!/usr/bin/env python
"""Write ``tests/data/fleet-v1.sqlite``: a fleet database at the store's first schema version.

The migration test (``tests/test_store.py``) opens a copy of this file with the current gearmon and
checks that nothing was lost on the way to :data:`gearmon.fleet.store.SCHEMA_VERSION`.

How the file is made
--------------------
1. Four synthetic 737 logs are written in-process (``gearmon.sim.landing.simulate_landing``,
   ``gearmon.sim.synthetic.flight_record``, ``gearmon.telemetry.writer``), with the airframe's
   default accelerometer noise:

   * tail ``N101``: ``day1.tlog`` (2 m/s, left main at health 0.8, boot at
     ``BOOT_TIME_UTC``), ``day2.tlog`` (the same touchdown with other IMU noise, booted a day
     later) and ``day3-hard.tlog`` (3.5 m/s, a hard landing, booted two days later), ingested in
     the order day3, day1, day2 so that the stored ids are not in landing order;
   * tail ``N202``: ``no-utc.csv``, a gearmon CSV table of a noise-free 2 m/s touchdown. The CSV
     reader takes no UTC from the table, so its landing has ``touchdown_utc`` NULL: the case where
     version 2 orders a landing by the log's ingest time. (Noise-free because with the default
     noise the CSV path currently reads the nose's health near 0.2 where the tlog of the same
     record gives 1.0.)

2. They are ingested with the current code (``analyze_log`` and ``Store.ingest``) into a temporary
   database, each log's ``path`` recorded as its bare file name.
3. A new file gets only ``MIGRATIONS[0]`` (version 1's tables) and ``PRAGMA user_version = 1``; the
   rows of the four version-1 tables (``airframes``, ``logs``, ``landings``, ``assessments``) are
   copied over column by column, ids included, for the columns version 1 has. Nothing of version 2
   (``order_utc``, ``tracks``, ``inspections``) is in the file. The file is in rollback-journal mode
   (no ``-wal`` beside it) and vacuumed.

Run from the repository root: ``python scripts/make_fleet_v1_fixture.py [OUT]`` (default
``tests/data/fleet-v1.sqlite``). The JSBSim runs are deterministic; ``ingested_utc`` and
``created_utc`` are the time the script ran.
"""

from __future__ import annotations

import dataclasses
import sqlite3
import sys
import tempfile
from pathlib import Path

from gearmon.fleet.store import MIGRATIONS, file_digest, open_store
from gearmon.pipeline.analyze import analyze_log
from gearmon.sim.airframe import load_airframe
from gearmon.sim.landing import simulate_landing
from gearmon.sim.synthetic import BOOT_TIME_UTC, flight_record
from gearmon.telemetry.writer import write_csv, write_tlog

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "tests" / "data" / "fleet-v1.sqlite"
#: The tables of schema version 1 (``gearmon.fleet.store._migration_1``), parents first.
V1_TABLES = ("airframes", "logs", "landings", "assessments")
DAY = 86400.0  # [s]


def write_logs(folder: Path) -> list[tuple[str, Path]]:
    """The four logs as (tail, path), in ingest order."""
    frame = load_airframe("737")
    soft = simulate_landing(frame, sink_rate=2.0, health={"left_main": 0.8}, noise=frame.noise_rms, seed=11)
    hard = simulate_landing(frame, sink_rate=3.5, noise=frame.noise_rms, seed=12)
    day1 = write_tlog(folder / "day1.tlog", flight_record(soft)).path
    later = dataclasses.replace(flight_record(dataclasses.replace(soft, seed=13)), boot_time_utc=BOOT_TIME_UTC + DAY)
    day2 = write_tlog(folder / "day2.tlog", later).path
    day3 = write_tlog(
        folder / "day3-hard.tlog", dataclasses.replace(flight_record(hard), boot_time_utc=BOOT_TIME_UTC + 2 * DAY)
    ).path
    quiet = simulate_landing(frame, sink_rate=2.0, health={"left_main": 0.8}, seed=14)
    csv = write_csv(folder / "no-utc.csv", flight_record(quiet))
    return [("N101", Path(day3)), ("N101", Path(day1)), ("N101", Path(day2)), ("N202", Path(csv))]


def ingest_current(logs: list[tuple[str, Path]], db_path: Path) -> None:
    """Ingest the logs with the current gearmon (``path`` recorded as the file name)."""
    frame = load_airframe("737")
    with open_store(db_path) as store:
        for tail, path in logs:
            digest, size = file_digest(path)
            analysis = analyze_log(path, frame)
            store.ingest(analysis, tail=tail, aircraft="737", digest=digest, size=size, source=path.name)


def write_v1(current: Path, out: Path) -> None:
    """A version-1 database at ``out`` holding the version-1 columns of ``current``."""
    out.parent.mkdir(parents=True, exist_ok=True)
    out.unlink(missing_ok=True)
    db = sqlite3.connect(out, isolation_level=None)
    try:
        db.execute("PRAGMA foreign_keys = ON")
        db.execute("BEGIN IMMEDIATE")
        MIGRATIONS[0](db)
        db.execute("PRAGMA user_version = 1")
        db.execute("ATTACH DATABASE ? AS current", (str(current),))
        for table in V1_TABLES:
            columns = ", ".join(row[1] for row in db.execute(f"PRAGMA main.table_info({table})"))
            db.execute(f"INSERT INTO main.{table} ({columns}) SELECT {columns} FROM current.{table} ORDER BY id")
        db.execute("COMMIT")
        db.execute("DETACH DATABASE current")
        db.execute("VACUUM")
        problems = db.execute("PRAGMA foreign_key_check").fetchall()
        if db.execute("PRAGMA integrity_check").fetchone()[0] != "ok" or problems:
            raise SystemExit(f"{out}: the fixture is inconsistent ({problems})")
    finally:
        db.close()


def main(argv: list[str]) -> int:
    out = Path(argv[1]) if len(argv) > 1 else DEFAULT_OUT
    with tempfile.TemporaryDirectory(prefix="gearmon-fleet-v1-") as tmp:
        folder = Path(tmp)
        current = folder / "current.db"
        ingest_current(write_logs(folder), current)
        write_v1(current, out)
    db = sqlite3.connect(out)
    counts = {t: db.execute(f"SELECT COUNT(*) FROM {t}").fetchone()[0] for t in V1_TABLES}
    db.close()
    print(f"{out}: schema version 1, {out.stat().st_size} bytes, rows {counts}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
