"""Issue 27: the package builds without setuptools warnings and installs its data files; version 0.2.0.

The wheel is built from a copy of the sources in a temporary folder (pip, this environment's
setuptools, no build isolation: no network), and its file list compared with the data files in the
tree (``aircraft/`` as ``gearmon.aircraft_data``, the report's templates).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import gearmon

ROOT = Path(__file__).resolve().parents[1]
DATA = {".toml", ".xml", ".md", ".j2"}


def test_wheel_builds_cleanly_and_holds_every_data_file(tmp_path: Path) -> None:
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(ROOT / "gearmon", src / "gearmon", ignore=ignore)
    shutil.copytree(ROOT / "aircraft", src / "aircraft", ignore=ignore)
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-w", str(tmp_path / "dist"), str(src)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    output = proc.stdout + proc.stderr
    warnings = [line for line in output.splitlines() if re.search(r"warning|deprecat", line, re.IGNORECASE)]
    assert warnings == [], "\n".join(warnings[:20])
    (wheel,) = (tmp_path / "dist").glob("gearmon-*.whl")
    assert wheel.name.startswith(f"gearmon-{gearmon.__version__}-")
    with zipfile.ZipFile(wheel) as z:
        packed = {n for n in z.namelist() if Path(n).suffix in DATA}
    want = {
        f"gearmon/aircraft_data/{p.relative_to(ROOT / 'aircraft')}" for p in (ROOT / "aircraft").rglob("*") if p.suffix in DATA
    }
    want |= {f"gearmon/{p.relative_to(ROOT / 'gearmon')}" for p in (ROOT / "gearmon").rglob("*") if p.suffix in DATA}
    assert packed == want


def test_version_is_0_2_0_everywhere() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert project["version"] == gearmon.__version__ == "0.2.0"
    assert project["license"] == "MIT"  # an SPDX expression, not the deprecated table
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    assert re.search(r"^## 0\.2\.0\b", changelog, re.MULTILINE), "CHANGELOG.md has no 0.2.0 section"


def test_every_readme_link_to_a_file_resolves() -> None:
    """The README's relative links and images (``docs/figures/fig10_eq19.png`` ...) name files of the repository."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    targets = {t for t in re.findall(r"\]\(([^)#\s]+)\)", text) if "://" not in t}
    assert any(t.startswith("docs/figures/") for t in targets)  # the paper's figures are among them
    missing = sorted(t for t in targets if not (ROOT / t).is_file())
    assert missing == [], missing


def _clauses(text: str) -> list[str]:
    """A Markdown text's clauses: each line of a fenced code block; prose split at sentence and clause ends."""
    out = []
    for k, part in enumerate(re.split(r"^```.*$", text, flags=re.MULTILINE)):
        if k % 2:  # inside a fence
            out += [line for line in part.splitlines() if line.strip()]
        else:
            for block in re.split(r"\n\s*\n", part):
                out += re.split(r"(?<=[;.:])\s+(?=[A-Z`(])", " ".join(block.split()))
    return out


def _make_targets() -> dict[str, list[str]]:
    """The Makefile's targets, each with its recipe lines (the tab-indented lines after it)."""
    targets: dict[str, list[str]] = {}
    current: list[str] = []
    for line in (ROOT / "Makefile").read_text(encoding="utf-8").splitlines():
        rule = re.match(r"^([A-Za-z][\w-]*)\s*:(?!=)", line)
        if rule:
            current = targets.setdefault(rule.group(1), [])
        elif line.startswith("\t"):
            current.append(line.strip())
    return targets


def test_readme_make_targets_exist_and_make_paper_draws_the_papers_figures() -> None:
    """Issue 27: the README said the paper's figures come from ``make run`` (which simulates one landing). Every
    ``make TARGET`` the README names is a target of the Makefile; every clause naming a target beside the
    paper's figures, its recomputation or its reproduction names ``make paper`` alone, whose recipe draws them
    (``scripts/reproduce_paper.py --plots``), and ``make run``'s does not."""
    targets = _make_targets()
    clauses = [(c, re.findall(r"\bmake ([a-z][\w-]*)\b", c)) for c in _clauses((ROOT / "README.md").read_text(encoding="utf-8"))]
    named = {t for _, names in clauses for t in names}
    assert {"run", "paper", "test"} <= named, named
    assert named <= set(targets), sorted(named - set(targets))
    about_paper = [(c, names) for c, names in clauses if names and re.search(r"recompute|\bfigures?\b|reproduc", c, re.I)]
    assert about_paper, "the README does not say which make target draws the paper's figures"
    for clause, names in about_paper:
        assert names == ["paper"], clause
    assert any(re.search(r"\bfigures\b", c) for c, _ in about_paper)  # the figures' own attribution among them
    paper = " ".join(targets["paper"])
    assert "scripts/reproduce_paper.py" in paper and "--plots" in paper, targets["paper"]
    assert (ROOT / "scripts" / "reproduce_paper.py").is_file()
    assert not any("reproduce" in line or "--plots" in line for line in targets["run"]), targets["run"]
