"""The asymptotic criterion and the similarity on hand-made trajectories whose answers are known in closed form:
a decay that enters its band at a known time, a drift, an oscillation inside the band, a stopped run, a flat
response."""

import math
import re

import numpy as np
import pytest

from smib_analysis.claims import criteria as K
from smib_analysis.claims.checks import converges, convergence_time
from smib_analysis.claims.evidence import SIGNALS, convergence, similarity
from tests.claims.fakes import DELTA_E, FakeRun

T = np.arange(0.0, K.LONG_HORIZON + 1e-9, 0.01)


def _ev(run):
    return {"asymptotic": {"1": {"x": convergence(run)}}}


def test_a_decay_converges_at_the_time_its_band_is_entered():
    # |Δδ| = 0.1 e^{-t/τ}, τ = 0.8 s: inside 1e-3 rad from t = τ ln(0.1 / 1e-3) = 3.684 s on
    tau = 0.8
    run = FakeRun(T, 0.1 * np.exp(-T / tau))
    c = convergence(run)
    assert c["delta_outcome"] == "converged"
    assert c["delta_t_in"] == pytest.approx(tau * math.log(0.1 / K.CONVERGENCE_BAND["delta"]), abs=2e-3)
    text, ok = converges(_ev(run), "1", "x", ("delta", "omega"), region=False)
    assert ok and "from 3.684 s on, certified by the long horizon (60 s" in text
    assert convergence_time(_ev(run), "1", "x", ("delta",)) == pytest.approx(3.684, abs=2e-3)


def test_a_late_entry_converges_and_a_still_decaying_one_is_still_moving():
    # held 0.05 rad off until 40 s, then e^{-(t - 40)}: inside 1e-3 from 40 + ln 50 = 43.91 s, at rest by 50 s
    dev = np.where(T < 40.0, 0.05, 0.05 * np.exp(-(T - 40.0)))
    c = convergence(FakeRun(T, dev))
    assert c["delta_outcome"] == "converged" and c["delta_t_in"] == pytest.approx(40.0 + math.log(50.0), abs=2e-3)
    # entering at 58 s of 60 s: outside the band during the last 10 s, so not at rest -- 'still moving'
    tau = 58.0 / math.log(0.1 / K.CONVERGENCE_BAND["delta"])
    c = convergence(FakeRun(T, 0.1 * np.exp(-T / tau)))
    assert c["delta_outcome"] == "still moving" and c["delta_t_in"] == pytest.approx(58.0, abs=0.01)


def test_a_drift_does_not_converge():
    run = FakeRun(T, 1e-4 * T)             # 6e-3 rad off at 60 s and growing
    c = convergence(run)
    assert c["delta_outcome"] == "diverging" and c["delta_t_in"] is None
    text, ok = converges(_ev(run), "1", "x", ("delta",), region=False)
    assert not ok and "diverging" in text and math.isinf(convergence_time(_ev(run), "1", "x", ("delta",)))


def test_an_oscillation_inside_the_band_is_still_moving_not_converged():
    run = FakeRun(T, 5e-4 * np.sin(2 * np.pi * T))    # never leaves 1e-3 rad, never comes to rest
    c = convergence(run)
    assert c["delta_t_in"] == 0.0 and c["delta_outcome"] == "still moving"
    assert c["delta_rest"] == pytest.approx(5e-4, rel=1e-3)
    assert not converges(_ev(run), "1", "x", ("delta",), region=False)[1]


def test_a_stopped_run_is_not_determined_with_the_stop_time():
    t = T[T <= 1.305]
    run = FakeRun(t, np.zeros(t.size), status="resonance", t_stop=1.305)
    c = convergence(run)
    assert all(c[f"{s}_outcome"] == "stopped" for s in SIGNALS)
    text, ok = converges(_ev(run), "1", "x")
    assert not ok and "not determined, the run stopped at 1.305 s (resonance)" in text
    assert not re.search(r"\b(None|nan)\b", text)


def test_the_region_of_operation_is_judged_over_the_whole_run():
    dev = 0.1 * np.exp(-T)
    dev[100] = math.pi / 2 - DELTA_E + 0.01         # one sample beyond π/2
    text, ok = converges(_ev(FakeRun(T, dev)), "1", "x", ("delta",))
    assert not ok and "outside 0 < δ < π/2" in text


def test_a_flat_response_is_not_maximally_different():
    t = np.arange(0.0, 5.0 + 1e-9, 0.01)
    wave = 0.01 * np.exp(-t) * np.sin(5 * t)
    moving = FakeRun(t, np.zeros(t.size), vt_dev=wave)
    flat = FakeRun(t, np.zeros(t.size))
    big = FakeRun(t, np.zeros(t.size), vt_dev=4 * wave)    # the panel's third curve: 4 × the moving one
    # scaled by the pair alone, a flat V_t is at distance 1 from any moving one (what the issue reported)
    assert similarity(moving, flat)["signals"]["V_t"] == pytest.approx(1.0)
    # scaled by the panel's largest response: ||wave|| / ||4 wave|| = 1/4
    assert similarity(moving, flat, others=[big])["signals"]["V_t"] == pytest.approx(0.25)
    assert similarity(flat, flat, others=[big])["signals"]["V_t"] == 0.0
