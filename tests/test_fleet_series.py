"""Issue 13 through the command line: a dated wear series, its order, track and report; maintenance
actions; and nothing overwritten.

The series is issue 13's: ``gearmon simulate --series 8 --wear left_main=1.0:0.5 --utc ...`` (one
JSBSim run, the oleo models at each landing's health, the airframe's default noise), ingested in a
shuffled order. Every check compares with a source of its own: the boot times given to
``--utc``/``--interval`` (the landing order), the simulated truth (health linear from 1.0 to 0.5,
written out here: ``1 - 0.5 k / 7``), SHA-256 digests computed here of every file that must not
change, and plain ``sqlite3`` reads.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
import re
import sqlite3
from pathlib import Path
from typing import Any

import pytest

from gearmon.cli import main
from gearmon.core.errors import OutputError
from gearmon.core.outputs import atomic_write
from gearmon.core.rules import WATCH_MARGIN
from gearmon.fleet.store import APPLICATION_ID

#: Issue 13's series: eight landings, the left main from 1.0 to 0.5. [-]
SERIES = 8
FROM, TO = 1.0, 0.5
#: The first boot of the series and the spacing of the boots. [s]
START = "2026-03-01T06:00:00Z"
START_UNIX = dt.datetime(2026, 3, 1, 6, tzinfo=dt.UTC).timestamp()
DAY = 86400.0
#: simulate's synthetic logs boot 60 s before the JSBSim release (``telemetry.synthetic.BOOT_LEAD``); the
#: touchdown is within the next minute: a landing's UTC lies within this of its boot. [s]
TOUCHDOWN_WITHIN = 180.0
#: Ingest order: a fixed shuffle, so that only the logs' UTC can give the flight order.
SHUFFLE = (5, 2, 8, 1, 7, 3, 6, 4)


def run(capsys: pytest.CaptureFixture[str], *argv: str | Path) -> tuple[int, str, str]:
    rc = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return rc, captured.out, captured.err


def sha256_of(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def truth(k: int) -> float:
    """The left main's simulated health at landing ``k`` (1-based): linear from FROM to TO. [-]"""
    return FROM + (TO - FROM) * (k - 1) / (SERIES - 1)


@pytest.fixture(scope="module")
def series(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The series simulated, ingested (shuffled) under N13 and read back: paths, simulate's and the store's JSON."""
    import contextlib
    import io

    folder = tmp_path_factory.mktemp("series")
    db = folder / "fleet.db"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        rc = main(
            [
                "simulate",
                "--sink-rate",
                "2",
                "--series",
                str(SERIES),
                "--wear",
                f"left_main={FROM}:{TO}",
                "--noise",
                "--seed",
                "13",
                "--utc",
                START,
                "--tlog",
                str(folder / "wear-{n}.tlog"),
                "--json",
            ]
        )
    assert rc == 0
    simulated = json.loads(out.getvalue())["series"]
    paths = [folder / f"wear-{k}.tlog" for k in range(1, SERIES + 1)]
    with contextlib.redirect_stdout(io.StringIO()):
        rc = main(["ingest", *(str(paths[k - 1]) for k in SHUFFLE), "--tail", "N13", "--aircraft", "737", "--db", str(db)])
    assert rc == 0
    doc: dict[str, Any] = {"folder": folder, "db": db, "paths": paths, "simulated": simulated}
    for name, argv in (("status", ["status", "N13", "--json"]), ("history", ["history", "N13", "--json"])):
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            assert main([*argv, "--db", str(db)]) == 0
        doc[name] = json.loads(out.getvalue())
    return doc


# ============================================================================================
# acceptance 1: the eight-landing wear series


def test_series_is_dated_as_asked(series: dict[str, Any]) -> None:
    for k, doc in enumerate(series["simulated"], 1):
        boot = dt.datetime.fromisoformat(doc["boot_utc"]).timestamp()
        assert boot == START_UNIX + (k - 1) * DAY  # --utc and the default --interval of one day, exactly
        # the truth simulate used is the linear wear written out here (to its JSON's float rounding)
        left = next(s for s in doc["struts"] if s["name"] == "left_main")
        assert left["health_true"] == pytest.approx(truth(k), abs=1e-12)


def test_series_landings_are_in_flight_order(series: dict[str, Any]) -> None:
    landings = series["history"]["landings"]
    assert [Path(e["log"]).name for e in landings] == [p.name for p in series["paths"]]
    for k, e in enumerate(landings, 1):
        boot = START_UNIX + (k - 1) * DAY
        # the store's order time is the touchdown's UTC from the log: after its boot, within the flight
        assert e["touchdown_utc"] is not None
        assert boot < e["order_utc"] == e["touchdown_utc"] < boot + TOUCHDOWN_WITHIN


def test_series_worn_strut_is_service_and_tracked_honestly(series: dict[str, Any]) -> None:
    status = {s["strut"]: s for s in series["status"]["struts"]}
    assert status["left_main"]["status"] == "SERVICE"
    assert status["nose"]["status"] == "OK" and status["right_main"]["status"] == "OK", status
    for k, e in enumerate(series["history"]["landings"], 1):
        s = e["struts"]["left_main"]
        if k > 5:  # issue 13: the truth inside the reported 2-sigma interval at every landing after the fifth
            assert abs(s["tracked_health"] - truth(k)) <= 2.0 * s["tracked_health_sigma"], (k, s, truth(k))
            # ... with a band narrow enough to be of use: its 2 sigma inside the WATCH margin (0.1), the
            # distance from the service threshold at which a strut is watched, so a sigma grown too wide
            # cannot widen this check
            assert 2.0 * s["tracked_health_sigma"] <= WATCH_MARGIN, (k, s)


def test_series_report_lists_the_landings_in_order_with_seconds(
    series: dict[str, Any], capsys: pytest.CaptureFixture[str]
) -> None:
    out = series["folder"] / "N13.html"
    rc, _, err = run(capsys, "report", "N13", "--db", series["db"], "--out", out)
    assert rc == 0, err
    html = out.read_text(encoding="utf-8")
    rows = re.findall(r'<tr data-landing="(\d+)"[^>]*><td class="n">\d+</td><td>([^<]*)</td><td class="path">([^<]*)</td>', html)
    assert [name for _, _, name in rows] == [p.name for p in series["paths"]]
    for (_, when, _), e in zip(rows, series["history"]["landings"], strict=True):
        # times to the second: the landing's stored UTC, formatted here independently
        assert when == dt.datetime.fromtimestamp(e["order_utc"], dt.UTC).strftime("%Y-%m-%d %H:%M:%S")
    assert re.search(r'data-strut="left_main" data-status="SERVICE"', html)


# ============================================================================================
# issue 26, acceptance 3: the series' findings exported for a maintenance system

#: Issue 26's ATA chapters: 32-10 main gear, 32-20 nose gear, 05-51 the conditional inspection after a hard landing.
ATA = {"nose": "32-20", "left_main": "32-10", "right_main": "32-10", None: "05-51"}


def _expected_findings(series: dict[str, Any]) -> list[tuple[int, str | None, str]]:
    """(landing, strut or None for the airframe, status) of every finding, from plain sqlite3 reads of the store."""
    con = sqlite3.connect(series["db"])
    try:
        landings = con.execute("SELECT id, hard_landing, detail FROM landings ORDER BY order_utc, id").fetchall()
        out: list[tuple[int, str | None, str]] = []
        for number, (lid, hard, detail) in enumerate(landings, 1):
            status = (json.loads(detail).get("hard_landing_verdict") or {}).get("status", "hard" if hard else "no")
            if status != "no":
                out.append((number, None, status.upper()))
            for strut, verdict in con.execute(
                "SELECT strut, verdict FROM assessments WHERE landing_id = ? ORDER BY strut", (lid,)
            ):
                if verdict in ("INSPECT", "SERVICE"):  # docs/fleet.md: the verdicts that ask for an action
                    out.append((number, strut, verdict))
        return out
    finally:
        con.close()


def test_export_one_record_per_finding_csv_equals_json_and_is_stable(
    series: dict[str, Any], capsys: pytest.CaptureFixture[str]
) -> None:
    import csv

    folder, db = series["folder"], series["db"]
    before = sha256_of(db)
    for fmt in ("csv", "json"):
        rc, _, err = run(capsys, "export", "N13", "--db", db, "--format", fmt, "--out", folder / f"findings.{fmt}")
        assert rc == 0, err
    with (folder / "findings.csv").open(newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    doc = json.loads((folder / "findings.json").read_text(encoding="utf-8"))
    expected = _expected_findings(series)
    got = [(int(r["landing"]), r["position"] or None, r["status"]) for r in rows]
    assert got == expected and expected  # one record per finding, in flight order
    # the worn strut's findings: SERVICE on landings whose true health is below the 0.7 threshold minus 2 sigma
    assert any(strut == "left_main" and status == "SERVICE" for _, strut, status in expected)
    # CSV and JSON hold the same records: every cell equal (numbers to the CSV's repr, empty cells as null)
    assert len(doc["records"]) == len(rows) and list(rows[0]) == doc["columns"]
    for r, j in zip(rows, doc["records"], strict=True):
        assert r == {k: "" if v is None else str(v) for k, v in j.items()}
    # the ATA chapters as the issue states them; the source log's digest as computed here
    digests = {str(p): sha256_of(p) for p in series["paths"]}
    for r in rows:
        assert r["ata_chapter"] == ATA[r["position"] or None], r
        assert r["aircraft_registration"] == "N13" and r["source_log_sha256"] == digests[r["source_log"]]
        assert r["rule"] and r["recommended_action"] and r["threshold"]
    # exporting again gives the same bytes; the database was not touched
    first = {fmt: (folder / f"findings.{fmt}").read_bytes() for fmt in ("csv", "json")}
    for fmt in ("csv", "json"):
        assert run(capsys, "export", "N13", "--db", db, "--format", fmt, "--out", folder / f"again.{fmt}")[0] == 0
        assert (folder / f"again.{fmt}").read_bytes() == first[fmt]
    assert sha256_of(db) == before


def test_status_names_the_hard_landings_ata_chapter(series: dict[str, Any], capsys: pytest.CaptureFixture[str]) -> None:
    """Every open hard landing of the series under the 737's rule (2 m/s: about 2.37 g read at 16 Hz > 2.2 g) is
    an inspection of ATA 05-51, in the JSON and in the text."""
    events = series["status"]["inspect"]
    assert len(events) == len([f for f in _expected_findings(series) if f[1] is None]) == SERIES
    assert all(e["ata"] == "05-51" for e in events)
    rc, out, _ = run(capsys, "status", "N13", "--db", series["db"])
    lines = [line for line in out.splitlines() if line.startswith("  ! inspect the gear")]
    assert rc == 0 and len(lines) == SERIES and all(line.endswith("(ATA 05-51)") for line in lines)


def test_export_is_refused_onto_the_database_or_a_log(series: dict[str, Any], capsys: pytest.CaptureFixture[str]) -> None:
    db, log = series["db"], series["paths"][0]
    kept = {p: sha256_of(p) for p in (db, log)}
    for target, needle in ((db, "is the fleet database"), (log, "is a stored log")):
        rc, out, err = run(capsys, "export", "N13", "--db", db, "--out", target)
        assert rc == OutputError.exit_code and needle in err and not out, (rc, err)
    assert {p: sha256_of(p) for p in kept} == kept
    # --since: only the landings at or after it (the series' boots are a day apart from START)
    rc, out, _ = run(capsys, "export", "N13", "--db", db, "--since", "2026-03-07T00:00:00Z")
    assert rc == 0 and {line.split(",")[8] for line in out.splitlines()[1:]} == {"7", "8"}


# ============================================================================================
# acceptance 3: a maintenance action, then healthy landings; a log removed


def test_service_then_healthy_landings_bring_the_track_back(
    series: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import shutil

    db = tmp_path / "fleet.db"
    shutil.copyfile(series["db"], db)
    after = dt.datetime.fromtimestamp(START_UNIX + SERIES * DAY, dt.UTC)  # the day after the last landing
    rc, out, err = run(capsys, "service", "N13", "left_main", "--note", "seals replaced", "--utc", after.isoformat(), "--db", db)
    assert rc == 0, err
    rc, _, err = run(
        capsys,
        "simulate", "--sink-rate", "1.8", "--series", "3", "--noise", "--seed", "31",
        "--utc", (after + dt.timedelta(hours=6)).isoformat(), "--tlog", tmp_path / "healthy-{n}.tlog",
    )  # fmt: skip
    assert rc == 0, err
    rc, _, err = run(capsys, "ingest", *sorted(tmp_path.glob("healthy-*.tlog")), "--tail", "N13", "--db", db)
    assert rc == 0, err
    rc, out, _ = run(capsys, "history", "N13", "--json", "--db", db)
    doc = json.loads(out)
    assert [m["strut"] for m in doc["maintenance"]] == ["left_main"] and doc["maintenance"][0]["note"] == "seals replaced"
    tracked = [e["struts"]["left_main"]["tracked_health"] for e in doc["landings"]]
    assert len(tracked) == SERIES + 3
    assert tracked[SERIES - 1] < 0.7  # worn before the action (the series' last landing)
    # issue 13, acceptance 3: three healthy landings after the action, the track within 0.05 of 1.0
    assert abs(tracked[-1] - 1.0) <= 0.05, tracked[-3:]
    rc, out, _ = run(capsys, "status", "N13", "--json", "--db", db)
    assert {s["strut"]: s["status"] for s in json.loads(out)["struts"]}["left_main"] == "OK"

    # the report lists the action, one line
    html_path = tmp_path / "after.html"
    assert run(capsys, "report", "N13", "--db", db, "--out", html_path)[0] == 0
    items = re.findall(r'<li data-action="\d+">([^<]*)', html_path.read_text(encoding="utf-8"))
    assert len(items) == 1 and "left_main serviced" in items[0]

    # remove the last healthy log: its landing leaves the tracks, the removal is audited
    last = sorted(tmp_path.glob("healthy-*.tlog"))[-1]
    digest = sha256_of(last)
    rc, out, err = run(capsys, "remove", "N13", digest[:12], "--note", "test removal", "--db", db)
    assert rc == 0, err
    rc, out, _ = run(capsys, "history", "N13", "--json", "--db", db)
    doc = json.loads(out)
    assert len(doc["landings"]) == SERIES + 2 and all(e["log_sha256"] != digest for e in doc["landings"])
    assert [(r["sha256"], r["landings"], r["note"]) for r in doc["removals"]] == [(digest, 1, "test removal")]
    con = sqlite3.connect(db)
    try:
        (detail,) = con.execute("SELECT detail FROM removals").fetchone()
        kept = json.loads(detail)
        assert kept["log"]["sha256"] == digest and len(kept["landings"]) == 1 and len(kept["assessments"]) == 3
        assert con.execute("SELECT COUNT(*) FROM logs WHERE sha256 = ?", (digest,)).fetchone()[0] == 0
    finally:
        con.close()
    # by path: the first healthy log, given as this test wrote it
    first = sorted(tmp_path.glob("healthy-*.tlog"))[0]
    rc, out, err = run(capsys, "remove", "N13", first, "--db", db)
    assert rc == 0 and f"removed log {first}" in out, err
    rc, out, _ = run(capsys, "history", "N13", "--json", "--db", db)
    assert [r["path"] for r in json.loads(out)["removals"]] == [str(last), str(first)]
    # an unknown log is one error line naming the tail
    rc, _, err = run(capsys, "remove", "N13", "0123456789abcdef", "--db", db)
    assert rc == 9 and "N13 has no log '0123456789abcdef'" in err and len(err.strip().splitlines()) == 1


# ============================================================================================
# acceptance 5: nothing overwritten


def _digests(folder: Path) -> dict[str, str]:
    return {p.name: sha256_of(p) for p in sorted(folder.iterdir()) if p.is_file()}


def test_report_refuses_to_overwrite_the_database_a_log_or_itself(
    series: dict[str, Any], capsys: pytest.CaptureFixture[str]
) -> None:
    db, log = series["db"], series["paths"][-1]
    html = series["folder"] / "same.html"
    before = _digests(series["folder"])
    cases = [
        (["--out", db], f"--out {db} is the fleet database"),
        (["--pdf", db], f"--pdf {db} is the fleet database"),
        (["--out", log], f"--out {log} is a log stored in the fleet database"),
        (["--out", html, "--pdf", html], f"--out and --pdf name the same file {html}"),
    ]
    for extra, message in cases:
        rc, out, err = run(capsys, "report", "N13", "--db", db, *extra)
        assert (rc, out) == (OutputError.exit_code, ""), (extra, err)
        assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert _digests(series["folder"]) == before  # byte-identical, and no new file


def test_simulate_refuses_two_outputs_on_one_path_and_a_database(
    series: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    db = tmp_path / "copy.db"
    db.write_bytes(series["db"].read_bytes())
    both = tmp_path / "both.out"
    before = _digests(tmp_path)
    for extra, message in (
        (["--tlog", both, "--csv", both], f"--tlog and --csv name the same file {both}"),
        (["--tlog", db], f"--tlog {db} is a SQLite database"),
        (["--csv", db], f"--csv {db} is a SQLite database"),
    ):
        rc, out, err = run(capsys, "simulate", "--sink-rate", "2", *extra)
        assert (rc, out) == (OutputError.exit_code, ""), (extra, err)
        assert message in err and len(err.strip().splitlines()) == 1
    assert _digests(tmp_path) == before


def _foreign(path: Path) -> None:
    con = sqlite3.connect(path)
    con.executescript("CREATE TABLE notes (id INTEGER PRIMARY KEY, text TEXT); INSERT INTO notes (text) VALUES ('mine');")
    con.close()


def test_a_foreign_sqlite_file_is_left_byte_identical(
    series: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    other, marked = tmp_path / "other.db", tmp_path / "marked.db"
    _foreign(other)
    con = sqlite3.connect(marked)
    con.execute("PRAGMA application_id = 1234")  # another program's mark, no table yet
    con.execute("CREATE TABLE t (x)")
    con.execute("DROP TABLE t")  # the header is written only with a page; the table itself is gone
    con.close()
    before = _digests(tmp_path)
    log = series["paths"][0]
    for db, message in ((other, "tables: notes; no gearmon application_id"), (marked, "application_id 0x000004d2")):
        for argv in (["status"], ["status", "N1"], ["history", "N1"], ["ingest", log, "--tail", "N1", "--aircraft", "737"]):
            rc, out, err = run(capsys, *argv, "--db", db)
            assert (rc, out) == (9, ""), (argv, err)
            assert f"{db} is " in err and message in err and "left untouched" in err and len(err.strip().splitlines()) == 1
    assert _digests(tmp_path) == before  # byte-identical, no -wal or -shm beside them


def test_an_empty_file(series: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    empty = tmp_path / "empty.db"
    empty.touch()
    rc, out, err = run(capsys, "status", "--db", empty)
    assert (rc, out) == (9, "") and f"{empty} holds no fleet data yet" in err
    assert empty.stat().st_size == 0
    # ingest makes it a fleet database: gearmon's application_id, read here with plain sqlite3
    rc, _, err = run(capsys, "ingest", series["paths"][0], "--tail", "N1", "--aircraft", "737", "--db", empty)
    assert rc == 0, err
    con = sqlite3.connect(empty)
    try:
        assert con.execute("PRAGMA application_id").fetchone()[0] == APPLICATION_ID
        assert con.execute("SELECT COUNT(*) FROM landings").fetchone()[0] == 1
    finally:
        con.close()


def _corrupt(path: Path) -> None:
    """Overwrite every page after the first (the schema) with a pattern: the tables' b-trees are garbage."""
    con = sqlite3.connect(path)
    (page,) = con.execute("PRAGMA page_size").fetchone()
    con.close()
    data = bytearray(path.read_bytes())
    for start in range(page, len(data), page):
        data[start : start + page] = bytes([0xA5]) * page
    path.write_bytes(bytes(data))


def test_a_corrupt_database_is_one_error_line(series: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    db = tmp_path / "broken.db"
    db.write_bytes(series["db"].read_bytes())
    _corrupt(db)
    damaged = sha256_of(db)
    log = series["paths"][0]
    for argv in (
        ["status"],
        ["status", "N13"],
        ["history", "N13"],
        ["ingest", log, "--tail", "N13"],
        ["report", "N13", "--out", tmp_path / "r.html"],
        ["service", "N13", "left_main"],
        ["remove", "N13", log],
        ["ack", "N13"],
    ):
        rc, out, err = run(capsys, *argv, "--db", db)
        assert (rc, out) == (9, ""), (argv, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in err, (argv, err)
        assert str(db) in lines[0] and "sqlite3" in lines[0] and ".recover" in lines[0], (argv, err)
    assert sha256_of(db) == damaged  # nothing written into the damaged file
    assert not (tmp_path / "r.html").exists()


def test_atomic_write_keeps_the_old_file_when_writing_fails(tmp_path: Path) -> None:
    target = tmp_path / "report.html"
    target.write_bytes(b"old report")

    def half(f: Any) -> None:
        f.write(b"new rep")
        raise OSError(28, "No space left on device")

    with pytest.raises(OutputError, match="No space left on device"):
        atomic_write(target, half, "the report")
    assert target.read_bytes() == b"old report"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.html"]  # no temporary file left
    atomic_write(target, lambda f: f.write(b"new report"), "the report")
    assert target.read_bytes() == b"new report"


def test_fleet_overview_shows_each_struts_health(series: dict[str, Any], capsys: pytest.CaptureFixture[str]) -> None:
    out = series["folder"] / "fleet.html"
    rc, _, err = run(capsys, "report", "--fleet", "--db", series["db"], "--out", out)
    assert rc == 0, err
    html = out.read_text(encoding="utf-8")
    shown = dict(re.findall(r'<span data-strut="(\w+)" data-status="[A-Z ]+">\w+ ([0-9.]+ &plusmn; [0-9.]+)</span>', html))
    # the status JSON of the store, formatted here to the overview's two decimals
    want = {s["strut"]: f"{s['health']:.2f} &plusmn; {s['health_sigma']:.2f}" for s in series["status"]["struts"]}
    assert shown == want


# ============================================================================================
# acceptance 4: damaged records are refused by name and leave the tracks as they were


def _json(capsys: pytest.CaptureFixture[str], *argv: str | Path) -> dict[str, Any]:
    rc, out, err = run(capsys, *argv, "--json")
    assert rc == 0, err
    return json.loads(out)


def test_damaged_records_are_named_refused_and_kept_out_of_the_tracks(
    series: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import shutil

    from gearmon.sim.airframe import load_airframe

    after = dt.datetime.fromtimestamp(START_UNIX + (SERIES + 1) * DAY, dt.UTC)
    clean, loud = tmp_path / "clean.csv", tmp_path / "loud.tlog"
    rc, _, err = run(capsys, "simulate", "--sink-rate", "2", "--noise", "--utc", after.isoformat(), "--csv", clean)
    assert rc == 0, err
    frame = load_airframe("737")
    absurd = 100 * frame.noise_rms  # [m/s^2], ten times the gate's limit (gates.NOISE_FACTOR = 10)
    rc, _, err = run(
        capsys, "simulate", "--sink-rate", "2", "--noise", str(absurd), "--utc", (after + dt.timedelta(hours=2)).isoformat(),
        "--tlog", loud,
    )  # fmt: skip
    assert rc == 0, err
    # the CSV's clock jumps back 50 s half a second after the touchdown (read from the clean table)
    (landing,) = _json(capsys, "analyze", clean, "--aircraft", "737")["logs"][0]["landings"]
    t0 = landing["touchdown_time"]
    lines = clean.read_text(encoding="utf-8").splitlines()
    col = lines[0].split(",").index("t_s")
    damaged = tmp_path / "clock-back.csv"
    rows = [lines[0]]
    for line in lines[1:]:
        cells = line.split(",")
        if float(cells[col]) > t0 + 0.5:
            cells[col] = repr(float(cells[col]) - 50.0)
        rows.append(",".join(cells))
    damaged.write_text("\n".join(rows) + "\n", encoding="utf-8")

    for path, named in ((damaged, "data quality: the clock goes back"), (loud, "accelerometer noise")):
        rc, text, err = run(capsys, "analyze", path, "--aircraft", "737")
        assert rc == 0, err
        assert named in text  # the named warning in the text output
        if path == damaged:
            # the step between consecutive records: the 50 s shift less one interval of the stream (<= 0.1 s)
            back = float(re.search(r"the clock goes back ([0-9.]+) s", text).group(1))
            assert 49.9 <= back <= 50.0, back
        else:
            # the gate's noise figure: the simulated noise, estimated from the records (to 10 %: 1 / sqrt(n) of some
            # thousand samples, and the impact's few samples)
            levels = [float(v) for v in re.findall(r"data quality: \w+: accelerometer noise ([0-9.]+) m/s\^2", text)]
            assert len(levels) == 3 and all(abs(v / absurd - 1.0) <= 0.1 for v in levels), levels
        doc = _json(capsys, "analyze", path, "--aircraft", "737")["logs"][0]
        for entry in doc["landings"]:
            assert any(named in n for n in entry["notes"]), entry["notes"]  # and in JSON
            for s in entry["struts"]:
                assert not s["assessable"] and s["reason"].startswith("data quality:"), s

    db = tmp_path / "fleet.db"
    shutil.copyfile(series["db"], db)
    before = {s["strut"]: s for s in _json(capsys, "status", "N13", "--db", db)["struts"]}
    rc, _, err = run(capsys, "ingest", damaged, loud, "--tail", "N13", "--db", db)
    assert rc == 0, err
    status = _json(capsys, "status", "N13", "--db", db)
    added = status["landings"] - SERIES
    assert added >= 2  # both logs' landings stored (the damaged clock may show more than one)
    for s in status["struts"]:
        b = before[s["strut"]]
        # no update: the same assessed count, and the health moved by the drift alone (the filter's
        # prediction, x + d per landing; drift_per_100 is 100 d)
        assert s["assessed"] == b["assessed"] and s["landings"] == b["landings"] + added, (s, b)
        assert s["health"] == pytest.approx(b["health"] + added * b["drift_per_100"] / 100.0, abs=1e-12), (s, b)
