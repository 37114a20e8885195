"""Issue 13, item 5: simulate, cct, sweep, linear and report take the same readings, into the same objects.

Independent facts used: the open loop's SVC pole is -1/T_r (1/s) for constant u_r; the
issue's re-derivation found law (16)'s Case 1 CCT censored at the 2 s search bound at
T_r = 0.2 s and 0 at T_r = 0.02 s (measured model, reclosing).
"""

import json

import numpy as np
import pytest

from smib_analysis import cli
from helpers import run_cli


@pytest.mark.parametrize("reading, t_r", [("first", 0.2), ("second", 0.02)])
def test_linear_open_loop_svc_pole_follows_the_reading(reading, t_r, capsys):
    code, out, _ = run_cli(["linear", "--tr-reading", reading, "--json"], capsys)
    ev = np.array(json.loads(out)["open_loop"]["eigenvalues"])
    assert code == 0
    assert np.min(np.abs(ev[:, 0] + 1.0 / t_r) + np.abs(ev[:, 1])) < 1e-9


def test_linear_is_the_pipelines_and_the_measurement_model_does_not_apply(capsys):
    """The three measurement models give the same linearisation at x_e (`linear --measurement` builds each)."""
    from smib_analysis.controllers import available_controllers
    from smib_analysis.parameters import PlantParameters
    from smib_analysis.pipeline import linear_analysis
    code, out, _ = run_cli(["linear", "--tr-reading", "first", "--set", "H=4", "--json"], capsys)
    got = json.loads(out)
    plant = PlantParameters.paper("first").replace(H=4.0)
    ref = {m: linear_analysis(plant, available_controllers(), measurement=m)[0]
           for m in ("measured", "nominal", "oracle")}
    for name, r in ref["measured"].items():
        ev = r.as_dict()["eigenvalues"]
        assert np.allclose(got[name]["eigenvalues"], ev, rtol=1e-12, atol=1e-12)
        for m in ("nominal", "oracle"):
            assert np.allclose(ref[m][name].as_dict()["eigenvalues"], ev, rtol=1e-9, atol=1e-9), (name, m)
    assert run_cli(["linear", "--measurement", "nominal"], capsys)[0] == 0


@pytest.mark.parametrize("reading, cct, censored", [("first", 2.0, True), ("second", 0.0, False)])
def test_cct_follows_the_reading(reading, cct, censored, capsys):
    code, out, _ = run_cli(["cct", "--controller", "backstepping_like", "--tr-reading", reading, "--json",
                            "--quiet"], capsys)
    d = json.loads(out)["backstepping_like"]
    assert code == 0 and d["cct"] == cct and d["censored"] is censored


class _Stop(Exception):
    pass


def _capture(monkeypatch, module, name):
    """Replace a study function by one that records its keyword arguments and stops the command."""
    seen = {}

    def fake(*args, **kw):
        seen.update(kw, args=args)
        raise _Stop
    monkeypatch.setattr(module, name, fake)
    return seen


def test_cct_passes_plant_and_measurement_to_the_study(monkeypatch):
    import smib_analysis.studies.cct as mod
    seen = _capture(monkeypatch, mod, "cct_study")
    with pytest.raises(_Stop):
        cli._run(cli.build_parser().parse_args(["cct", "--tr-reading", "first", "--measurement", "oracle",
                                                "--set", "H=4", "--quiet"]))
    assert seen["params"].T_r == 0.2 and seen["params"].H == 4.0 and seen["measurement"] == "oracle"


@pytest.mark.parametrize("study, module, name, key", [
    ("robustness", "smib_analysis.studies.robustness", "robustness_study", "nominal"),
    ("region", "smib_analysis.studies.region", "region_study", "params")])
def test_sweep_passes_the_plant_to_the_study(study, module, name, key, monkeypatch):
    import importlib
    seen = _capture(monkeypatch, importlib.import_module(module), name)
    with pytest.raises(_Stop):
        cli._run(cli.build_parser().parse_args(["sweep", "--study", study, "--tr-reading", "first", "--set",
                                                "D=0.5", "--quiet"]))
    assert seen[key].T_r == 0.2 and seen[key].D == 0.5


@pytest.mark.parametrize("measurement", ["nominal", "oracle"])
def test_sweep_passes_the_measurement_to_the_robustness_study(measurement, monkeypatch):
    import smib_analysis.studies.robustness as mod
    seen = _capture(monkeypatch, mod, "robustness_study")
    with pytest.raises(_Stop):
        cli._run(cli.build_parser().parse_args(["sweep", "--measurement", measurement, "--quiet"]))
    assert seen["measurement"] == measurement
    with pytest.raises(_Stop):
        cli._run(cli.build_parser().parse_args(["sweep", "--quiet"]))
    assert seen["measurement"] == "measured"


@pytest.mark.parametrize("argv, study, field", [
    (["sweep", "--study", "region", "--measurement", "oracle"], ("region", "region_study"), "measurement"),
    (["sweep", "--study", "region", "--limits"], ("region", "region_study"), "limits"),
    (["sweep", "--limits", "default"], ("robustness", "robustness_study"), "limits"),
    (["cct", "--limits"], ("cct", "cct_study"), "limits")])
def test_what_a_study_cannot_run_is_one_line_and_exit_2_before_the_study(argv, study, field, monkeypatch, capsys):
    import importlib
    seen = _capture(monkeypatch, importlib.import_module(f"smib_analysis.studies.{study[0]}"), study[1])
    code, out, err = run_cli(argv + ["--quiet"], capsys)
    assert code == 2 and seen == {} and out == ""
    line = err.strip()
    assert "\n" not in line and line.startswith(f"smib-analysis: error: --{field} = ") and study[0] in line.lower(), line
    # the default is accepted: the study is called
    ok = [a for a in argv if a not in ("--limits", "default", "--measurement", "oracle")]
    with pytest.raises(_Stop):
        cli._run(cli.build_parser().parse_args(ok + ["--limits", "off", "--measurement", "measured", "--quiet"]))


def test_report_options_go_into_the_report_config(monkeypatch, tmp_path, capsys):
    import smib_analysis.report as report
    from smib_analysis.config import ReportConfig
    seen = {}

    def fake(cfg, out, quiet=False, force=False):
        seen["cfg"] = cfg
        raise _Stop
    monkeypatch.setattr(report, "build_report", fake)
    f = tmp_path / "c.toml"
    f.write_text('tr_reading = "second"\nmeasurement = "nominal"\nstudies = false\n')
    argv = ["report", "--config", str(f), "--tr-reading", "first", "--limits", "off", "--out", str(tmp_path / "r")]
    with pytest.raises(_Stop):
        cli._run(cli.build_parser().parse_args(argv))
    cfg = seen["cfg"]
    assert isinstance(cfg, ReportConfig)
    assert (cfg.tr_reading, cfg.measurement, cfg.limits, cfg.studies) == ("first", "nominal", "off", False)
    with pytest.raises(_Stop):
        cli._run(cli.build_parser().parse_args(["report", "--measurement", "oracle", "--limits",
                                                "--out", str(tmp_path / "r")]))
    assert (seen["cfg"].tr_reading, seen["cfg"].measurement, seen["cfg"].limits) == ("second", "oracle", "default")


def test_simulate_limits_option(capsys):
    code, out, _ = run_cli(["simulate", "--limits", "--json", "--no-explain"], capsys)
    d = json.loads(out)
    assert code == 0 and d["limits"] is not None and d["status"] == "ok"  # the limits complete Case 1
    code, out, _ = run_cli(["simulate", "--limits", "off", "--json", "--no-explain"], capsys)
    assert json.loads(out)["limits"] is None
