"""The layout of issue 15: layers that load only what they need, the entry points, the old paths.

Sources: the issue's acceptance (no module over 600 lines, no function over 80 lines outside tests;
``python -m gearmon --version``; analysing a log does not load JSBSim) and the package's own
:data:`gearmon.MOVED` table for the old module paths. Each check runs in a fresh interpreter, so
what another test imported cannot hide an import.
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

import gearmon
from gearmon.sim.airframe import load_airframe
from gearmon.sim.landing import simulate_landing
from gearmon.sim.synthetic import flight_record
from gearmon.telemetry.writer import write_tlog

ROOT = Path(__file__).resolve().parents[1]
#: The issue's limits (acceptance 2). [lines]
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 80


def _python(code: str, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=300, check=False)


def test_python_m_gearmon_prints_the_version() -> None:
    proc = subprocess.run([sys.executable, "-m", "gearmon", "--version"], capture_output=True, text=True, timeout=60, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["gearmon", gearmon.__version__]


@pytest.fixture(scope="module")
def small_tlog(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A simulated uav20 landing written as a tlog (JSBSim runs here, in the test's process)."""
    landing = simulate_landing(load_airframe("uav20"), sink_rate=1.5, seed=1)
    path = tmp_path_factory.mktemp("layout") / "uav20.tlog"
    write_tlog(path, flight_record(landing))
    return path


def test_analysing_a_log_does_not_load_jsbsim(small_tlog: Path) -> None:
    """The log pipeline (and the fleet store above it) import no simulator: JSBSim stays unloaded."""
    code = (
        "import sys, json\n"
        "from gearmon.pipeline.analyze import analyze_log\n"
        "from gearmon.sim.airframe import load_airframe\n"
        "import gearmon.fleet.store, gearmon.live.watch\n"
        "result = analyze_log(sys.argv[1], load_airframe('uav20'))\n"
        "print(json.dumps({'landings': len(result.landings), 'jsbsim': sorted(m for m in sys.modules if 'jsbsim' in m)}))\n"
    )
    proc = _python(code, str(small_tlog))
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["landings"] == 1  # the one simulated touchdown is found: the analysis really ran
    assert out["jsbsim"] == []


def test_the_cli_analyses_without_jsbsim(small_tlog: Path) -> None:
    """``gearmon analyze`` as a process: the CLI loads JSBSim only for the commands that simulate."""
    code = (
        "import sys\n"
        "from gearmon.cli import main\n"
        "code = main(['analyze', '--aircraft', 'uav20', '--quiet', '--no-cache', sys.argv[1]])\n"
        "print('jsbsim' in sys.modules, code)\n"
    )
    proc = _python(code, str(small_tlog))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split()[-2:] == ["False", "0"]


def test_an_old_module_path_warns_and_gives_the_moved_module() -> None:
    """Every path of :data:`gearmon.MOVED` still imports, as the new module, with a DeprecationWarning."""
    code = (
        "import importlib, json, sys, warnings\n"
        "import gearmon\n"
        "out = {}\n"
        "for old, new in gearmon.MOVED.items():\n"
        "    with warnings.catch_warnings(record=True) as caught:\n"
        "        warnings.simplefilter('always')\n"
        "        module = importlib.import_module(old)\n"
        "    warned = [str(w.message) for w in caught if w.category is DeprecationWarning]\n"
        "    out[old] = [module is importlib.import_module(new), warned]\n"
        "print(json.dumps(out))\n"
    )
    proc = _python(code)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert set(out) == set(gearmon.MOVED)
    for old, (same, messages) in out.items():
        assert same, old
        assert any(old in m and gearmon.MOVED[old] in m for m in messages), (old, messages)
    for new in gearmon.MOVED.values():  # every target exists as a file of the layered tree
        assert (ROOT / (new.replace(".", "/") + ".py")).is_file(), new


def _sources() -> list[Path]:
    return sorted([*(ROOT / "gearmon").rglob("*.py"), *(ROOT / "scripts").glob("*.py")])


def test_no_module_over_600_lines_and_no_function_over_80() -> None:
    """Acceptance 2 of issue 15, outside tests: a function counts with its docstring and decorators."""
    long_modules, long_functions = [], []
    for path in _sources():
        text = path.read_text(encoding="utf-8")
        if len(text.splitlines()) > MAX_MODULE_LINES:
            long_modules.append(f"{path.relative_to(ROOT)}: {len(text.splitlines())}")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                start = min([node.lineno, *(d.lineno for d in node.decorator_list)])
                lines = (node.end_lineno or node.lineno) - start + 1
                if lines > MAX_FUNCTION_LINES:
                    long_functions.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name}: {lines}")
    assert long_modules == []
    assert long_functions == []


def test_the_readme_library_example_runs_from_its_documented_imports() -> None:
    """README's library example, run as written (old module paths would warn: warnings are errors here).

    Its strut is simulated with zeta2 = 0.3; the calibrated estimate must find it within 3 of its
    own standard errors (the example's comment promises "est.value ~ 0.30").
    """
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    block = text.split("```python\n", 1)[1].split("```", 1)[0]
    proc = subprocess.run(
        [sys.executable, "-W", "error::DeprecationWarning", "-c", block + "\nprint(est.value, est.sigma)\n"],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    value, sigma = map(float, proc.stdout.split()[-2:])
    assert abs(value - 0.3) <= 3 * sigma
