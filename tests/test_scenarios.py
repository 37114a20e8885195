"""Scenarios: the paper's cases and strict TOML validation."""

import math

import pytest

from smib_analysis import PlantParameters, SmibInputError
from smib_analysis.scenarios import CASES, DEFAULT_T_END, Event, Scenario, get_case, load_scenario

P = PlantParameters()


def test_case1_segments_follow_the_paper_sequence():
    segs = get_case("1").segments(P)
    assert [(s.t0, s.t1) for s in segs] == [(0.0, 0.5), (0.5, 1.0), (1.0, 1.5), (1.5, DEFAULT_T_END)]
    assert [s.stage.name for s in segs] == ["prefault", "fault", "line_open", "reclosed"]
    assert segs[1].stage.location == 0.5 and segs[1].stage.reactance == 0.0
    assert all(s.pm_factor == 1.0 for s in segs)


def test_case2_segments_raise_pm_by_20_percent():
    segs = get_case("2").segments(P)
    assert [(s.t0, s.t1, s.pm_factor) for s in segs] == [(0, 0.5, 1.0), (0.5, 2.5, 1.2), (2.5, DEFAULT_T_END, 1.0)]
    assert {s.stage.name for s in segs} == {"prefault"}


def test_registry_and_horizon():
    assert set(CASES) == {"1", "2"}
    assert get_case("1", t_end=4.0).t_end == 4.0
    with pytest.raises(SmibInputError, match="case"):
        get_case("3")


def write(tmp_path, text):
    f = tmp_path / "s.toml"
    f.write_text(text)
    return f


GOOD = """
[scenario]
name = "close-in"
t_end = 6.0

[[event]]
t = 0.2
kind = "fault"
location = 0.1
reactance = 0.02

[[event]]
t = 0.35
kind = "open_line"

[[event]]
t = 1.0
kind = "set_pm"
factor = 0.9
"""


def test_good_toml_round_trip(tmp_path):
    sc = load_scenario(write(tmp_path, GOOD))
    assert sc.name == "close-in" and sc.t_end == 6.0
    assert [e.kind for e in sc.events] == ["fault", "open_line", "set_pm"]
    segs = sc.segments(P)
    assert segs[1].stage.location == 0.1 and segs[1].stage.reactance == 0.02
    assert segs[2].stage.name == "line_open" and segs[3].pm_factor == 0.9


@pytest.mark.parametrize("text, field", [
    ("[scenario]\n[[event]]\nt = 0.1\nkind = 'fault'\n[extra]\na = 1\n", "key"),
    ("event = []\n[scenario]\nname = 'x'\ncolor = 'red'\n", "scenario: key"),
    ("[[event]]\nt = 0.1\nkind = 'fault'\n", "section"),
    ("[scenario]\nname = 'x'\n", "section"),
    ("[scenario]\n[[event]]\nt = 0.1\nkind = 'fault'\nwhere = 0.5\n", "event[0].where"),
    ("[scenario]\n[[event]]\nt = 0.1\nkind = 'fault'\nlocation = 1.5\n", "event[0].location"),
    ("[scenario]\n[[event]]\nt = 0.1\nkind = 'fault'\nlocation = -0.5\n", "event[0].location"),
    ("[scenario]\n[[event]]\nt = '0.1'\nkind = 'fault'\n", "event[0].t"),
    ("[scenario]\n[[event]]\nt = nan\nkind = 'fault'\n", "event[0].t"),
    ("[scenario]\n[[event]]\nt = 0.1\nkind = 'fault'\nreactance = inf\n", "event[0].reactance"),
    ("event = []\n[scenario]\nt_end = 'long'\n", "scenario.t_end"),
    ("event = []\n[scenario]\nt_end = -inf\n", "scenario.t_end"),
    ("[scenario]\n[[event]]\nt = 0.1\nkind = 'explode'\n", "event[0].kind"),
    ("[scenario]\n[[event]]\nkind = 'fault'\n", "event[0].t"),
    ("[scenario]\n[[event]]\nt = 0.5\nkind = 'fault'\n[[event]]\nt = 0.2\nkind = 'open_line'\n", "event[1].t"),
    ("[scenario]\n[[event]]\nt = 0.5\nkind = 'fault'\n[[event]]\nt = 0.5\nkind = 'open_line'\n", "event[1].t"),
    ("[scenario]\n[[event]]\nt = 0.5\nkind = 'fault'\n[[event]]\nt = 0.6\nkind = 'fault'\n", "event[1].kind"),
    ("[scenario]\n[[event]]\nt = 0.5\nkind = 'reclose'\n", "event[0].kind"),
    ("[scenario]\nt_end = 1.0\n[[event]]\nt = 2.0\nkind = 'fault'\n", "event[0].t"),
    ("[scenario]\n[[event]]\nt = 0.5\nkind = 'set_pm'\nfactor = 0\n", "event[0].factor"),
    ("[scenario]\n[[event]]\nt = 0.5\nkind = 'set_pm'\nfactor = true\n", "event[0].factor"),
    ("[scenario\n", "scenario file"),
])
def test_bad_toml_raises_named_error(tmp_path, text, field):
    with pytest.raises(SmibInputError) as err:
        load_scenario(write(tmp_path, text))
    assert field in err.value.field


def test_missing_file():
    with pytest.raises(SmibInputError, match="scenario file"):
        load_scenario("/nonexistent/x.toml")


def test_empty_event_list_allowed(tmp_path):
    sc = load_scenario(write(tmp_path, "event = []\n[scenario]\nname = 'quiet'\n"))
    assert sc.events == () and len(sc.segments(P)) == 1


def test_event_objects_validate():
    with pytest.raises(SmibInputError):
        Event(-1.0, "fault")
    with pytest.raises(SmibInputError):
        Scenario("x", (Event(0.1, "open_line"), Event(0.2, "open_line")))
    assert Event(0.1, "fault").option("location") == 0.5
    assert math.isfinite(Scenario("x", ()).t_end)
