"""The Lyapunov claims of the backstepping law (19) (smib_analysis.checks.lyapunov.backstepping): the actual rate,
the printed (27), the consistent repair."""

from __future__ import annotations

from smib_analysis import model, symbols as S
from smib_analysis.checks.engine import exact_difference
from smib_analysis.controllers import backstepping as bs, get_controller
from smib_analysis.controllers.base import closed_loop_rate, generic_model
from tests.helpers import X_TEST, value_at


def test_backstepping_actual_rate_is_c2_over_m():
    # hand-derived: -c1 e1^2 - (c2/M) e2^2 - c3 e3^2 - c4 e4^2, on the concrete derived model
    c = get_controller("backstepping")
    c1, c2, c3, c4 = c.gain_symbols
    e1 = S.x1
    e2 = S.x2 + c1 * S.x1
    e3 = S.x3 - (S.M * e1 + c2 * e2 / 2 + S.P_m - S.D * S.x2)
    e4 = S.x4 - (c1 * S.M * S.x2 + c2 * e2 / 2)
    expected = -c1 * e1 ** 2 - c2 / S.M * e2 ** 2 - c3 * e3 ** 2 - c4 * e4 ** 2
    actual = c.lyapunov_rate()
    for x in (X_TEST, (-0.1, -0.5, 0.8, -0.1)):
        a, b = value_at(actual, "backstepping", x), value_at(expected, "backstepping", x)
        assert abs(a - b) < 1e-9 * abs(b)
        assert abs(a - value_at(c.lyapunov_rate_claim(), "backstepping", x)) > 1e-3 * abs(b)


def test_printed_27_is_not_the_actual_error_dynamics():
    c = get_controller("backstepping")
    f, g = model.derived_fg()
    u = c.law(lag="corrected")
    e = bs.errors("printed")
    edot = [closed_loop_rate(ei, f, g, u) for ei in e]
    c1, c2, c3, c4 = c.gain_symbols
    printed = [e[1] - c1 * e[0], -c2 * e[1] - e[2] - e[3], -c3 * e[2], -c4 * e[3]]   # (27) typed from the paper
    diffs = [abs(value_at(a - b, "backstepping")) for a, b in zip(edot, printed)]
    assert diffs[0] < 1e-9            # row 1 of (27) is right
    assert min(diffs[1:]) > 1e-3      # rows 2-4 are not
    # the hand-derived rows hold
    for a, b in zip(edot, bs.actual_error_dynamics("printed")):
        assert abs(value_at(a - b, "backstepping")) < 1e-8 * max(1.0, abs(value_at(b, "backstepping")))


def test_consistent_repair_makes_the_printed_rate_true():
    fg, gg = generic_model()
    c = get_controller("backstepping_consistent")
    r = closed_loop_rate(c.lyapunov(), fg, gg, c.law_from(fg, gg)) - c.lyapunov_rate_claim()
    assert exact_difference(r) == 0
