"""Issue 13, acceptance 6: every command with hostile values for its options and inputs.

Table-driven: each row runs ``gearmon ...`` in-process and expects a non-zero exit, no traceback,
and exactly one line saying ``error:`` (argparse's usage line may precede it, as for any argparse
program); stdout stays empty. The rows cover the classes of issue 13: numbers (NaN, infinities,
negatives, zero, overflow, not a number), seeds, ports and connection strings, text encodings,
airframe files that are not text, CSVs with NaN or ragged rows, databases that are not fleet
databases or are damaged, and paths that are folders or missing.

The valid inputs the hostile ones are made from are written once per module: one simulated 737
landing as a tlog and a CSV (``gearmon simulate``), and a fleet database holding it.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shutil
import sqlite3
from pathlib import Path
from typing import Any

import pytest

from gearmon.cli import main

BAD_NUMBERS = ("nan", "inf", "-inf", "-1", "0", "abc", "1e400", "")


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("hostile")
    tlog, csv, db = folder / "good.tlog", folder / "good.csv", folder / "fleet.db"
    with contextlib.redirect_stdout(io.StringIO()):
        assert (
            main(
                ["simulate", "--sink-rate", "2", "--noise", "--utc", "2026-03-01T06:00Z", "--tlog", str(tlog), "--csv", str(csv)]
            )
            == 0
        )
        assert main(["ingest", str(tlog), "--tail", "N1", "--aircraft", "737", "--db", str(db)]) == 0
    lines = csv.read_text(encoding="utf-8").splitlines()
    header = lines[0].split(",")
    t_col = header.index("t_s")
    middle = len(lines) // 2

    def edited(name: str, row: int, change: Any) -> Path:
        out = folder / name
        changed = list(lines)
        changed[row] = change(changed[row])
        out.write_text("\n".join(changed) + "\n", encoding="utf-8")
        return out

    def cell(value: str) -> Any:
        def change(line: str) -> str:
            cells = line.split(",")
            cells[t_col] = value
            return ",".join(cells)

        return change

    paths = {
        "tlog": tlog,
        "csv": csv,
        "db": db,
        "csv_nan_t": edited("nan-t.csv", middle, cell("nan")),
        "csv_text_t": edited("text-t.csv", middle, cell("noon")),
        "csv_ragged": edited("ragged.csv", middle, lambda line: ",".join(line.split(",")[:-3])),
        "csv_long_row": edited("long.csv", middle, lambda line: line + ",1,2,3"),
        "csv_header_only": folder / "header.csv",
        "csv_latin1": folder / "latin1.csv",
        "binary": folder / "noise.bin",
        "text_db": folder / "notes.db",
        "corrupt_db": folder / "corrupt.db",
        "folder": folder / "a-folder",
        "missing": folder / "missing.tlog",
        "fifo": folder / "pipe.tlog",
        "airframe_binary": folder / "airframe-binary",
        "airframe_latin1": folder / "airframe-latin1",
        "airframe_empty": folder / "airframe-empty",
    }
    paths["csv_header_only"].write_text(lines[0] + "\n", encoding="utf-8")
    paths["csv_latin1"].write_bytes(lines[0].encode() + b",caf\xe9\n" + "\n".join(lines[1:]).encode() + b"\n")
    paths["binary"].write_bytes(bytes(range(256)) * 64)
    paths["text_db"].write_text("tail N1: serviced\n", encoding="utf-8")
    shutil.copyfile(db, paths["corrupt_db"])
    con = sqlite3.connect(paths["corrupt_db"])
    page = con.execute("PRAGMA page_size").fetchone()[0]
    con.close()
    data = bytearray(paths["corrupt_db"].read_bytes())
    data[page:] = bytes([0x5A]) * (len(data) - page)
    paths["corrupt_db"].write_bytes(bytes(data))
    paths["folder"].mkdir()
    os.mkfifo(paths["fifo"])  # nobody writes it: reading it would wait forever
    for key, content in (
        ("airframe_binary", bytes(range(256)) * 8),
        ("airframe_latin1", b'name = "caf\xe9"\n'),
        ("airframe_empty", b""),
    ):
        paths[key].mkdir()
        (paths[key] / "gearmon.toml").write_bytes(content)
    return paths


def cases() -> list[tuple[str, list[str]]]:
    """(id, argv) with ``{key}`` standing for a path of the ``files`` fixture."""
    out: list[tuple[str, list[str]]] = []
    for option in ("--mu", "--tire-frequency", "--strut-frequency", "--fs", "--duration", "--shock-velocity", "--shock-sigma"):
        out += [(f"calibrate {option} {v}", ["calibrate", option, v]) for v in BAD_NUMBERS]
    out += [(f"calibrate --every {v}", ["calibrate", "--every", v]) for v in ("0", "-1", "abc", "1e3")]
    out += [
        ("calibrate --aircraft missing", ["calibrate", "--aircraft", "no-such-airframe"]),
        ("calibrate --aircraft binary", ["calibrate", "--aircraft", "{airframe_binary}"]),
        ("calibrate --plot db", ["calibrate", "--plot", "{db}"]),
        ("calibrate --plot folder", ["calibrate", "--plot", "{folder}"]),
        ("reproduce --plots file", ["reproduce", "--plots", "{tlog}"]),
    ]
    sim = ["simulate", "--sink-rate", "2"]
    out += [(f"simulate --sink-rate {v}", ["simulate", "--sink-rate", v]) for v in (*BAD_NUMBERS, "1e9")]
    for option in ("--speed", "--weight", "--duration", "--interval"):
        out += [(f"simulate {option} {v}", [*sim, option, v]) for v in BAD_NUMBERS]
    out += [(f"simulate --noise {v}", [*sim, "--noise", v]) for v in ("nan", "inf", "abc", "1e400", "-5")]
    out += [(f"simulate --seed {v}", [*sim, "--seed", v]) for v in ("-1", "abc", str(2**64), "1.5")]
    out += [
        (f"simulate --health {v}", [*sim, "--health", v])
        for v in ("left_main", "left_main=nan", "=0.5", "tail=0.5", "left_main=5")
    ]
    out += [(f"simulate --utc {v}", [*sim, "--utc", v]) for v in ("yesterday", "1969-12-31T23:00Z", "2026-13-01", "")]
    out += [(f"simulate --series {v}", [*sim, "--series", v]) for v in ("0", "-3", "abc")]
    out += [
        ("simulate --wear without --series", [*sim, "--wear", "left_main=1:0.5"]),
        ("simulate --wear bad", [*sim, "--series", "2", "--wear", "left_main=1-0.5"]),
        ("simulate --wear unknown strut", [*sim, "--series", "2", "--wear", "tail=1:0.5"]),
        ("simulate --tlog folder", [*sim, "--tlog", "{folder}"]),
        ("simulate --tlog in missing folder", [*sim, "--tlog", "{missing}/x/y.tlog"]),
        ("simulate --csv db", [*sim, "--csv", "{db}"]),
        ("simulate --aircraft binary", [*sim, "--aircraft", "{airframe_binary}"]),
        ("simulate --aircraft latin-1", [*sim, "--aircraft", "{airframe_latin1}"]),
        ("simulate --aircraft empty", [*sim, "--aircraft", "{airframe_empty}"]),
    ]
    for key in ("missing", "folder", "binary", "csv_latin1", "csv_nan_t", "csv_text_t", "csv_ragged", "csv_long_row"):
        out.append((f"analyze {key}", ["analyze", f"{{{key}}}", "--aircraft", "737"]))
    out += [
        ("analyze --aircraft binary", ["analyze", "{tlog}", "--aircraft", "{airframe_binary}"]),
        ("ingest nan t", ["ingest", "{csv_nan_t}", "--tail", "N1", "--db", "{db}"]),
        ("ingest ragged", ["ingest", "{csv_ragged}", "--tail", "N1", "--db", "{db}"]),
        ("ingest empty tail", ["ingest", "{tlog}", "--tail", " ", "--aircraft", "737", "--db", "{db}"]),
    ]
    for key in ("text_db", "corrupt_db", "folder", "binary", "missing"):
        out += [
            (f"status --db {key}", ["status", "--db", f"{{{key}}}"]),
            (f"history --db {key}", ["history", "N1", "--db", f"{{{key}}}"]),
            (f"ack --db {key}", ["ack", "N1", "--db", f"{{{key}}}"]),
            (f"report --db {key}", ["report", "N1", "--out", "{folder}/r.html", "--db", f"{{{key}}}"]),
            (f"service --db {key}", ["service", "N1", "left_main", "--db", f"{{{key}}}"]),
            (f"remove --db {key}", ["remove", "N1", "{tlog}", "--db", f"{{{key}}}"]),
        ]
        if key != "missing":  # ingest creates a missing database: that is no error
            out.append((f"ingest --db {key}", ["ingest", "{tlog}", "--tail", "N1", "--aircraft", "737", "--db", f"{{{key}}}"]))
    out += [
        ("history --strut unknown", ["history", "N1", "--strut", "tail_wheel", "--db", "{db}"]),
        ("status unknown tail", ["status", "N9", "--db", "{db}"]),
        ("service unknown strut", ["service", "N1", "tail_wheel", "--db", "{db}"]),
        ("remove unknown log", ["remove", "N1", "{missing}", "--db", "{db}"]),
        ("remove short prefix", ["remove", "N1", "ab", "--db", "{db}"]),
        ("report --out folder", ["report", "N1", "--out", "{folder}", "--db", "{db}"]),
        ("report --out missing folder", ["report", "N1", "--out", "{missing}/x/r.html", "--db", "{db}"]),
        ("report --paper", ["report", "N1", "--pdf", "{folder}/r.pdf", "--paper", "a3", "--db", "{db}"]),
        ("report nothing to write", ["report", "N1", "--db", "{db}"]),
    ]
    out += [(f"service --health {v}", ["service", "N1", "left_main", "--health", v, "--db", "{db}"]) for v in (*BAD_NUMBERS, "5")]
    out += [(f"service --utc {v}", ["service", "N1", "left_main", "--utc", v, "--db", "{db}"]) for v in ("soon", "3000-01-01")]
    watch = ["--timeout", "1", "--silence", "0.5"]
    for conn in (
        "garbage",
        "udpin:127.0.0.1:99999",
        "udpin:127.0.0.1:-1",
        "udpin:127.0.0.1:port",
        "tcp:127.0.0.1:0",
        "udpin:203.0.113.7:14550",
        "/dev/no-such-serial",
        "udpin:",
    ):
        out.append((f"watch {conn}", ["watch", conn, *watch]))
    for option in ("--timeout", "--silence", "--buffer", "--max-landings"):
        out += [(f"watch {option} {v}", ["watch", "udpin:127.0.0.1:14599", option, v]) for v in ("nan", "-1", "0", "abc")]
    out += [
        ("watch --db without --tail", ["watch", "udpin:127.0.0.1:14599", "--db", "{db}", *watch]),
        ("watch --tail --db corrupt", ["watch", "udpin:127.0.0.1:14599", "--tail", "N1", "--db", "{corrupt_db}", *watch]),
        ("aircraft show missing", ["aircraft", "show", "no-such-airframe"]),
        ("aircraft show binary", ["aircraft", "show", "{airframe_binary}"]),
        ("aircraft show latin-1", ["aircraft", "show", "{airframe_latin1}"]),
        ("aircraft show empty", ["aircraft", "show", "{airframe_empty}"]),
        ("docs unknown page", ["docs", "no-such-page"]),
    ]
    # issue 27: sizes beyond the bounds --help states, tails the rule refuses, arguments that are not UTF-8
    # (Python keeps their bytes as lone surrogates, as here), logs that are no regular file
    out += [(f"simulate --duration {v}", [*sim, "--duration", v]) for v in ("1e9", "120.5")]
    out += [(f"simulate --series {v}", [*sim, "--series", v]) for v in ("1001", "1000000000")]
    out += [
        ("calibrate --duration 1e9", ["calibrate", "--duration", "1e9"]),
        ("ingest --workers 65", ["ingest", "{tlog}", "--tail", "N1", "--workers", "65"]),
    ]
    bad_tails = {"tab": "N1\tX", "newline": "N1\n", "nul": "N\x001", "33 characters": "N" * 33, "not UTF-8": "\udcff\udcfe"}
    for what, tail in bad_tails.items():
        out += [
            (f"ingest --tail {what}", ["ingest", "{tlog}", "--tail", tail, "--aircraft", "737", "--db", "{db}"]),
            (f"status {what}", ["status", tail, "--db", "{db}"]),
        ]
    out += [
        ("ack --note not UTF-8", ["ack", "N1", "--note", "\udcff\udcfe", "--db", "{db}"]),
        ("service --note not UTF-8", ["service", "N1", "left_main", "--note", "caf\udce9", "--db", "{db}"]),
        ("analyze path not UTF-8", ["analyze", "{folder}/\udcff.tlog"]),
        ("analyze /dev/zero", ["analyze", "/dev/zero", "--aircraft", "737"]),
        ("analyze fifo", ["analyze", "{fifo}", "--aircraft", "737"]),
        ("ingest /dev/zero", ["ingest", "/dev/zero", "--tail", "N1", "--db", "{db}"]),
        ("ingest fifo", ["ingest", "{fifo}", "--tail", "N1", "--db", "{db}"]),
        ("report --pdf in missing folder", ["report", "N1", "--pdf", "{missing}/x/r.pdf", "--db", "{db}"]),
        ("calibrate --plot in missing folder", ["calibrate", "--plot", "{missing}/x/cal.png"]),
    ]
    return out


@pytest.mark.parametrize(("name", "argv"), cases(), ids=[name for name, _ in cases()])
def test_hostile_value_is_one_error_line(
    name: str, argv: list[str], files: dict[str, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    args = [a.format(**{k: str(v) for k, v in files.items()}) for a in argv]
    try:
        code = main(args)
    except SystemExit as exc:  # argparse: exit 2 after its usage line
        code = exc.code if isinstance(exc.code, int) else 1
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err, captured.err
    assert code != 0, (name, captured.out[-300:])
    errors = [line for line in captured.err.splitlines() if "error:" in line]
    assert len(errors) == 1, captured.err
    if argv[0] not in ("analyze", "ingest"):  # those go on with the other logs and print a summary
        assert captured.out == "", captured.out[-300:]


def test_a_closed_pipe_is_no_traceback(tmp_path: Path) -> None:
    """``gearmon calibrate --json | head -c 0``: the reader is gone before the first write."""
    import subprocess
    import sys

    proc = subprocess.Popen(
        [sys.executable, "-m", "gearmon.cli", "calibrate", "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path
    )
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=300) == 141, err  # 128 + SIGPIPE
    assert "Traceback" not in err and "BrokenPipeError" not in err, err


def test_a_log_over_two_gib_is_refused_and_the_rest_processed(
    files: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 27: a log is read whole, so one over ``MAX_LOG_BYTES`` (2 GiB) is refused before it is opened, by
    name and size, while the valid log beside it is analysed and ingested; one of exactly 2 GiB passes the
    check (the limit is inclusive). The files are sparse (``truncate``): no disk is used."""
    from gearmon.fleet.location import MAX_LOG_BYTES, check_log_file

    big, limit = tmp_path / "huge.tlog", tmp_path / "limit.tlog"
    with open(big, "wb") as f:
        f.truncate(2 * 2**30 + 1)  # one byte over 2 GiB
    with open(limit, "wb") as f:
        f.truncate(2 * 2**30)
    assert MAX_LOG_BYTES == 2 * 2**30  # the documented cap, stated in bytes here
    assert check_log_file(limit) == 2 * 2**30
    with pytest.raises(OSError, match=re.escape("huge.tlog is 2.0 GiB; logs of at most 2 GiB are read")):
        check_log_file(big)

    good = str(files["tlog"])
    code = main(["analyze", str(big), good, "--aircraft", "737", "--json"])
    captured = capsys.readouterr()
    assert code != 0 and "Traceback" not in captured.err
    errors = [line for line in captured.err.splitlines() if "error:" in line]
    assert len(errors) == 1 and "huge.tlog" in errors[0] and "2 GiB" in errors[0], captured.err
    logs = {entry["path"]: entry for entry in json.loads(captured.out)["logs"]}
    assert "2 GiB" in logs[str(big)]["error"] and "landings" not in logs[str(big)]  # refused, named in the JSON
    assert "error" not in logs[good] and logs[good]["landings"]  # the valid log's result is there

    db = tmp_path / "fleet.db"
    code = main(["ingest", str(big), good, "--tail", "N2", "--aircraft", "737", "--db", str(db)])
    captured = capsys.readouterr()
    assert code != 0 and "Traceback" not in captured.err
    assert any("huge.tlog" in line and "2 GiB" in line for line in captured.err.splitlines()), captured.err
    con = sqlite3.connect(db)
    try:  # counted by plain SQL: the valid log alone is stored
        assert con.execute("SELECT COUNT(*) FROM logs").fetchone()[0] == 1
    finally:
        con.close()
