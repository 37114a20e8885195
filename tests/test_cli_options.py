"""The options every command shares (smib_analysis.commands.options): catalogues, --set, --gain, help texts.

The overrides are checked against values derived here from the paper's formulas (the
pre-fault equilibrium voltage V_t for a changed X_L), not against what the code printed.
"""

import cmath
import dataclasses
import json
import math

import pytest

from smib_analysis.commands import COMMAND_MODULES
from smib_analysis.commands import options as O
from smib_analysis.errors import SmibInputError
from helpers import run_cli


# ------------------------------------------------------------------ catalogues shown in --help
def test_help_catalogues_equal_the_registries():
    from smib_analysis.closedloop import MEASUREMENTS
    from smib_analysis.controllers import REGISTRY
    from smib_analysis.engines import METHODS
    from smib_analysis.parameters import TR_READINGS, PlantParameters
    from smib_analysis.scenarios import CASES
    assert O.TR_READING_NAMES == tuple(TR_READINGS)
    assert O.MEASUREMENT_NAMES == tuple(MEASUREMENTS)
    assert O.METHOD_NAMES == tuple(METHODS)
    assert O.CONTROLLER_NAMES == ("open_loop", *REGISTRY)
    assert O.CASE_NAMES == tuple(CASES)
    assert O.PARAMETER_NAMES == tuple(f.name for f in dataclasses.fields(PlantParameters))


_MARKUP = (":mod:", ":func:", ":class:", ":data:", ":meth:", "``")


@pytest.mark.parametrize("command", [None, *COMMAND_MODULES])
def test_help_is_plain_text(command, capsys):
    argv = ["--help"] if command is None else [command, "--help"]
    code, out, err = run_cli(argv, capsys)
    assert code == 0 and out.startswith("usage: smib-analysis")
    for m in _MARKUP:
        assert m not in out, (command, m)


def test_help_lists_allowed_values(capsys):
    _, out, _ = run_cli(["simulate", "--help"], capsys)
    text = " ".join(out.split())
    for value in (*O.CONTROLLER_NAMES, *O.MEASUREMENT_NAMES, *O.METHOD_NAMES, "first", "second", "default,off"):
        assert value in text, value
    assert "examples:" in out and "H=3.5" in text


@pytest.mark.parametrize("command, measurement, limits", [("simulate", True, True), ("cct", True, True),
                                                          ("sweep", True, True), ("linear", True, True),
                                                          ("report", True, True)])
def test_every_command_takes_the_readings(command, measurement, limits, capsys):
    _, out, _ = run_cli([command, "--help"], capsys)
    assert "--tr-reading {first,second}" in out
    assert ("--measurement" in out) is measurement
    assert ("--limits" in out) is limits


# ------------------------------------------------------------------ NAME=VALUE parsing
@pytest.mark.parametrize("text, value", [("H=3.5", 3.5), ("X_L=0.3", 0.3), ("D=-0", 0.0), ("P_m=1e-1", 0.1),
                                         (" H = .5 ", 0.5), ("H=+2.", 2.0)])
def test_assignment_is_a_number(text, value):
    name = text.split("=")[0].strip()
    assert O.parse_assignments([text], "--set") == {name: value}


@pytest.mark.parametrize("text", ["H", "H=", "=3", "H=nan", "H=inf", "H=1_000", "H=2*3", "H=0x10",
                                  "H=__import__('os')", "H=1e999", "3H=1", "H=1;D=2"])
def test_assignment_refuses_anything_but_a_decimal_number(text):
    with pytest.raises(SmibInputError):
        O.parse_assignments([text], "--set")


def test_assignment_refuses_a_name_twice():
    with pytest.raises(SmibInputError, match="twice"):
        O.parse_assignments(["H=3", "H=4"], "--set")


def _vt_equilibrium(X_L, X1=0.3, V=1.0, P_m=1.0, delta=0.4964):
    """V_t at the pre-fault equilibrium (B_L = B_C: no shunt): E from P_m = E V sin(delta)/(X1 + X_L)."""
    E = P_m * (X1 + X_L) / (V * math.sin(delta))
    current = (E * cmath.exp(1j * delta) - V) / (1j * (X1 + X_L))
    return abs(V + 1j * X_L * current)


@pytest.mark.parametrize("x_l", [0.2, 0.3])
def test_set_changes_the_simulated_plant(x_l, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = ["simulate", "--case", "2", "--controller", "open_loop", "--t-end", "3", "--csv", "-"]
    code, out, _ = run_cli(argv + ["--set", f"X_L={x_l}"], capsys)
    assert code == 0 and not (tmp_path / "-").exists()
    header, first = out.splitlines()[:2]
    row = dict(zip(header.split(","), first.split(",")))
    assert float(row["t"]) == 0.0
    assert float(row["V_t"]) == pytest.approx(_vt_equilibrium(x_l), rel=1e-9)


def test_set_and_gain_reach_the_closed_loop():
    import argparse

    from smib_analysis.controllers import BacksteppingLikeGains
    args = argparse.Namespace(sets=["H=3.5"], gains=["c1=5"], tr_reading="first", measurement="oracle",
                              limits="default")
    loop = O.loop_from(args, "backstepping_like")
    assert loop.design_params.H == 3.5 and loop.plant_params.H == 3.5 and loop.design_params.T_r == 0.2
    assert loop.controller.gains == BacksteppingLikeGains(c1=5.0, c2=10.0, c3=10.0)
    assert loop.measurement.name == "oracle" and loop.limits is not None


@pytest.mark.parametrize("argv, what", [
    (["--set", "Q=1"], "--set"),
    (["--set", "H=-1"], "H"),
    (["--set", "T_r=0.1", "--tr-reading", "first"], "T_r"),
    (["--gain", "c9=1"], "c9"),
    (["--gain", "c1=-1"], "c1"),
    (["--controller", "open_loop", "--gain", "c1=1"], "open_loop"),
    (["--controller", "psychic"], "psychic"),
    (["--rtol", "1e-30"], "rtol"),
    (["--plot", "x.jpg"], ".png or .svg"),
    (["--csv", "-", "--json"], "standard output"),
])
def test_bad_overrides_are_one_line_exit_2(argv, what, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(["simulate", "--case", "2", "--t-end", "3", *argv], capsys)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and what in err and "Traceback" not in err


def test_gain_changes_the_run_like_the_api(capsys):
    from smib_analysis.controllers import BacksteppingLikeGains
    from smib_analysis.metrics import result_metrics
    from smib_analysis.simulate import simulate
    code, out, _ = run_cli(["simulate", "--case", "2", "--t-end", "4", "--gain", "c1=5", "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["gains"] == {"c1": 5.0, "c2": 10.0, "c3": 10.0}
    api = result_metrics(simulate("2", "backstepping_like", gains=BacksteppingLikeGains(c1=5.0), t_end=4))
    default = result_metrics(simulate("2", "backstepping_like", t_end=4))
    assert d["metrics"]["delta_max"] == pytest.approx(api["delta_max"], rel=1e-12)
    assert abs(d["metrics"]["delta_max"] - default["delta_max"]) > 1e-4  # the gain did change the run
