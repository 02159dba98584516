"""Byte-for-byte comparison of gearmon's JSON output between two commits (issue 15, acceptance 5).

A change of layout must not change a number. This script extracts two commits of this repository
(``git archive``, into a temporary folder), runs each one's CLI from its own source tree with the
current virtual environment's libraries, and compares, byte for byte:

- ``gearmon analyze --json LOG`` for every log of ``../shared/logs`` (without an airframe, and with
  ``--aircraft template_uav``, which identifies every strut from the CG IMU);
- ``gearmon simulate --sink-rate 2 --json`` (the default airframe, the 737), with ``--utc`` fixed:
  its ``boot_utc`` is the clock's time otherwise;
- ``gearmon analyze --json`` of simulated logs with gear accelerometers, written once by the
  "before" commit (``SIMULATED``: a worn 737 main, a pa28, a failed uav20 damper, with sensor
  noise), with their airframe and with ``--cg-only``: the identification's whole path.

Usage::

    python scripts/check_json_stable.py 9c05510            # that commit against HEAD
    python scripts/check_json_stable.py 9c05510 --after WORKTREE   # against the uncommitted tree

Exit code 0 when every output is identical, 1 otherwise (the differing cases are named). Nothing is
written outside a temporary folder: the analysis cache is switched off (``--no-cache``) and
``XDG_CACHE_HOME`` points into the temporary folder.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tarfile
import tempfile
from io import BytesIO
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
LOGS = REPO.parent / "shared" / "logs"
LOG_SUFFIXES = (".bin", ".tlog", ".ulg", ".csv")


def extract(ref: str, into: Path) -> Path:
    """Extract commit ``ref`` of the repository into ``into`` and return the source root.

    The installed package maps ``aircraft/`` to ``gearmon.aircraft_data``; a symlink does the same
    for the extracted tree, so the commit's own airframe files are the ones read.
    """
    archive = subprocess.run(["git", "-C", str(REPO), "archive", ref], check=True, capture_output=True).stdout
    with tarfile.open(fileobj=BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")
    (into / "gearmon" / "aircraft_data").symlink_to(into / "aircraft", target_is_directory=True)
    return into


#: Simulated logs: (file name, airframe, simulate's extra arguments).
SIMULATED = (
    ("737-worn.tlog", "737", ["--health", "left_main=0.4", "--noise", "--seed", "3"]),
    ("pa28.tlog", "pa28", ["--sink-rate", "1.5", "--noise", "--seed", "5"]),
    ("uav20-failed.tlog", "uav20", ["--health", "right_main=0.05", "--noise", "--seed", "7"]),
)


def simulated_logs(source: Path, into: Path, cache: Path) -> list[tuple[str, list[str]]]:
    """Write the :data:`SIMULATED` logs with the tree at ``source``; the analyses to compare on them."""
    runs: list[tuple[str, list[str]]] = []
    for name, aircraft, extra in SIMULATED:
        path = into / name
        args = ["simulate", "--aircraft", aircraft, "--utc", "2026-03-01T08:00:00Z", "--tlog", str(path), "--json"]
        code, _ = run(source, [*args, *(extra if "--sink-rate" in extra else ["--sink-rate", "2", *extra])], cache)
        if code != 0 or not path.is_file():
            raise SystemExit(f"error: simulate {name} failed with exit code {code}")
        for cg in ([], ["--cg-only"]):
            label = f"analyze --aircraft {aircraft} {' '.join(cg)} {name}".replace("  ", " ")
            runs.append((label, ["analyze", "--json", "--no-cache", "--aircraft", aircraft, *cg, str(path)]))
    return runs


def cases() -> list[tuple[str, list[str]]]:
    """The (name, CLI arguments) of every compared run on the real logs."""
    runs: list[tuple[str, list[str]]] = [
        ("simulate --sink-rate 2", ["simulate", "--sink-rate", "2", "--json", "--utc", "2026-03-01T08:00:00Z"])
    ]
    for log in sorted(p for p in LOGS.iterdir() if p.suffix in LOG_SUFFIXES):
        runs.append((f"analyze {log.name}", ["analyze", "--json", "--no-cache", str(log)]))
        runs.append(
            (
                f"analyze --aircraft template_uav {log.name}",
                ["analyze", "--json", "--no-cache", "--aircraft", "template_uav", str(log)],
            )
        )
    return runs


def run(source: Path, args: list[str], cache: Path) -> tuple[int, bytes]:
    """Run the CLI of the tree at ``source`` with ``args``; return (exit code, stdout bytes)."""
    env = dict(os.environ, PYTHONPATH=str(source), XDG_CACHE_HOME=str(cache), MPLBACKEND="Agg")
    env.pop("GEARMON_DB", None)
    code = "import sys; from gearmon.cli import main; sys.exit(main())"
    proc = subprocess.run([sys.executable, "-c", code, *args], cwd=cache, env=env, capture_output=True)
    return proc.returncode, proc.stdout


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("before", help="the commit before the change (any git revision)")
    parser.add_argument("--after", default="HEAD", help="the commit after it, or WORKTREE for the working tree (default HEAD)")
    opts = parser.parse_args()
    if not LOGS.is_dir():
        print(f"error: the flight logs are not at {LOGS}", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory(prefix="gearmon-json-") as tmp:
        root = Path(tmp)
        before = extract(opts.before, root / "before")
        after = REPO if opts.after == "WORKTREE" else extract(opts.after, root / "after")
        cache = root / "cache"
        cache.mkdir()
        differ = 0
        logs = root / "logs"
        logs.mkdir()
        todo = cases() + simulated_logs(before, logs, cache)
        for i, (name, args) in enumerate(todo, 1):
            old, new = run(before, args, cache), run(after, args, cache)
            same = old == new
            differ += not same
            print(
                f"[{i}/{len(todo)}] {'identical' if same else 'DIFFERENT'}  exit {old[0]}/{new[0]} {len(new[1]):>7} bytes  {name}"
            )
        print(f"{len(todo) - differ} of {len(todo)} outputs byte-identical ({opts.before} vs {opts.after})")
        return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
