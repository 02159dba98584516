"""The ``gearmon`` command, run in-process."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pytest

from gearmon import __version__
from gearmon.cli import build_parser, main
from gearmon.core import paper


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"gearmon {__version__}"


def test_help_names_units(capsys):
    with pytest.raises(SystemExit):
        main(["calibrate", "--help"])
    out = capsys.readouterr().out
    for unit in ("[Hz]", "[s]", "[m/s]", "[-]"):
        assert unit in out


def test_calibrate_json_matches_table1(capsys):
    """The paper's strut through the CLI: at zeta2 = 0.3 the mean Id is Table 1's Id~ (0.546) within 0.005.

    The CLI spans tire stiffness +-10 % instead of Table 1's f1 +-0.5 %; the paper's claim, which this
    checks, is that Id hardly depends on it.
    """
    code = main(["calibrate", "--strut-frequency", str(paper.OMEGA2 / (2 * math.pi)), "--json"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    grid = np.array(doc["grid"])
    row = int(np.argmin(np.abs(grid - 0.3)))
    assert grid[row] == pytest.approx(0.3)
    _, _, published = paper.published_table1()
    table_row = list(paper.ZETA2).index(0.3)
    assert doc["mean_index"][row] == pytest.approx(0.5 * (published[table_row, -2] + published[table_row, -1]), abs=0.005)


def test_calibrate_text(capsys):
    assert main(["calibrate", "--every", "20"]) == 0
    out = capsys.readouterr().out
    assert "invertible for Id in" in out and "cubic fit" in out


def test_calibrate_low_rate_is_a_clean_error(capsys):
    """f_c = 1 Hz needs 4 x 1.35 = 5.4 Hz; at 5 Hz: SamplingError, exit code 4, no traceback."""
    code = main(["calibrate", "--fs", "5", "--duration", "30"])
    err = capsys.readouterr().err
    assert code == 4
    assert "not assessable at 5 Hz, needs 5.4 Hz" in err
    assert "Traceback" not in err


def test_bad_number_is_rejected(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["calibrate", "--mu", "-3"])
    assert exc.value.code == 2
    assert "expected a positive number" in capsys.readouterr().err


def _subcommands(parser: argparse.ArgumentParser, prefix: str = "") -> dict[str, argparse.ArgumentParser]:
    out = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                out[f"{prefix}{name}"] = sub
                out |= _subcommands(sub, f"{prefix}{name} ")
    return out


def test_every_command_has_a_description() -> None:
    """Issue 13: every command's --help describes it (not only the one-line list of the top level)."""
    commands = _subcommands(build_parser())
    assert {"simulate", "ingest", "status", "history", "ack", "service", "remove", "report", "docs"} <= set(commands)
    missing = [name for name, sub in commands.items() if not (sub.description or "").strip()]
    assert missing == []


def test_docs_points_to_the_pages(capsys) -> None:
    assert main(["docs", "fleet"]) == 0
    page = Path(capsys.readouterr().out.strip())
    assert page.name == "fleet.md" and page.is_file()
    assert "gearmon service" in page.read_text(encoding="utf-8")  # the page documents the commands of issue 13
