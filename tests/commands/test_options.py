"""The options every command shares (smib_analysis.commands.options): catalogues, --set, --gain, help texts, the
system, a study's limits, a user's controller (--controller SPEC on every command, the config).

The overrides are checked against values derived here from the paper's formulas (the
pre-fault equilibrium voltage V_t for a changed X_L), not against what the code printed."""

from __future__ import annotations

import cmath
import dataclasses
import json
import math
import os
import pathlib

import pytest

from smib_analysis import cli
from smib_analysis.commands import COMMAND_MODULES, options as O
from smib_analysis.config import ReportConfig, config_from_dict, load_config, to_toml
from smib_analysis.controllers import load_controller
from smib_analysis.errors import SmibInputError
from tests.helpers import StopCommand, capture_call, run_cli
from tests.user_helpers import EXAMPLES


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


@pytest.mark.parametrize("argv,needle", [
    (["linear", "--system", "nine-bus"], "--system"),
    (["powerflow", "--system", "two-area", "--svc-bus", "11"], "--svc-bus = 11"),
    (["powerflow", "--system", "two-area", "--svc-bus", "1"], "other than the slack bus"),
    (["linear", "--system", "two-area", "--set", "H=3"], "--set"),
    (["linear", "--svc-bus", "7"], "only with --system two-area"),
    (["linear", "--case-source", "andes"], "only with --system two-area"),
    (["powerflow", "--system", "smib"], "--system"),
])
def test_bad_system_input_is_one_line_exit_2(capsys, argv, needle):
    code, out, err = run_cli(argv, capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and needle in err and "Traceback" not in err


@pytest.mark.parametrize("argv, study, field", [
    (["sweep", "--study", "region", "--measurement", "oracle"], ("region", "region_study"), "measurement"),
    (["sweep", "--study", "region", "--limits"], ("region", "region_study"), "limits"),
    (["sweep", "--limits", "default"], ("robustness", "robustness_study"), "limits"),
    (["cct", "--limits"], ("cct", "cct_study"), "limits")])
def test_what_a_study_cannot_run_is_one_line_and_exit_2_before_the_study(argv, study, field, monkeypatch, capsys):
    import importlib
    seen = capture_call(monkeypatch, importlib.import_module(f"smib_analysis.studies.{study[0]}"), study[1])
    code, out, err = run_cli(argv + ["--quiet"], capsys)
    assert code == 2 and seen == {} and out == ""
    line = err.strip()
    assert "\n" not in line and line.startswith(f"smib-analysis: error: --{field} = ") and study[0] in line.lower(), line
    # the default is accepted: the study is called
    ok = [a for a in argv if a not in ("--limits", "default", "--measurement", "oracle")]
    with pytest.raises(StopCommand):
        cli._run(cli.build_parser().parse_args(ok + ["--limits", "off", "--measurement", "measured", "--quiet"]))

PSS = f"{EXAMPLES}/pss_avr.py:PssAvr"

POLES = f"{EXAMPLES}/pole_placement.py:PolePlacement"


# ------------------------------------------------------------------ --controller SPEC on the commands
def test_simulate_linear_and_sweep_take_a_spec(capsys):
    code, out, err = run_cli(["simulate", "--case", "2", "--controller", PSS, "--no-explain"], capsys)
    assert code == 0 and "Nonlinear PSS + AVR (example)" in out
    code, out, err = run_cli(["linear", "--controller", POLES, "--controller", "lqr", "--json"], capsys)
    assert code == 0
    data = json.loads(out)
    assert set(data) == {"open_loop", "pole_placement", "lqr"}
    assert sorted(round(z[0], 6) for z in data["pole_placement"]["eigenvalues"]) == [-20.0, -5.0, -3.0, -2.0]
    code, out, err = run_cli(["sweep", "--study", "region", "--n", "2", "--controller", PSS, "--executor", "serial",
                              "--json"], capsys)
    assert code == 0 and set(json.loads(out)["area_fraction"]) == {"pss_avr"}


@pytest.mark.slow
def test_cct_and_verify_take_a_spec(capsys):
    code, out, err = run_cli(["cct", "--controller", POLES, "--executor", "serial", "--json", "--quiet"], capsys)
    assert code == 0 and "pole_placement" in json.loads(out)
    code, out, err = run_cli(["verify", "--controller", POLES, "--json", "-", "--quiet"], capsys)
    assert code == 0
    mine = [r for r in json.loads(out)["lyapunov"] if r["controller"] == "pole_placement"]
    assert [r["verdict"] for r in mine] == ["consistent"] * 3


@pytest.mark.parametrize("argv", [["simulate", "--controller"], ["linear", "--controller"], ["verify", "--controller"],
                                  ["list", "--controller"], ["report", "--controller"], ["cct", "--controller"],
                                  ["sweep", "--controller"]])
@pytest.mark.parametrize("bad", ["no/such/file.py:Law", "examples/controllers/pss_avr.py:NoSuchClass", "x:y:z",
                                 "__import__('os').getcwd()"])
def test_a_bad_spec_is_one_line_exit_2(argv, bad, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(pathlib.Path(EXAMPLES).parents[1])
    extra = ["--out", str(tmp_path / "r")] if argv[0] == "report" else []
    code, out, err = run_cli(argv + [bad] + extra, capsys)
    assert code == 2, (argv, bad, err)
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "r").exists()


def test_report_takes_only_user_controllers(capsys, tmp_path):
    code, out, err = run_cli(["report", "--controller", "lqr", "--out", str(tmp_path / "r")], capsys)
    assert code == 2 and "report config" in err


# ------------------------------------------------------------------ the report config
def test_user_controllers_never_come_from_a_file(tmp_path):
    load_controller(PSS)
    with pytest.raises(SmibInputError, match="command line"):
        config_from_dict({"user_controllers": ["pss_avr"]})
    (tmp_path / "c.toml").write_text(f'controllers = ["{PSS}"]\n')
    with pytest.raises(SmibInputError, match="controllers"):
        load_config(tmp_path / "c.toml")
    (tmp_path / "d.toml").write_text('controllers = ["pss_avr"]\n')  # not even the name of a loaded one
    with pytest.raises(SmibInputError, match="controllers"):
        load_config(tmp_path / "d.toml")


def test_user_controllers_join_every_list_and_config_toml_keeps_registry_names(tmp_path):
    load_controller(PSS)
    with pytest.raises(SmibInputError, match="loaded in this process"):
        ReportConfig(user_controllers=("never_loaded_law",))
    cfg = ReportConfig(user_controllers=("pss_avr",), paper_controllers=("backstepping_like",)).resolved()
    assert cfg.controllers[-1] == "pss_avr" and cfg.paper_controllers == ("backstepping_like", "pss_avr")
    assert cfg.studies_controllers == ("open_loop", "backstepping_like", "pss_avr")
    assert cfg.resolved() == cfg  # idempotent
    text = to_toml(cfg)
    assert f"#   --controller {os.path.realpath(PSS.split(':')[0])}:PssAvr" in text
    body = "\n".join(line for line in text.splitlines() if not line.startswith("#"))
    assert "pss_avr" not in body
    (tmp_path / "config.toml").write_text(text)
    again = load_config(tmp_path / "config.toml")
    assert again.user_controllers == () and "pss_avr" not in again.resolved().controllers


def test_report_judges_its_folder_before_importing_the_controller(tmp_path, capsys):
    """A refused --out is one error line, and the user's file is not even imported (it would leave a mark)."""
    mark = tmp_path / "imported"
    ctrl = tmp_path / "marking.py"
    ctrl.write_text(f"open({str(mark)!r}, 'w').close()\n")
    out = tmp_path / "busy"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n")
    code, _, err = run_cli(["report", "--controller", f"{ctrl}:Law", "--out", str(out)], capsys)
    assert code == 2 and "out" in err and len(err.strip().splitlines()) == 1
    assert not mark.exists() and sorted(p.name for p in out.iterdir()) == ["notes.txt"]


def test_list_takes_registry_names_and_specs(capsys):
    code, out, err = run_cli(["list", "--controller", "lqr", "--controller", POLES, "--json"], capsys)
    assert code == 0
    assert [c["name"] for c in json.loads(out)["user_controllers"]][:1] == ["pole_placement"]
