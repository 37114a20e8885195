"""The claims "your controller vs the paper's" (smib_analysis.claims.user) on hand-made evidence.

Each case states the numbers and the outcome the criteria of smib_analysis.claims.criteria give
(tie tolerance 1 %, infinite settling or effort the worst, CCT larger by the bisection tolerance).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from smib_analysis.claims import evaluate_claims, user_claims
from smib_analysis.claims.readings import Reading
from smib_analysis.claims.user import effort_evidence, lyapunov_summary, user_study_evidence

U, P = "mine", "backstepping_like"


def _window(settle=1.0, peak=0.3, omega_peak=1.0, status="ok"):
    m = {"status": status, "completed": status == "ok", "t_stop": 5.0, "delta_min": 0.3, "delta_max": 1.0,
         "delta_peak": peak, "omega_peak": omega_peak}
    for s in ("delta", "omega", "E", "B_L", "P_E", "V_t"):
        m[f"{s}_settle"] = settle
        m[f"{s}_final"] = 1e-4
    return m


def _conv(status="ok", t_in=2.0):
    """A run continued to the long horizon (smib_analysis.claims.evidence.convergence)."""
    m = {"status": status, "message": "", "t_stop": 60.0 if status == "ok" else 1.1, "horizon": 60.0,
         "reached": status == "ok", "delta_min": 0.3, "delta_max": 1.0}
    for s in ("delta", "omega", "E", "B_L", "P_E", "V_t"):
        m.update({f"{s}_band": 1e-3, f"{s}_final": 1e-12, f"{s}_rest": 1e-12, f"{s}_t_in": t_in,
                  f"{s}_outcome": "converged" if status == "ok" else "stopped"})
    return m


def _ev(mine=None, paper=None, effort=None, studies=None, lyap=None):
    status = (mine or {}).get("status", "ok")
    ev = {"cases": {"1": {U: mine or _window(), P: paper or _window()}},
          "asymptotic": {"1": {U: _conv(status), P: _conv()}},
          "linear": {U: {"max_real": -1.0, "min_damping": 0.5}, P: {"max_real": -2.0, "min_damping": 0.7}},
          "effort": {"1": effort or {U: {"u_f": 1.0, "B_L": 0.5}, P: {"u_f": 2.0, "B_L": 0.5}}}}
    if studies is not None:
        ev["user_studies"] = studies
    if lyap is not None:
        ev["user_lyapunov"] = lyap
    return ev


def _outcome(ev, kind):
    claims = {c.key: c for c in user_claims(U, "Mine", (P,))}
    key = f"{U}.{kind}" if kind in ("returns", "stable", "lyapunov") else f"{U}.{kind}.{P}"
    res = evaluate_claims({"v": ev}, claims=[claims[key]])[0]
    return res.cells["v"].outcome


@pytest.mark.parametrize("mine, paper, outcome", [
    (1.0, 2.0, "holds"), (1.0, 1.005, "fails"), (math.inf, 2.0, "fails"), (1.0, math.inf, "holds"),
    (3.0, 2.0, "fails")])
def test_settling(mine, paper, outcome):
    assert _outcome(_ev(_window(settle=mine), _window(settle=paper)), "settling") == outcome


@pytest.mark.parametrize("mine, paper, outcome", [((0.2, 0.5), (0.3, 1.0), "holds"), ((0.2, 1.5), (0.3, 1.0), "fails"),
                                                  ((0.299, 0.5), (0.3, 1.0), "fails")])
def test_overshoot(mine, paper, outcome):
    ev = _ev(_window(peak=mine[0], omega_peak=mine[1]), _window(peak=paper[0], omega_peak=-paper[1]))
    assert _outcome(ev, "overshoot") == outcome


@pytest.mark.parametrize("mine, paper, outcome", [
    ({"u_f": 1.0, "B_L": 0.5}, {"u_f": 2.0, "B_L": 0.5}, "holds"),
    ({"u_f": 1.0, "B_L": 0.6}, {"u_f": 2.0, "B_L": 0.5}, "fails"),
    ({"u_f": 1.0, "B_L": 0.504}, {"u_f": 2.0, "B_L": 0.5}, "holds"),   # a tie on B_L is not larger
    ({"u_f": math.inf, "B_L": math.inf}, {"u_f": 2.0, "B_L": 0.5}, "fails")])
def test_effort(mine, paper, outcome):
    assert _outcome(_ev(effort={U: mine, P: paper}), "effort") == outcome


def _cct(u, p, tol=1e-3):
    return {"cct_tol": tol, "cct": {U: {"reclose": u, "no_reclose": u}, P: {"reclose": p, "no_reclose": p}}}


@pytest.mark.parametrize("mine, paper, outcome", [
    ((1.3, False, "x"), (1.0, False, "x"), "holds"), ((1.0005, False, "x"), (1.0, False, "x"), "fails"),
    ((2.0, True, "stable"), (1.0, False, "x"), "holds"),
    ((2.0, True, "stable"), (2.0, True, "stable"), "not evaluated"),
    ((0.9, False, "x"), (1.0, False, "x"), "fails")])
def test_cct(mine, paper, outcome):
    assert _outcome(_ev(studies=_cct(mine, paper)), "cct") == outcome


@pytest.mark.parametrize("mine, paper, outcome", [(1.0, 1.0, "holds"), (0.5, 1.0, "fails"), (0.996, 1.0, "holds"),
                                                  (1.0, 0.5, "holds")])
def test_robustness_and_region(mine, paper, outcome):
    st = {"robustness": {U: {"1": mine, "2": mine}, P: {"1": paper, "2": paper}}, "region": {U: mine, P: paper}}
    assert _outcome(_ev(studies=st), "robustness") == outcome
    assert _outcome(_ev(studies=st), "region") == outcome


def test_missing_studies_and_candidate_are_not_evaluated():
    ev = _ev()
    for kind in ("cct", "robustness", "region", "lyapunov"):
        assert _outcome(ev, kind) == "not evaluated"
    lyap = {U: {"positive_definite": (True, "exact"), "rate_negative": (False, "sampled")}}
    assert _outcome(_ev(lyap=lyap), "lyapunov") == "fails"


def test_returns_and_stable():
    assert _outcome(_ev(), "returns") == "holds" and _outcome(_ev(), "stable") == "holds"
    assert _outcome(_ev(_window(status="resonance")), "returns") == "fails"


def test_verdict_depends_on_the_reading_that_changes_it():
    readings = {"a": Reading(tr_reading="second"), "b": Reading(tr_reading="first")}
    ev = {"a": _ev(_window(settle=0.5)), "b": _ev(_window(settle=3.0))}  # the paper's law: 1 s in both
    claim = [c for c in user_claims(U, "Mine", (P,)) if c.key == f"{U}.settling.{P}"]
    res = evaluate_claims(ev, readings, claims=claim, default="a")[0]
    assert res.verdict == "depends on T_r reading"


def test_every_kind_against_every_paper_law():
    keys = [c.key for c in user_claims(U, "Mine")]
    assert len(keys) == 3 + 6 * 3 and len(set(keys)) == len(keys)


# ------------------------------------------------------------------ evidence
def _result(t_stop=5.0):
    t = np.arange(0.0, 5.0 + 1e-9, 0.01)
    return SimpleNamespace(t=t, u_f=1.5 + t, B_L=0.3 + 0.1 * np.sin(np.pi * t), t_stop=t_stop,
                           equilibrium={"u_f": 1.5, "B_L": 0.3})


def test_effort_is_the_integral_up_to_the_horizon():
    e = effort_evidence({"1": {U: _result()}}, horizon=4.0)["1"][U]
    assert e["u_f"] == pytest.approx(8.0, rel=1e-12)          # ∫0^4 t dt (exact for the trapezoid rule)
    assert e["B_L"] == pytest.approx(0.8 / np.pi, rel=1e-4)  # ∫0^4 0.1 |sin(pi t)| dt = 4 x 0.2/pi
    assert effort_evidence({"1": {U: _result(t_stop=2.0)}}, horizon=4.0)["1"][U]["u_f"] == math.inf


def test_study_and_lyapunov_evidence_read_the_results():
    cct = SimpleNamespace(meta={"tol_s": 1e-3}, points=[SimpleNamespace(controller=U, reclose=True, cct=1.2,
                                                                        censored=False, reason="lost_synchronism")])
    rob = SimpleNamespace(fraction_stable=lambda: {U: {"1": 0.5}})
    reg = SimpleNamespace(area_fraction=lambda: {U: 0.25})
    st = user_study_evidence(cct, rob, reg)
    assert st == {"cct_tol": 1e-3, "cct": {U: {"reclose": (1.2, False, "lost_synchronism")}},
                  "robustness": {U: {"1": 0.5}}, "region": {U: 0.25}}
    rec = SimpleNamespace(controller=U, holds=True, details={"check": "positive_definite", "method": "exact"})
    assert lyapunov_summary([rec]) == {U: {"positive_definite": (True, "exact")}}
