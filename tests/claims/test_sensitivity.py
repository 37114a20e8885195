"""The criterion sweep finds the flip point where it is known in closed form (a first-order decay with a known
time constant), re-reading the run for a band and re-comparing for a threshold; a verdict that never flips is
robust."""

import math

import numpy as np
import pytest

from smib_analysis.claims import criteria as K
from smib_analysis.claims import sensitivity as S
from smib_analysis.claims.evidence import convergence, settle_time
from smib_analysis.claims.verdicts import Claim, evaluate_claims
from tests.claims.fakes import FakeRun

TAU = 0.9                                   # s
T = np.arange(0.0, K.LONG_HORIZON + 1e-9, 0.01)
RUN = FakeRun(T, 0.1 * np.exp(-T / TAU))    # |Δδ| = 0.1 e^{-t/τ} rad, the first event at t = 0


def _quick(ev):
    # "quick": δ settles (2 % band of its largest deviation) within QUICK s: settling time τ ln 50 = 3.521 s
    ts = settle_time(RUN.t, RUN.delta, RUN.equilibrium["delta"], 0.0, 10.0, 1e-9, band=0.02, tail=0.0)
    return f"settles at {ts:.4g} s", ts <= K.value(ev, "QUICK")


def _early(ev):
    # converged by 5 s: t_c = τ ln(0.1 / band) <= 5 s  <=>  band >= 0.1 e^{-5/τ}
    c = ev["asymptotic"]
    return f"t_c = {c['delta_t_in']}", c["delta_outcome"] == "converged" and c["delta_t_in"] <= 5.0


def _build(crit):
    return {"v": {"asymptotic": convergence(RUN, crit), "criteria": crit}}


def _sweep(claims):
    ev = _build({})
    return S.sweep(claims, ev, {"v": {"variant": "v"}}, "v", _build)


def test_threshold_flip_point_is_the_settling_time_of_the_decay():
    cl = Claim("quick", "s", "q", "c", _quick, kind="transient", parameters=("QUICK",))
    flips = _sweep([cl])["quick"]
    assert evaluate_claims(_build({}), {"v": {"variant": "v"}}, claims=[cl])[0].verdict == "not supported"
    (f,) = flips
    assert f.side == "above" and f.verdict == "supported"
    # 'quick for any threshold ≥ τ ln 50 = 3.521 s' (bisection on a grid step of 0.5 s, 12 halvings)
    assert f.at == pytest.approx(TAU * math.log(50.0), abs=1e-3)
    assert S.flip_text(f) == "QUICK: 'supported' for QUICK ≥ 3.52 s (default 3 s)"


def test_band_flip_point_is_found_by_re_reading_the_run():
    cl = Claim("early", "s", "q", "c", _early, kind="asymptotic", parameters=("CONVERGENCE_BAND",))
    (f,) = _sweep([cl])["early"]
    assert f.side == "below" and f.verdict == "not supported"
    assert f.at == pytest.approx(0.1 * math.exp(-5.0 / TAU), rel=2e-3)   # 3.87e-4 rad
    assert "CONVERGENCE_BAND: 'not supported' for CONVERGENCE_BAND ≤ 0.000387" in S.flip_text(f)


def test_a_verdict_that_never_flips_is_robust():
    cl = Claim("always", "s", "q", "c", lambda ev: ("t", True), kind="structural", parameters=("QUICK",))
    res = evaluate_claims(_build({}), {"v": {"variant": "v"}}, claims=[cl])
    flips = _sweep([cl])
    assert flips == {"always": []}
    (r,) = S.apply(list(zip(res, [cl])), flips)
    assert r.robust is True and r.sensitivity[0].startswith("robust")


def test_grid_is_geometric_over_a_decade_and_contains_the_default():
    g = S.grid(1e-4, 1e-2, 1e-3, 5)
    assert g[0] == pytest.approx(1e-4) and g[-1] == pytest.approx(1e-2) and 1e-3 in g
    assert np.allclose(np.diff(np.log(g)), np.log(10) / 2)


def test_every_ledger_claim_declares_a_kind_and_only_documented_parameters():
    from smib_analysis.claims import CLAIMS, STUDY_CLAIMS
    from smib_analysis.claims.structural import STRUCTURAL_CLAIMS
    from smib_analysis.claims.verdicts import KINDS
    for c in CLAIMS + STRUCTURAL_CLAIMS + STUDY_CLAIMS:
        assert c.kind in KINDS
        assert set(c.parameters) <= set(K.PARAMETERS), c.key
    for p in K.PARAMETERS.values():
        assert p.lo <= p.default <= p.hi and p.source
    asym = [c for c in CLAIMS if c.kind == "asymptotic" and "LONG_HORIZON" in c.parameters]
    assert asym and all("UNSETTLED_TAIL" not in c.parameters for c in asym)   # no tail rule
