"""``smib-analysis sweep``: the plant and the measurement model reach the study."""

import pytest

from smib_analysis import cli
from tests.helpers import StopCommand, capture_call


@pytest.mark.parametrize("study, module, name, key", [
    ("robustness", "smib_analysis.studies.robustness", "robustness_study", "nominal"),
    ("region", "smib_analysis.studies.region", "region_study", "params")])
def test_sweep_passes_the_plant_to_the_study(study, module, name, key, monkeypatch):
    import importlib
    seen = capture_call(monkeypatch, importlib.import_module(module), name)
    with pytest.raises(StopCommand):
        cli._run(cli.build_parser().parse_args(["sweep", "--study", study, "--tr-reading", "first", "--set",
                                                "D=0.5", "--quiet"]))
    assert seen[key].T_r == 0.2 and seen[key].D == 0.5


@pytest.mark.parametrize("measurement", ["nominal", "oracle"])
def test_sweep_passes_the_measurement_to_the_robustness_study(measurement, monkeypatch):
    import smib_analysis.studies.robustness as mod
    seen = capture_call(monkeypatch, mod, "robustness_study")
    with pytest.raises(StopCommand):
        cli._run(cli.build_parser().parse_args(["sweep", "--measurement", measurement, "--quiet"]))
    assert seen["measurement"] == measurement
    with pytest.raises(StopCommand):
        cli._run(cli.build_parser().parse_args(["sweep", "--quiet"]))
    assert seen["measurement"] == "measured"
