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
