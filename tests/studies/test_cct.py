"""Critical clearing time: equal-area cross-check (classical model), brute-force scan, input errors."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from smib_analysis import network
from smib_analysis.errors import SmibInputError
from smib_analysis.parameters import PlantParameters
from smib_analysis.studies import cct


def _equal_area_cct(lam):
    """Independent CCT of the classical swing equation (constant E, D = 0), no reclosing."""
    p = PlantParameters().replace(D=0.0)
    eq = p.equilibrium()
    E, x1, pm, M = eq.E, p.X1, p.P_m, p.M
    fs = network.fault(p, lam)
    p2 = E * fs.V_th / (x1 + fs.X_th)            # fault-on curve amplitude (B_L = B_C: no SVC term)
    p3 = E * p.V_inf / (x1 + 2 * p.X_L)           # one line left
    d0 = eq.delta
    dmax = math.pi - math.asin(pm / p3)
    # equal areas: int_{d0}^{dc} (pm - p2 sin) = int_{dc}^{dmax} (p3 sin - pm)
    cos_dc = (pm * (dmax - d0) + p3 * math.cos(dmax) - p2 * math.cos(d0)) / (p3 - p2)
    dc = math.acos(cos_dc)

    def reach(t, y):
        return y[0] - dc
    reach.terminal = True
    sol = solve_ivp(lambda t, y: [y[1], (pm - p2 * math.sin(y[0])) / M], (0, 5), [d0, 0.0], events=reach,
                    rtol=1e-11, atol=1e-12)
    return float(sol.t_events[0][0])


@pytest.mark.parametrize("lam", [0.5, 0.2])
def test_classical_cct_matches_equal_area(lam):
    ref = _equal_area_cct(lam)
    got = cct.critical_clearing_time(None, location=lam, reclose=False, classical=True, tol=1e-3)
    assert not got.censored
    # the true CCT lies in [cct, cct + tol); allow the integrator's small error on top
    assert got.cct - 2e-4 <= ref <= got.cct + 1e-3 + 2e-4, (got, ref)


def test_bisection_agrees_with_brute_force_scan():
    point = cct.critical_clearing_time(None, reclose=True, tol=1e-3)
    assert 0.0 < point.cct < cct.T_MAX
    scan = np.arange(0.60, 0.90, 0.01)
    verdicts = [cct.is_stable(None, tc, reclose=True)[0] for tc in scan]
    first_bad = next(i for i, v in enumerate(verdicts) if not v)
    assert all(verdicts[:first_bad]) and not any(verdicts[first_bad:])  # monotone on the scan
    assert scan[first_bad - 1] - 1e-9 <= point.cct < scan[first_bad] + 1e-9


def test_stable_just_below_and_unstable_just_above():
    point = cct.critical_clearing_time(None, reclose=False)
    assert cct.is_stable(None, point.cct, reclose=False)[0]
    assert cct.is_stable(None, point.cct + 2 * cct.TOL, reclose=False) == (False, "lost_synchronism")
    assert point.reason == "lost_synchronism"  # the open loop beyond its CCT: a pole slip, the bracket's reason


def test_classical_needs_open_loop_and_inputs_checked():
    with pytest.raises(SmibInputError):
        cct.critical_clearing_time("lqr", classical=True)
    with pytest.raises(SmibInputError):
        cct.critical_clearing_time(None, location=1.5)
    with pytest.raises(SmibInputError):
        cct.critical_clearing_time("no_such_controller")


def test_result_export(tmp_path):
    res = cct.cct_study(["open_loop"], reclose=(False,), workers=1)
    res.to_csv(tmp_path / "c.csv")
    res.to_json(tmp_path / "c.json")
    text = (tmp_path / "c.csv").read_text()
    assert text.splitlines()[0].startswith("controller,location,P_m,reclose,cct")
    assert res.points[0].cct == pytest.approx(cct.critical_clearing_time(None, reclose=False).cct)


def test_default_precision_without_passing_tol_matches_equal_area():
    """The default tolerance (1 ms, documented) against the equal-area CCT, tol NOT passed."""
    ref = _equal_area_cct(0.5)
    got = cct.critical_clearing_time(None, location=0.5, reclose=False, classical=True)
    assert not got.censored
    # within 1 ms (plus the integrator's small error) of the independent value
    assert got.cct - 2e-4 <= ref <= got.cct + 1e-3 + 2e-4, (got, ref)
    # the bracket [T_MIN, T_MAX] = [1 ms, 2 s] halved until below 1 ms: ceil(log2(1.999 / 1e-3)) = 11
    # bisection runs after the two end-point runs
    assert got.runs == 2 + 11


def test_cct_documented_values():
    assert cct.TOL == 1e-3                      # "default 1 ms"
    assert (cct.T_MIN, cct.T_MAX) == (1e-3, 2.0)
    assert cct.T_FAULT == 0.5 and cct.RECLOSE_DELAY == 0.5 and cct.SETTLE_TIME == 20.0
    assert cct.BAND == (0.01, 0.01, 0.01, 0.01)
    assert (cct.RUN_METHOD, cct.RUN_RTOL, cct.RUN_ATOL) == ("DOPRI5", 1e-7, 1e-9)


def test_export_values_are_the_points_values(tmp_path):
    """CSV and JSON cells parse back to the study's own numbers (exact), and to the documented meta."""
    import csv
    import json
    res = cct.cct_study(["open_loop"], locations=(0.5, 0.2), reclose=(False,), workers=1)
    res.to_csv(tmp_path / "c.csv")
    res.to_json(tmp_path / "c.json")
    with open(tmp_path / "c.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    data = json.loads((tmp_path / "c.json").read_text())
    assert len(rows) == len(data["rows"]) == 2
    assert [float(r["location"]) for r in rows] == [js["location"] for js in data["rows"]] == [0.2, 0.5]
    for lam, row, js in zip((0.2, 0.5), rows, data["rows"]):
        ref = cct.critical_clearing_time(None, location=lam, reclose=False)
        assert (row["controller"], float(row["location"]), float(row["P_m"])) == ("open_loop", lam, 1.0)
        assert (row["reclose"], row["censored"], row["classical"]) == ("False", "False", "False")
        assert float(row["cct"]) == ref.cct and int(row["runs"]) == ref.runs == 2 + 11
        assert js["cct"] == ref.cct and js["location"] == lam and js["reclose"] is False
    assert data["meta"]["tol_s"] == 1e-3 and data["meta"]["t_fault_s"] == 0.5
    # a fault nearer the SVC bus (lower fault-on power) clears sooner
    assert float(rows[0]["cct"]) < float(rows[1]["cct"])
