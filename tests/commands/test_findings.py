"""The findings note of ``smib-analysis simulate`` (smib_analysis.commands.findings): what a run's stop means.

Expected statuses come from the issue's independent re-derivation (law (16) completes Case 1
at T_r = 0.2 s with delta_max about 0.876 rad, and stops at T_r = 0.02 s under ``measured``),
and the note is checked against runs of the Python API made here."""

import json

from tests.helpers import run_cli


def _api_status(option):
    """Status of the default Case 1 run with one CLI option changed, through the Python API."""
    from smib_analysis.parameters import PlantParameters
    from smib_analysis.simulate import simulate
    kw = {"measurement": "measured", "limits": None}
    tr = "second"
    flag, _, value = option.partition(" ")
    if flag == "--tr-reading":
        tr = value
    elif flag == "--measurement":
        kw["measurement"] = value
    elif flag == "--limits":
        kw["limits"] = True
    return simulate("1", "backstepping_like", PlantParameters.paper(tr), **kw).status


def test_default_simulate_explains_its_finding(capsys):
    code, out, _ = run_cli(["simulate"], capsys)
    assert code == 0 and "status: resonance" in out
    note = [ln for ln in out.splitlines() if ln.startswith("note:")]
    assert len(note) == 1 and "one of the study's findings" in note[0] and "--tr-reading first" in note[0]
    code, out, _ = run_cli(["simulate", "--json"], capsys)
    found = json.loads(out)["finding"]
    assert found["status"] == "resonance" and found["completes_with"]
    for option in found["completes_with"]:  # honest: each option named does complete the run
        assert _api_status(option) in ("ok", "settled"), option
    for other in found["other"]:
        assert _api_status(other["option"]) == other["status"]
    named = set(found["completes_with"]) | {o["option"] for o in found["other"]}
    assert named == {"--tr-reading first", "--measurement nominal", "--measurement oracle", "--limits"}


def test_no_explain_and_completed_runs_have_no_note(capsys):
    code, out, _ = run_cli(["simulate", "--no-explain", "--json"], capsys)
    assert code == 0 and json.loads(out)["status"] == "resonance" and json.loads(out)["finding"] is None
    code, out, _ = run_cli(["simulate", "--case", "2", "--t-end", "3"], capsys)
    assert code == 0 and "note:" not in out
