"""Absurd sizes are refused before anything is allocated or computed, the same way in the API, the CLI and a
report configuration; long runs are not stopped as crawling; budgets say so; overflowing parameters are
refused (smib_analysis.bounds and its callers)."""

import math
import pickle
import time

import numpy as np
import pytest

from smib_analysis.errors import SmibInputError, check_real
from smib_analysis.parameters import PlantParameters
from smib_analysis.config import ReportConfig, config_from_dict
from smib_analysis.scenarios import Event, Scenario, get_case, scenario_from_dict
from smib_analysis.simulate import simulate
from tests.helpers import run_cli

DENORMAL = 5e-324


@pytest.fixture(autouse=True, scope="module")
def _warm_open_loop():
    """Compile the open loop once, so that the time limits of ``_refused`` measure the refusal, not the first
    derivation in a fresh test worker (which the order pytest-xdist hands out tests in decides)."""
    from smib_analysis.closedloop import ClosedLoop
    ClosedLoop(None).functions()


def _refused(call, *names, seconds=2.0):
    """``call()`` raises SmibInputError within ``seconds``; its message names every one of ``names``."""
    t0 = time.perf_counter()
    with pytest.raises(SmibInputError) as info:
        call()
    assert time.perf_counter() - t0 < seconds
    for n in names:
        assert n in str(info.value), (n, str(info.value))
    return info.value


# ------------------------------------------------------------------ simulate / scenarios
def test_horizon_above_the_limit_is_refused_before_allocating():
    _refused(lambda: simulate("2", None, t_end=1e9), "t_end", "MAX_T_END")


def test_output_grid_above_the_limit_is_refused():
    _refused(lambda: simulate("2", None, dt_out=1e-9), "dt_out", "MAX_OUTPUT_SAMPLES")


def test_denormal_output_step_is_refused():
    _refused(lambda: simulate("2", None, dt_out=DENORMAL), "dt_out", "MAX_OUTPUT_SAMPLES")


def test_tiny_max_step_is_refused():
    _refused(lambda: simulate("2", None, max_step=1e-300), "max_step", "MIN_MAX_STEP")


def test_too_many_events_are_refused():
    evs = tuple(Event(0.5 + 0.001 * i, "set_pm", (("factor", 1.0 + (i % 2) * 0.1),)) for i in range(1001))
    _refused(lambda: Scenario("many", evs, 5.0), "MAX_EVENTS")


def test_too_many_events_in_toml_are_refused_before_building_them():
    data = {"scenario": {"t_end": 5.0}, "event": [{"t": 0.5, "kind": "set_pm"}] * 5000}
    _refused(lambda: scenario_from_dict(data), "MAX_EVENTS")


def test_events_closer_than_the_tolerance_are_refused():
    _refused(lambda: Scenario("s", (Event(0.5, "fault"), Event(0.5 + 1e-12, "open_line")), 2.0),
             "event[1].t", "EVENT_TOL")


def test_event_just_after_the_start_is_refused():
    _refused(lambda: Scenario("s", (Event(1e-12, "set_pm", (("factor", 1.1),)),), 2.0), "event[0].t", "EVENT_TOL")


@pytest.mark.parametrize("t_end", [0.5 + 2.0, 2.5, 2.5 - 4.4e-16], ids=["0.5+2.0", "2.5", "just below"])
def test_horizon_at_the_last_event_just_works(t_end):
    r = simulate(get_case("2", t_end=t_end), "backstepping_like")
    assert r.status == "ok", r.message
    assert r.t[-1] == t_end and np.all(np.diff(r.t) >= 0) and len(r.segments) == 2


def test_horizon_at_the_last_event_just_works_in_the_batch_path():
    from smib_analysis.closedloop import ClosedLoop
    from smib_analysis.engines import integrate
    r = integrate(ClosedLoop("backstepping_like"), get_case("2", t_end=0.5 + 2.0), engine="batch", dt_out=0.01)
    assert r.status == "ok" and r.t_stop == 0.5 + 2.0


def test_long_event_free_run_is_not_stopped_as_crawling(monkeypatch):
    """The evaluation budget grows with the horizon: a run needing more than the floor still finishes.

    (The floor is lowered so that an ordinary run needs more than it: with a fixed budget of the floor
    the same run would be stopped.)"""
    from smib_analysis import bounds
    monkeypatch.setattr(bounds, "NFEV_BUDGET_FLOOR", 50)
    sc = Scenario("long", (Event(0.5, "set_pm", (("factor", 1.1),)),), 3300.0)
    r = simulate(sc, None, dt_out=10.0)
    assert r.status == "ok", r.message
    assert r.nfev > 50 and r.options["max_nfev"] == bounds.nfev_budget(3300.0) > r.nfev
    from smib_analysis.closedloop import ClosedLoop
    from smib_analysis.engines import integrate
    fixed = integrate(ClosedLoop(None), sc, dt_out=10.0, max_nfev=50)  # a budget that does not grow
    assert fixed.status == "failed" and fixed.message.startswith("evaluation budget exhausted")


def test_evaluation_budget_stop_says_so(monkeypatch):
    from smib_analysis import bounds
    monkeypatch.setattr(bounds, "NFEV_BUDGET_FLOOR", 300)
    monkeypatch.setattr(bounds, "NFEV_PER_SECOND", 10)
    r = simulate("1", "backstepping_like")
    assert r.status == "failed" and r.message.startswith("evaluation budget exhausted: more than 300")
    assert "stiff" not in r.message and "crawl" not in r.message


def test_wall_budget_stops_a_run_and_says_so():
    sc = Scenario("oscillating", (Event(0.5, "fault"), Event(0.6, "open_line")), 3000.0)
    simulate(sc, None, t_end=1.0)  # compile first: the budget is for the integration
    t0 = time.perf_counter()
    r = simulate(sc, None, dt_out=10.0, wall_budget=0.01, rtol=1e-12, atol=1e-14)
    assert time.perf_counter() - t0 < 2.0
    assert r.status == "failed" and r.message.startswith("wall-clock budget exhausted: wall_budget = 0.01 s")
    assert 0.0 < r.t_stop < 3000.0 and r.options["wall_budget"] == 0.01


@pytest.mark.parametrize("budget", [0.0, -1.0, math.nan, math.inf, DENORMAL, 1e9, "10"])
def test_bad_wall_budget_is_refused(budget):
    _refused(lambda: simulate("2", None, wall_budget=budget), "wall_budget", "MIN_TIME_BUDGET")


def test_batch_lane_over_its_step_budget_says_so():
    from smib_analysis.closedloop import ClosedLoop
    from smib_analysis.engines import integrate
    sc = get_case("1")
    res = integrate(ClosedLoop(None), sc, engine="batch", max_nfev=35)
    assert res.status == "failed" and res.message.startswith("evaluation budget exhausted: more than 5 step")
    assert 0.0 < res.t_stop < sc.t_end


def test_cli_simulate_wall_budget_option(capsys):
    code, out, err = run_cli(["simulate", "--case", "1", "--controller", "open_loop", "--t-end", "3600",
                              "--wall-budget", "0.001", "--json"], capsys)
    assert code == 0 and '"status": "failed"' in out and "wall-clock budget exhausted" in out and err == ""


# ------------------------------------------------------------------ studies
def test_robustness_draws_above_the_limit_are_refused_before_drawing():
    from smib_analysis.studies.robustness import draw_plants, robustness_study
    _refused(lambda: robustness_study(["open_loop"], n=10**7), "n", "MAX_DRAWS")
    _refused(lambda: draw_plants(2.5), "n", "MAX_DRAWS")


def test_region_grid_above_the_limit_is_refused():
    from smib_analysis.studies.region import region_study
    _refused(lambda: region_study(["open_loop"], n_delta=1000, n_omega=1000), "MAX_REGION_POINTS")
    _refused(lambda: region_study(["open_loop"], n_delta=3, n_omega=3, t_end=1e7), "t_end", "MAX_T_END")


def test_cct_tolerance_below_the_float_spacing_is_refused_not_looped_forever():
    from smib_analysis.studies.cct import critical_clearing_time
    _refused(lambda: critical_clearing_time("open_loop", tol=1e-20), "tol", "MIN_CCT_TOL")


def test_cct_search_range_and_study_size_are_bounded():
    from smib_analysis.studies.cct import cct_study, critical_clearing_time
    _refused(lambda: critical_clearing_time("open_loop", t_max=1e6), "t_max", "MAX_CCT_T_MAX")
    _refused(lambda: cct_study(["open_loop"], locations=tuple(np.linspace(0, 1, 2000)), reclose=(True,)),
             "MAX_CCT_POINTS")


@pytest.mark.parametrize("argv, names", [
    (["sweep", "--n", "100000"], ("n = 100000", "MAX_DRAWS")),
    (["sweep", "--study", "region", "--n", "1000"], ("n_delta * n_omega", "MAX_REGION_POINTS")),
    (["simulate", "--t-end", "1e9"], ("--t-end", "MAX_T_END")),
    (["sweep", "--n", "1" + "0" * 400], ("n = ", "(0.0, inf)")),
], ids=["sweep draws", "region grid", "simulate horizon", "n beyond float"])
def test_cli_absurd_sizes_exit_2_one_line_at_once(argv, names, capsys):
    t0 = time.perf_counter()
    code, out, err = run_cli(argv + ["--quiet"] if argv[0] == "sweep" else argv, capsys)
    assert time.perf_counter() - t0 < 5.0
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert all(n in err for n in names), err


# ------------------------------------------------------------------ report configuration
@pytest.mark.parametrize("data, names", [
    ({"t_end": 1e9}, ("t_end", "MAX_T_END")),
    ({"t_end": 3600.0, "dt_out": 1e-4}, ("dt_out", "MAX_OUTPUT_SAMPLES")),
    ({"run_budget": DENORMAL}, ("run_budget", "MIN_TIME_BUDGET")),
    ({"run_budget": 1e12}, ("run_budget", "MAX_TIME_BUDGET")),
    ({"workers": 10**6}, ("workers", "MAX_WORKERS")),
], ids=["horizon", "samples", "denormal budget", "huge budget", "workers"])
def test_report_config_refuses_the_same_sizes(data, names):
    _refused(lambda: config_from_dict(data), *names)


def test_report_config_accepts_the_limits_themselves():
    from smib_analysis import bounds
    cfg = ReportConfig(t_end=bounds.MAX_T_END, dt_out=0.01, run_budget=bounds.MIN_TIME_BUDGET)
    assert cfg.t_end == 3600.0 and cfg.run_budget == 1e-3


# ------------------------------------------------------------------ parameters and numbers
_OVERFLOW = [({"P_m": 1e308}, "P_m"), ({"X_d": 1e308}, "X_d"), ({"f": 1e308}, "f"), ({"D": 1e308}, "D"),
             ({"H": 1e-320}, "H"), ({"T_d0": DENORMAL}, "T_d0"), ({"V_inf": 1e-310}, "V_inf"),
             ({"B_C": 1e308, "B_L0": 0.0}, "B_C")]


@pytest.mark.parametrize("kw, field", _OVERFLOW, ids=[",".join(f"{k}={v:g}" for k, v in kw.items()) for kw, _ in _OVERFLOW])
def test_parameters_out_of_the_float_range_are_refused(kw, field):
    err = _refused(lambda: PlantParameters(**kw), field)
    assert "MAX_PARAMETER" in err.allowed or "MIN_POSITIVE_PARAMETER" in err.allowed


def test_huge_integer_is_an_input_error():
    _refused(lambda: check_real("t_end", 10**400, lo=0.0), "t_end")


def test_input_error_survives_pickling():
    err = SmibInputError("n", 3, "an integer")
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is SmibInputError and str(back) == str(err) and back.field == "n"


def test_message_of_a_huge_value_stays_one_short_line():
    err = SmibInputError("title", "x\n" * 10_000, "a short string")
    assert "\n" not in str(err) and len(str(err)) < 300


def test_limits_are_documented_in_one_table():
    from smib_analysis import bounds
    assert set(bounds.LIMITS) >= {"MAX_T_END", "MAX_OUTPUT_SAMPLES", "MAX_EVENTS", "EVENT_TOL", "MAX_DRAWS",
                                  "MAX_REGION_POINTS", "MIN_TIME_BUDGET", "MAX_TIME_BUDGET", "MAX_INPUT_BYTES"}
    for name in bounds.LIMITS:
        assert name in bounds.__doc__, name
    assert bounds.nfev_budget(1.0) == bounds.NFEV_BUDGET_FLOOR
    assert bounds.nfev_budget(3600.0) == 3600 * bounds.NFEV_PER_SECOND


# the limits as the README's Reliability table states them, typed in: changing one is a visible decision
README_LIMITS = {
    "MAX_T_END": 3600.0, "MAX_OUTPUT_SAMPLES": 500_000, "MAX_EVENTS": 1000, "EVENT_TOL": 1e-9,
    "MAX_DRAWS": 10_000, "MAX_STREAMED_DRAWS": 1_000_000,
    "MAX_REGION_POINTS": 40_401, "MAX_STREAMED_REGION_POINTS": 1_002_001,
    "MAX_CCT_POINTS": 1000, "MAX_STREAMED_CCT_POINTS": 20_000, "MIN_CCT_TOL": 1e-6, "MAX_CCT_T_MAX": 60.0,
    "MAX_CHUNK_SIZE": 2000, "MAX_TASKS": 100_000, "MIN_TIME_BUDGET": 1e-3, "MAX_TIME_BUDGET": 86_400.0,
    "MIN_MAX_STEP": 1e-6, "NFEV_BUDGET_FLOOR": 200_000, "NFEV_PER_SECOND": 20_000,
    "MAX_PARAMETER": 1e6, "MIN_POSITIVE_PARAMETER": 1e-6, "MAX_WORKERS": 64, "MAX_INPUT_BYTES": 1024 * 1024,
    "MAX_SIMULATE_CONTROLLERS": 8,
    "CACHE_MAX_MB": 1000.0,
    "MAX_CACHE_MAX_MB": 1e9,
}


@pytest.mark.parametrize("name, value", sorted(README_LIMITS.items()))
def test_documented_limit_has_the_readme_value(name, value):
    from smib_analysis import bounds
    assert getattr(bounds, name) == value
    assert bounds.LIMITS[name][0] == value


def test_every_limit_is_in_the_readme_table():
    from smib_analysis import bounds
    assert set(bounds.LIMITS) <= set(README_LIMITS), set(bounds.LIMITS) - set(README_LIMITS)


def test_evaluation_budget_formula():
    from smib_analysis import bounds
    # max(200 000, 20 000 x t_end / s): the floor holds up to t_end = 10 s
    assert bounds.nfev_budget(0.5) == 200_000 and bounds.nfev_budget(10.0) == 200_000
    assert bounds.nfev_budget(11.0) == 220_000 and bounds.nfev_budget(3600.0) == 72_000_000


def test_cache_cap_accepts_megabytes_and_refuses_the_rest():
    from smib_analysis.bounds import CACHE_MAX_MB, MAX_CACHE_MAX_MB, check_cache_max_mb
    assert check_cache_max_mb("cap", " 0.5 ") == 0.5 and check_cache_max_mb("cap", 0) == 0.0
    assert check_cache_max_mb("cap", MAX_CACHE_MAX_MB) == 1e9 and CACHE_MAX_MB == 1000.0
    for bad in ("", "abc", "-1", "nan", "inf", "1e10", -1e-9, True, None, float("nan"), 1e9 * (1 + 1e-15)):
        with pytest.raises(SmibInputError, match="MB"):
            check_cache_max_mb("cap", bad)
