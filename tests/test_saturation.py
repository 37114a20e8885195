"""Actuator limits as a hybrid system (smib_analysis.saturation): no crawling, bounds kept, limits really bind."""

from __future__ import annotations

import numpy as np
import pytest

from smib_analysis.parameters import PlantParameters
from smib_analysis.saturation import FREE, LOWER, UPPER, limit_time_of_modes
from smib_analysis.simulate import MAX_NFEV, Limits, simulate

PAPER = ("backstepping_like", "immersion_invariance", "backstepping")
P = PlantParameters()
LIM = Limits.default(P)


@pytest.mark.parametrize("name", PAPER)
def test_case1_with_limits_finishes_without_crawling_and_respects_bounds(name):
    r = simulate("1", name, limits=True)
    assert r.status != "failed", r.message
    assert r.nfev < MAX_NFEV // 10  # a few thousand evaluations, not the 200 000 budget
    assert r.options["method"] == "LSODA"
    # the state B_L and the applied u_f never leave their bounds (held / saturated, not clipped afterwards)
    assert np.all(r.B_L >= LIM.bl_min - 1e-9) and np.all(r.B_L <= LIM.bl_max + 1e-9)
    assert np.all(r.u_f >= LIM.uf_min) and np.all(r.u_f <= LIM.uf_max)
    # the limits bind in Case 1 for every paper controller: the command leaves the range and B_L reaches a bound
    assert (r.u_f_cmd > LIM.uf_max).any() or (r.u_f_cmd < LIM.uf_min).any()
    assert r.limit_time["u_f_upper"] + r.limit_time["u_f_lower"] > 0.0
    assert r.limit_time["B_L_upper"] + r.limit_time["B_L_lower"] > 0.0
    assert r.limit_switches > 0
    # limit-active time from the mode timeline = time the samples show the command outside the range
    dt = np.diff(r.t)
    for key, flag in (("u_f_upper", r.u_f_cmd > LIM.uf_max), ("u_f_lower", r.u_f_cmd < LIM.uf_min),
                      ("B_L_upper", r.B_L >= LIM.bl_max - 1e-12), ("B_L_lower", r.B_L <= LIM.bl_min + 1e-12)):
        from_samples = float(np.sum(dt * 0.5 * (flag[1:].astype(float) + flag[:-1])))
        assert r.limit_time[key] == pytest.approx(from_samples, abs=0.03), key


def test_held_bl_is_exactly_at_its_bound_and_the_command_saturates():
    r = simulate("1", "immersion_invariance", limits=True)
    held = r.B_L >= LIM.bl_max - 1e-12
    assert held.any() and np.all(r.B_L[held] == LIM.bl_max)
    over = r.u_f_cmd > LIM.uf_max
    assert over.any() and np.all(r.u_f[over] == LIM.uf_max)
    free = (r.u_f_cmd > LIM.uf_min) & (r.u_f_cmd < LIM.uf_max)
    assert np.array_equal(r.u_f[free], r.u_f_cmd[free])


@pytest.mark.parametrize("case, name", [("1", "backstepping"), ("2", "immersion_invariance")])
def test_limited_run_agrees_across_integrators(case, name):
    """LSODA (implicit/explicit switching) and DOP853 (explicit) on the same hybrid model agree."""
    a = simulate(case, name, limits=True)
    b = simulate(case, name, limits=True, method="DOP853", rtol=1e-10, atol=1e-12)
    assert a.status == b.status
    n = min(len(a.t), len(b.t))
    assert np.max(np.abs(a.states[:n] - b.states[:n])) < 1e-4
    for k in a.limit_time:
        assert a.limit_time[k] == pytest.approx(b.limit_time[k], abs=1e-3)


def test_tight_limits_saturate_without_failing():
    """Bounds just around the equilibrium: the actuators sit at their bounds most of the time, no chattering stop."""
    eq = P.equilibrium()
    lim = Limits(0.9 * eq.u_f, 1.1 * eq.u_f, 0.95 * eq.B_L, 1.05 * eq.B_L)
    r = simulate("1", "backstepping_like", limits=lim)
    assert r.status != "failed", r.message
    assert r.limit_time["u_f_upper"] + r.limit_time["u_f_lower"] > 0.5
    assert np.all((r.B_L >= lim.bl_min - 1e-9) & (r.B_L <= lim.bl_max + 1e-9))


def test_limit_time_of_modes_sums_intervals():
    pieces = [(0.0, 1.0, (FREE, FREE)), (1.0, 1.5, (UPPER, FREE)), (1.5, 2.0, (UPPER, LOWER)), (2.0, 3.0, (LOWER, UPPER))]
    assert limit_time_of_modes(pieces) == {"u_f_lower": 1.0, "u_f_upper": 1.0, "B_L_lower": 0.5, "B_L_upper": 1.0}
