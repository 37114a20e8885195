"""The shipped examples: every scenario file through the CLI, every example script in a subprocess.

The scenario files go through :func:`smib_analysis.cli.main` in-process (what the
``smib-analysis`` console script calls; a cold process per run would cost the
symbolic set-up each time); ``python -m smib_analysis`` itself is run in a subprocess.

Each script runs from an empty folder with ``MPLBACKEND=Agg`` and ``SMIB_EXAMPLES_OUT``
pointing there; the test checks the exit code, the files the script says it writes
(valid PNGs, tables with the documented size) and the numbers it prints.  The scripts
also assert their own claims (poles placed, DC gain, equal-area CCT), so a wrong
claim fails them.
"""

from __future__ import annotations

import ast
import csv
import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from smib_analysis import __version__
from smib_analysis.cli import main as cli_main
from smib_analysis.closedloop import STATUSES
from smib_analysis.scenarios import load_scenario

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
SCENARIOS = sorted((EXAMPLES / "scenarios").glob("*.toml"))
SCRIPTS = sorted(EXAMPLES.glob("plot_*.py"))
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _env(out: Path) -> dict:
    env = dict(os.environ, MPLBACKEND="Agg", SMIB_EXAMPLES_OUT=str(out))
    env.pop("DISPLAY", None)
    return env


def _run(args, cwd, timeout=300):
    return subprocess.run([sys.executable, *args], cwd=cwd, env=_env(Path(cwd)), capture_output=True,
                          text=True, timeout=timeout)


def _cli(args, cwd):
    return _run(["-m", "smib_analysis", *args], cwd)


def _assert_png(path: Path):
    assert path.is_file(), f"{path.name} was not written"
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC, f"{path.name} is not a PNG"
    assert len(data) > 10_000, f"{path.name} is suspiciously small ({len(data)} bytes)"


# ------------------------------------------------------------------ the package entry point
def test_python_dash_m_runs_the_cli(tmp_path):
    proc = _cli(["--version"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"smib-analysis {__version__}"


def test_python_dash_m_bad_input_is_one_line_exit_2(tmp_path):
    proc = _cli(["simulate", "--case", "7"], tmp_path)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr


# ------------------------------------------------------------------ scenario files
def test_the_three_scenario_kinds_ship():
    kinds = {p.stem: [e.kind for e in load_scenario(p).events] for p in SCENARIOS}
    assert kinds == {"fault": ["fault", "open_line", "reclose"], "pm_step": ["set_pm"],
                     "line_trip": ["open_line"]}
    assert load_scenario(EXAMPLES / "scenarios" / "pm_step.toml").events[0].option("factor") == 1.1


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_scenario_file_runs_through_the_cli_default_controller(path, capsys):
    # the command the file's header and the README give (in-process: the console script calls cli.main)
    assert cli_main(["simulate", "--scenario", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["case"] == load_scenario(path).name
    assert out["controller"] == "backstepping_like"
    assert out["status"] in STATUSES


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_scenario_file_under_lqr_settles_where_physics_says(path, tmp_path, capsys):
    sc = load_scenario(path)
    csv_path = tmp_path / "run.csv"
    assert cli_main(["simulate", "--scenario", str(path), "--controller", "lqr", "--csv", str(csv_path),
                     "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "ok", out["message"]
    with open(csv_path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert math.isclose(float(rows[-1]["t"]), sc.t_end, abs_tol=0.011)
    # at the final equilibrium the machine delivers what the turbine gives: P_E = factor * P_m (1.0 pu)
    factor = 1.0
    for ev in sc.events:
        if ev.kind == "set_pm":
            factor = ev.option("factor")
    assert float(rows[-1]["P_E"]) == pytest.approx(factor * 1.0, abs=2e-3)
    # no reclosing in the line trip: the last segment is the one-line network from 0.5 s on
    if path.stem == "line_trip":
        assert {int(r["segment"]) for r in rows} == {0, 1}
        assert float(rows[-1]["delta"]) > float(rows[0]["delta"])  # a weaker network needs a larger angle


# ------------------------------------------------------------------ example scripts
def test_at_least_five_examples_in_gallery_format():
    assert len(SCRIPTS) >= 5
    for script in SCRIPTS:
        doc = ast.get_docstring(ast.parse(script.read_text(encoding="utf-8")), clean=True)
        assert doc, f"{script.name}: no docstring header"
        title, underline = doc.splitlines()[:2]
        assert underline == "=" * len(title), f"{script.name}: the header's first line must be an '=' title"


def _run_script(name: str, tmp_path: Path) -> str:
    proc = _run([str(EXAMPLES / name)], tmp_path)
    assert proc.returncode == 0, f"{name} failed:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


def test_example_control_interop(tmp_path):
    out = _run_script("plot_control_interop.py", tmp_path)
    for name in ("interop_step.png", "interop_bode.png"):
        _assert_png(tmp_path / name)
    assert "['delta', 'omega_dev', 'P_E', 'V_t']" in out
    gains = re.findall(r"P_E ([0-9.]+) pu/pu", out)
    assert len(gains) == 2 and all(float(g) == pytest.approx(1.0, abs=1e-6) for g in gains)


def test_example_custom_controller(tmp_path):
    out = _run_script("plot_custom_controller.py", tmp_path)
    _assert_png(tmp_path / "custom_controller.png")
    poles = re.search(r"closed-loop poles \(1/s\): \[([^\]]*)\]", out).group(1).split()
    assert sorted(float(p) for p in poles) == pytest.approx([-20.0, -8.0, -6.0, -4.0], abs=1e-6)
    assert re.search(r"Pole placement \(example\): status ok", out)
    assert re.search(r"Backstepping-like \(16\): status ok", out)


def test_example_custom_scenario(tmp_path):
    out = _run_script("plot_custom_scenario.py", tmp_path)
    _assert_png(tmp_path / "custom_scenario.png")
    sc = load_scenario(tmp_path / "far_fault_then_load.toml")
    assert [e.kind for e in sc.events] == ["fault", "open_line", "set_pm"]
    assert "case far-fault-then-load | LQR" in out  # the CLI run inside the script
    for shipped in SCENARIOS:
        assert shipped.name in out


@pytest.mark.slow
def test_example_robustness(tmp_path):
    out = _run_script("plot_robustness.py", tmp_path)
    _assert_png(tmp_path / "robustness.png")
    with open(tmp_path / "robustness.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 16 * 3 * 2  # draws x controllers x cases
    assert {r["controller"] for r in rows} == {"open_loop", "lqr", "backstepping_like"}
    for ctrl in ("open_loop", "lqr", "backstepping_like"):
        for case in ("1", "2"):
            sub = [r for r in rows if r["controller"] == ctrl and r["case"] == case]
            frac = sum(r["stable"] == "True" for r in sub) / len(sub)
            printed = re.search(rf"^{ctrl}\s.*Case {case}:\s+(\d+)%", out, re.M).group(1)
            assert round(100 * frac) == int(printed)


@pytest.mark.slow
def test_example_cct_comparison(tmp_path):
    out = _run_script("plot_cct_comparison.py", tmp_path)
    _assert_png(tmp_path / "cct.png")
    data = json.loads((tmp_path / "cct.json").read_text())
    rows = data["rows"]
    assert len(rows) == 3 * 2 * 2  # controllers x locations x reclosing
    assert {r["controller"] for r in rows} == {"open_loop", "lqr", "conventional"}
    assert all(0.0 <= r["cct"] <= 2.0 for r in rows)
    assert "equal-area CCT" in out


def test_example_rich_display(tmp_path):
    out = _run_script("plot_rich_display.py", tmp_path)
    assert "SimulationResult('2', 'backstepping_like'" in out
    n_modes = int(re.search(r"^(\d+) modes;", out, re.M).group(1))
    assert n_modes >= 2
    counts = re.search(r"^(\d+) claims: (.*)$", out, re.M)
    assert int(counts.group(1)) == sum(int(x) for x in re.findall(r" (\d+)(?:,|$)", counts.group(2)))
