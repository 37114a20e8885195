"""The power flow of the two-area system (smib_analysis.systems.powerflow): the line equations hold, ANDES agrees.

Tests marked ``andes`` compare with ANDES 2.0 (extra ``validate``) and are skipped without it."""

import numpy as np
import pytest

from smib_analysis.systems import kundur_data as K
from smib_analysis.systems import powerflow as PF
from tests.helpers import andes_kundur


def _branch_flows_balance(case, r):
    """Injections summed line by line from ANDES's printed Line equations (not through Y_bus)."""
    p = np.zeros(len(case.bus_ids))
    q = np.zeros(len(case.bus_ids))
    for ln in case.lines:
        i, k = case.bus_index(ln["bus1"]), case.bus_index(ln["bus2"])
        v1, v2, a1, a2 = r.v[i], r.v[k], r.theta[i], r.theta[k]
        y = 1 / ((ln["r"] + 1e-8) + 1j * (ln["x"] + 1e-8))
        ghk, bhk = y.real, y.imag
        gh, bh = ln["g1"] + ln["g"] / 2, ln["b1"] + ln["b"] / 2
        t, th = ln["tap"], a1 - a2 - ln["phi"]
        p[i] += v1 ** 2 * (gh + ghk) / t ** 2 - v1 * v2 * (ghk * np.cos(th) + bhk * np.sin(th)) / t
        q[i] += -v1 ** 2 * (bh + bhk) / t ** 2 - v1 * v2 * (ghk * np.sin(th) - bhk * np.cos(th)) / t
        p[k] += v2 ** 2 * (gh + ghk) - v1 * v2 * (ghk * np.cos(th) - bhk * np.sin(th)) / t
        q[k] += -v2 ** 2 * (bh + bhk) + v1 * v2 * (ghk * np.sin(th) + bhk * np.cos(th)) / t
    return p, q


def test_power_flow_satisfies_the_line_equations():
    c = K.case_data()
    r = PF.newton_power_flow(c)
    p, q = _branch_flows_balance(c, r)
    gi = [c.bus_index(b) for b in c.gen_bus]
    spec_p = np.zeros(10)
    spec_p[gi] = r.p_gen
    spec_q = np.zeros(10)
    spec_q[gi] = r.q_gen
    for b, lp, lq in zip(c.load_bus, c.load_p, c.load_q):
        spec_p[c.bus_index(b)] -= lp
        spec_q[c.bus_index(b)] -= lq
    assert np.max(np.abs(p - spec_p)) < 1e-11 and np.max(np.abs(q - spec_q)) < 1e-11
    assert np.allclose(r.p_gen[1:], c.pv_p, atol=1e-11)
    assert np.allclose(r.v[[0, 1, 2, 3]], 1.0, atol=0) and r.theta[0] == c.slack_a


@pytest.mark.andes
@pytest.mark.parametrize("tol,bound", [(None, 1e-6), (1e-12, 1e-12)])
def test_power_flow_equals_andes_pflow(tol, bound):
    ss = andes_kundur(tol)
    r = PF.newton_power_flow(K.case_data())
    assert np.max(np.abs(r.v - ss.Bus.v.v)) <= bound
    assert np.max(np.abs(r.theta - ss.Bus.a.v)) <= bound
    assert abs(r.p_gen[0] - ss.Slack.p.v[0]) <= 10 * bound
