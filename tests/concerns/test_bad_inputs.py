"""Every bad user input raises SmibInputError naming the field, the value and the allowed range.

Python API (parameters, gains, controllers, scenarios, simulate options, network stages), TOML
scenario files and the CLI (exit code 2, exactly one stderr line, no traceback).
"""

import math

import pytest

from smib_analysis.controllers import BacksteppingLikeGains, get_controller
from smib_analysis.errors import SmibInputError
from smib_analysis.network import fault, stage
from smib_analysis.parameters import PlantParameters
from smib_analysis.fileio import atomic_write
from smib_analysis.scenarios import Event, Scenario, get_case, load_scenario, scenario_from_dict
from smib_analysis.simulate import Limits, simulate
from tests.helpers import run_cli

NAN, INF = float("nan"), float("inf")
POS = "(0.0, inf)"       # what check_real prints for an open positive range
NONNEG = "[0.0, inf)"
P = PlantParameters


def _ev(**kw):
    return {"scenario": {}, "event": [dict(kw)]}


# (id, callable, field named in the message, text of the allowed range in the message)
API_CASES = [
    # plant parameters
    ("X_d_prime zero", lambda: P(X_d_prime=0.0), "X_d_prime", POS),
    ("X_L negative", lambda: P(X_L=-0.2), "X_L", POS),
    ("X_T negative", lambda: P(X_T=-0.1), "X_T", NONNEG),
    ("X_d zero", lambda: P(X_d=0.0), "X_d", POS),
    ("X_d below X'_d", lambda: P(X_d=0.15), "X_d", "X_d > X_d_prime"),
    ("H zero", lambda: P(H=0.0), "H", POS),
    ("H negative", lambda: P(H=-5.0), "H", POS),
    ("H string", lambda: P(H="5"), "H", POS),
    ("T'_0 zero", lambda: P(T_d0=0.0), "T_d0", POS),
    ("T'_0 negative", lambda: P(T_d0=-4.0), "T_d0", POS),
    ("T_r zero", lambda: P(T_r=0.0), "T_r", POS),
    ("delta_e zero", lambda: P(delta_e=0.0), "delta_e", "(0.0, 1.57"),
    ("delta_e pi/2", lambda: P(delta_e=math.pi / 2), "delta_e", "(0.0, 1.57"),
    ("delta_e 2", lambda: P(delta_e=2.0), "delta_e", "(0.0, 1.57"),
    ("P_m nan", lambda: P(P_m=NAN), "P_m", POS),
    ("V_inf inf", lambda: P(V_inf=INF), "V_inf", POS),
    ("D negative", lambda: P(D=-0.1), "D", NONNEG),
    ("D bool", lambda: P(D=True), "D", NONNEG),
    ("f string code", lambda: P(f="__import__('os')"), "f", POS),
    ("B_C negative", lambda: P(B_C=-0.3), "B_C", NONNEG),
    ("replace unknown field", lambda: P().replace(X_q=1.0), "parameter", "one of f, D, H"),
    ("tr_reading unknown", lambda: P.paper("third"), "tr_reading", "'first', 'second'"),
    ("paper T_r twice", lambda: P.paper("first", T_r=0.1), "T_r", "not both tr_reading and T_r"),
    # gains and controllers
    ("gain zero", lambda: BacksteppingLikeGains(c1=0.0), "c1", POS),
    ("gain negative", lambda: BacksteppingLikeGains(c2=-10.0), "c2", POS),
    ("gain nan", lambda: BacksteppingLikeGains(c3=NAN), "c3", POS),
    ("gain inf", lambda: BacksteppingLikeGains(c1=INF), "c1", POS),
    ("gain string", lambda: BacksteppingLikeGains(c1="10"), "c1", POS),
    ("controller unknown", lambda: get_controller("sliding_mode"), "controller", "'backstepping_like'"),
    ("controller gains tuple", lambda: get_controller("backstepping_like", (1.0, 2.0, 3.0)), "gains",
     "BacksteppingLikeGains"),
    # events and scenarios
    ("events out of order", lambda: Scenario("s", (Event(1.0, "open_line"), Event(0.5, "reclose"))),
     "event[1].t", "later than the previous event"),
    ("events overlapping", lambda: Scenario("s", (Event(0.5, "fault"), Event(0.5, "open_line"))),
     "event[1].t", "later than the previous event"),
    ("event after t_end", lambda: Scenario("s", (Event(5.0, "fault"),), t_end=2.0), "event[0].t",
     "before t_end"),
    ("reclose a healthy line", lambda: Scenario("s", (Event(0.5, "reclose"),)), "event[0].kind",
     "line_open"),
    ("fault twice", lambda: Scenario("s", (Event(0.5, "fault"), Event(0.6, "fault"))), "event[1].kind",
     "healthy"),
    ("fault location 1.5", lambda: Event(0.5, "fault", (("location", 1.5),)), "location", "[0.0, 1.0]"),
    ("fault location -0.1", lambda: Event(0.5, "fault", (("location", -0.1),)), "location", "[0.0, 1.0]"),
    ("fault reactance negative", lambda: Event(0.5, "fault", (("reactance", -0.01),)), "reactance", NONNEG),
    ("event kind unknown", lambda: Event(0.5, "lightning"), "event.kind", "'fault', 'open_line'"),
    ("event option unknown", lambda: Event(0.5, "open_line", (("location", 0.5),)), "event.location",
     "allowed: none"),
    ("event t negative", lambda: Event(-1.0, "open_line"), "event.t", NONNEG),
    ("event t nan", lambda: Event(NAN, "open_line"), "event.t", NONNEG),
    ("set_pm factor zero", lambda: Event(0.5, "set_pm", (("factor", 0.0),)), "event.factor", POS),
    ("scenario t_end zero", lambda: Scenario("s", (), 0.0), "t_end", POS),
    ("case 3", lambda: get_case("3"), "case", "'1', '2'"),
    ("case t_end negative", lambda: get_case("1", t_end=-1.0), "t_end", POS),
    ("network fault location", lambda: fault(P(), 2.0), "location", "[0.0, 1.0]"),
    ("network stage unknown", lambda: stage("islanded", P()), "stage", "'prefault'"),
    # simulate options
    ("measurement unknown", lambda: simulate("1", "backstepping_like", measurement="perfect"), "measurement",
     "'measured', 'nominal', 'oracle'"),
    ("method unknown", lambda: simulate("1", None, method="Euler"), "method", "'LSODA'"),
    ("rtol zero", lambda: simulate("1", None, rtol=0.0), "rtol", "[2.22"),
    ("rtol nan", lambda: simulate("1", None, rtol=NAN), "rtol", "[2.22"),
    ("rtol below floor", lambda: simulate("1", None, rtol=1e-18), "rtol", "[2.22"),
    ("atol negative", lambda: simulate("1", None, atol=-1e-9), "atol", POS),
    ("dt_out zero", lambda: simulate("1", None, dt_out=0.0), "dt_out", "(0.0, 10.0]"),
    ("dt_out above t_end", lambda: simulate("1", None, dt_out=20.0), "dt_out", "(0.0, 10.0]"),
    ("t_end string", lambda: simulate("1", None, t_end="10"), "t_end", POS),
    ("t_end inf", lambda: simulate("1", None, t_end=INF), "t_end", POS),
    ("scenario int", lambda: simulate(3, None), "scenario", "a Scenario or a case name"),
    ("params dict", lambda: simulate("1", None, params={"H": 5.0}), "params", "a PlantParameters"),
    ("controller object", lambda: simulate("1", object()), "controller", "a registered name"),
    ("controller name unknown", lambda: simulate("1", "pid"), "controller", "'open_loop'"),
    ("gains wrong type", lambda: simulate("1", "backstepping_like", gains={"c1": 1.0}), "gains",
     "BacksteppingLikeGains"),
    ("limits string", lambda: simulate("1", None, limits="yes"), "limits", "None, False, True or a Limits"),
    ("limits reversed", lambda: Limits(2.0, 1.0, 0.0, 1.0), "limits.uf_max", "> uf_min"),
    ("limits nan", lambda: Limits(NAN, 1.0, 0.0, 1.0), "limits.uf_min", "(-inf, inf)"),
    ("limits exclude equilibrium", lambda: simulate("1", None, limits=Limits(0.0, 1.0, 0.0, 1.0)), "limits",
     "containing the equilibrium"),
    # scenario data (as parsed from TOML)
    ("toml unknown top key", lambda: scenario_from_dict({"scenario": {}, "event": [], "faults": []}), "key",
     "[scenario], [[event]]"),
    ("toml missing [scenario]", lambda: scenario_from_dict({"event": []}), "section", "present"),
    ("toml missing [[event]]", lambda: scenario_from_dict({"scenario": {}}), "section", "present"),
    ("toml unknown scenario key", lambda: scenario_from_dict({"scenario": {"tend": 3.0}, "event": []}), "key",
     "description, name, t_end"),
    ("toml t_end string", lambda: scenario_from_dict({"scenario": {"t_end": "3"}, "event": []}),
     "scenario.t_end", POS),
    ("toml scenario not a table", lambda: scenario_from_dict({"scenario": [1], "event": []}), "scenario",
     "a table"),
    ("toml name not a string", lambda: scenario_from_dict({"scenario": {"name": 3}, "event": []}),
     "scenario.name", "a string"),
    ("toml event not an array", lambda: scenario_from_dict({"scenario": {}, "event": {"t": 1.0}}), "event",
     "an array of tables"),
    ("toml event missing t", lambda: scenario_from_dict(_ev(kind="fault")), "event[0].t", "present"),
    ("toml event missing kind", lambda: scenario_from_dict(_ev(t=1.0)), "event[0].kind", "present"),
    ("toml event kind int", lambda: scenario_from_dict(_ev(t=1.0, kind=3)), "event[0].kind", "'fault'"),
    ("toml event unknown key", lambda: scenario_from_dict(_ev(t=1.0, kind="fault", where=0.5)),
     "event[0].where", "'location', 'reactance'"),
    ("toml location string", lambda: scenario_from_dict(_ev(t=1.0, kind="fault", location="0.5")),
     "event[0].location", "[0.0, 1.0]"),
    ("toml t bool", lambda: scenario_from_dict(_ev(t=True, kind="open_line")), "event[0].t", NONNEG),
    # the two-area system: gains per machine, an SVC law without an SVC
    ("two-area law (16) gains of the wrong count", lambda: _two_area_spec("decentralised-16",
                                                                          gains=(BacksteppingLikeGains(),) * 3),
     "gains", "one per machine"),
    ("two-area svc law without an svc", lambda: _two_area_spec("decentralised-16", svc_bus="none"), "controller",
     "without an SVC input"),
    ("two-area SMIB law", lambda: _two_area_spec("backstepping_like"), "controller", "an SMIB law"),
    ("two-area B_C without an svc", lambda: _two_area_spec(None, svc_bus="none", B_C=0.3), "B_C", "no SVC"),
    # output files
    ("output path is a folder", lambda: atomic_write("/", "x"), "output file", "existing folder"),
    ("output folder missing", lambda: atomic_write("/nonexistent-dir-smib/x.csv", "x"), "output file",
     "existing folder"),
]


def _two_area_spec(controller, gains=None, **system_options):
    from smib_analysis.spec import LoopSpec
    return LoopSpec(controller, gains=gains, system="two-area", system_options=system_options).build()


@pytest.mark.parametrize("call, field, allowed", [c[1:] for c in API_CASES], ids=[c[0] for c in API_CASES])
def test_bad_api_input_names_field_value_and_range(call, field, allowed):
    with pytest.raises(SmibInputError) as info:
        call()
    exc = info.value
    msg = str(exc)
    assert isinstance(exc, ValueError)
    assert field in exc.field and field in msg
    assert allowed in exc.allowed and allowed in msg
    assert "allowed" in msg and repr(exc.value) in msg


def test_table_is_large_enough():
    assert len(API_CASES) >= 30


# ------------------------------------------------------------------ TOML files
GOOD_EVENTS = '[[event]]\nt = 0.5\nkind = "fault"\n'
TOML_CASES = [
    ("unknown top-level key", '[scenario]\nname = "x"\n[extra]\na = 1\n' + GOOD_EVENTS, "key", "[scenario]"),
    ("missing [scenario]", GOOD_EVENTS, "section", "present"),
    ("missing [[event]]", '[scenario]\nname = "x"\n', "section", "present"),
    ("unknown [scenario] key", '[scenario]\nhorizon = 3.0\n' + GOOD_EVENTS, "key", "t_end"),
    ("t_end wrong type", '[scenario]\nt_end = "3.0"\n' + GOOD_EVENTS, "scenario.t_end", POS),
    ("t_end negative", '[scenario]\nt_end = -3.0\n' + GOOD_EVENTS, "scenario.t_end", POS),
    ("t_end nan", '[scenario]\nt_end = nan\n' + GOOD_EVENTS, "scenario.t_end", POS),
    ("event t wrong type", '[scenario]\n[[event]]\nt = "0.5"\nkind = "fault"\n', "event[0].t", NONNEG),
    ("event t inf", '[scenario]\n[[event]]\nt = inf\nkind = "fault"\n', "event[0].t", NONNEG),
    ("location out of range", '[scenario]\n[[event]]\nt = 0.5\nkind = "fault"\nlocation = 1.2\n',
     "event[0].location", "[0.0, 1.0]"),
    ("unknown event key", '[scenario]\n[[event]]\nt = 0.5\nkind = "fault"\nduration = 0.1\n',
     "event[0].duration", "location"),
    ("events out of order", '[scenario]\n' + '[[event]]\nt = 1.0\nkind = "fault"\n'
     '[[event]]\nt = 0.5\nkind = "open_line"\n', "event[1].t", "later than the previous"),
    ("name wrong type", '[scenario]\nname = 1\n' + GOOD_EVENTS, "scenario.name", "a string"),
    ("invalid TOML", '[scenario\nname = "x"\n', "scenario file", "valid TOML"),
]


@pytest.mark.parametrize("text, field, allowed", [c[1:] for c in TOML_CASES], ids=[c[0] for c in TOML_CASES])
def test_bad_toml_file(tmp_path, text, field, allowed):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(SmibInputError) as info:
        load_scenario(path)
    assert field in info.value.field and allowed in info.value.allowed
    assert field in str(info.value) and allowed in str(info.value)


def test_missing_toml_file(tmp_path):
    with pytest.raises(SmibInputError, match="scenario file.*readable file"):
        load_scenario(tmp_path / "none.toml")


# ------------------------------------------------------------------------ CLI


CLI_CASES = [
    ("t-end negative", ["simulate", "--t-end", "-1"], "--t-end", POS),
    ("t-end zero", ["simulate", "--t-end", "0"], "--t-end", POS),
    ("t-end nan", ["simulate", "--t-end", "nan"], "--t-end", POS),
    ("t-end inf", ["simulate", "--t-end", "inf"], "--t-end", POS),
    ("t-end not a number", ["simulate", "--t-end", "ten"], "--t-end", "invalid float value"),
    ("t-end before the events", ["simulate", "--t-end", "0.7"], "event[1].t", "before t_end"),
    ("case 3", ["simulate", "--case", "3"], "case", "'1', '2'"),
    ("case empty", ["simulate", "--case", ""], "case", "'1', '2'"),
    ("case and scenario", ["simulate", "--case", "1", "--scenario", "x.toml"], "--scenario",
     "not allowed with argument --case"),
    ("controller unknown", ["simulate", "--controller", "pid"], "controller", "'open_loop'"),
    ("measurement unknown", ["simulate", "--measurement", "exact"], "measurement", "'measured'"),
    ("scenario missing", ["simulate", "--scenario", "/nonexistent-smib/s.toml"], "scenario file",
     "readable file"),
    ("csv into a missing folder", ["simulate", "--case", "2", "--t-end", "3", "--controller", "open_loop",
                                   "--csv", "/nonexistent-smib/out.csv"], "output file", "existing folder"),
    ("unknown option", ["simulate", "--speed", "2"], "unrecognized arguments", "--speed"),
    ("tr-reading unknown", ["linear", "--tr-reading", "third"], "--tr-reading", "'first', 'second'"),
    ("cct lambda above 1", ["cct", "--lambda", "1.5"], "lambda", "[0.0, 1.0]"),
    ("cct P_m negative", ["cct", "--pm", "-1"], "pm", POS),
    ("cct controller unknown", ["cct", "--controller", "pid"], "controller", "'open_loop'"),
    ("sweep study unknown", ["sweep", "--study", "montecarlo"], "study", "'robustness', 'region'"),
    ("sweep n zero", ["sweep", "--n", "0"], "n", POS),
    ("sweep n not an integer", ["sweep", "--n", "2.5"], "--n", "invalid int value"),
    ("sweep spread 2", ["sweep", "--spread", "2"], "spread", "[0.0, 1.0)"),
    ("sweep seed negative", ["sweep", "--seed", "-1", "--n", "1", "--quiet"], "seed", "non-negative integer"),
    ("report config missing", ["report", "--config", "/nonexistent-smib/c.toml"], "config file", "readable file"),
    ("report out unwritable", ["report", "--out", "/proc/smib-report", "--quiet"], "out", "can be created and written"),
    ("verify extra argument", ["verify", "--fast"], "unrecognized arguments", "--fast"),
    ("two-area: an SMIB user law", ["simulate", "--system", "two-area", "--controller",
                                    "examples/controllers/pss_avr.py:PssAvr"], "controller",
     "declared for system 'smib'"),
    ("smib: a two-area user law", ["simulate", "--case", "1", "--controller",
                                   "examples/controllers/two_area_avr.py:TwoAreaAvr"], "two_area_avr",
     "a controller declared for system 'smib'"),
    ("two-area: a user law with an SVC input without an SVC",
     ["linear", "--system", "two-area", "--svc-bus", "none", "--controller",
      "examples/controllers/two_area_avr.py:TwoAreaAvr"], "controller", "without an SVC input"),
    ("two-area: law (16) without an SVC", ["cct", "--system", "two-area", "--svc-bus", "none", "--controller",
                                           "decentralised-16"], "controller", "without an SVC input"),
    ("two-area: svc-bus not a bus", ["linear", "--system", "two-area", "--svc-bus", "nine"], "--svc-bus", "'none'"),
    ("unknown command", ["explode"], "COMMAND", "invalid choice"),
    ("no command", [], "required", "COMMAND"),
]


@pytest.mark.parametrize("argv, field, allowed", [c[1:] for c in CLI_CASES], ids=[c[0] for c in CLI_CASES])
def test_bad_cli_input_exit_2_one_line(argv, field, allowed, capsys):
    code, out, err = run_cli(argv, capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("smib-analysis: error: ")
    assert "Traceback" not in err and "Traceback" not in out
    assert field in lines[0] and allowed in lines[0]


@pytest.mark.parametrize("text, field, allowed", [c[1:] for c in TOML_CASES[:6]], ids=[c[0] for c in TOML_CASES[:6]])
def test_bad_toml_through_cli(tmp_path, capsys, text, field, allowed):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    code, out, err = run_cli(["simulate", "--scenario", str(path)], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert field in err and allowed in err


def test_every_registered_command_rejects_an_unknown_option(capsys):
    from smib_analysis.commands import COMMAND_MODULES
    for name in COMMAND_MODULES:
        code, out, err = run_cli([name, "--no-such-option-xyz"], capsys)
        assert code == 2, name
        assert len(err.strip().splitlines()) == 1 and "--no-such-option-xyz" in err, (name, err)


def test_cli_subprocess_bad_value_has_no_traceback():
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-m", "smib_analysis.cli", "simulate", "--t-end", "-1"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        "smib-analysis: error: --t-end = -1.0 is invalid: allowed a finite real in (0.0, inf)"]
