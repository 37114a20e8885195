"""``smib-analysis cct``: the readings reach the study; a CCT that does not exist is said in words.

Independent fact used: the issue's re-derivation found law (16)'s Case 1 CCT censored at the 2 s search bound
at T_r = 0.2 s and 0 at T_r = 0.02 s (measured model, reclosing)."""

import json

import pytest

from smib_analysis import cli
from tests.helpers import StopCommand, capture_call, run_cli


def test_cct_unstable_at_every_clearing_time_is_said_in_words(capsys):
    code, out, _ = run_cli(["cct", "--controller", "backstepping_like", "--quiet"], capsys)
    assert code == 0
    assert "unstable at every clearing time tried (≥ 1 ms)" in out and "CCT 0.000" not in out


@pytest.mark.parametrize("reading, cct, censored", [("first", 2.0, True), ("second", 0.0, False)])
def test_cct_follows_the_reading(reading, cct, censored, capsys):
    code, out, _ = run_cli(["cct", "--controller", "backstepping_like", "--tr-reading", reading, "--json",
                            "--quiet"], capsys)
    d = json.loads(out)["backstepping_like"]
    assert code == 0 and d["cct"] == cct and d["censored"] is censored


def test_cct_passes_plant_and_measurement_to_the_study(monkeypatch):
    import smib_analysis.studies.cct as mod
    seen = capture_call(monkeypatch, mod, "cct_study")
    with pytest.raises(StopCommand):
        cli._run(cli.build_parser().parse_args(["cct", "--tr-reading", "first", "--measurement", "oracle",
                                                "--set", "H=4", "--quiet"]))
    assert seen["params"].T_r == 0.2 and seen["params"].H == 4.0 and seen["measurement"] == "oracle"
