"""The Lyapunov claim of law (16) (smib_analysis.checks.lyapunov.law16): the rate (17) on the corrected model, not
on the printed one."""

from __future__ import annotations

import sympy as sp

from smib_analysis import model, symbols as S
from smib_analysis.checks.engine import exact_difference
from smib_analysis.checks.lyapunov import printed_fg
from smib_analysis.controllers import get_controller
from smib_analysis.controllers.base import closed_loop_rate
from tests.helpers import value_at


def test_rate_of_16_is_17_on_the_corrected_model_exactly():
    c = get_controller("backstepping_like")
    f, g = model.derived_fg()
    r = closed_loop_rate(c.lyapunov(), f, g, c.law_from(f, g)) - c.lyapunov_rate_claim()
    assert exact_difference(r) == 0
    assert abs(value_at(r, "backstepping_like")) < 1e-9


def test_rate_of_16_is_not_17_with_the_printed_model_inside_the_law():
    c = get_controller("backstepping_like")
    f, g = model.derived_fg()
    fp, gp = printed_fg()
    r = closed_loop_rate(c.lyapunov(), f, g, c.law_from(fp, gp)) - c.lyapunov_rate_claim()
    claim = value_at(c.lyapunov_rate_claim(), "backstepping_like")
    assert abs(value_at(r, "backstepping_like")) > 1e-3 * abs(claim)
    # the printed f3 is the derived one plus b V sin(x1+de) cos(x1+de)/X'dS (factor 2 on the last term)
    th = S.x1 + S.delta_e
    extra = S.expand_definitions(S.b * S.V * sp.sin(th) * sp.cos(th) / S.X_dSp)
    assert exact_difference(fp[2] - f[2] - extra) == 0


def test_printed_lag_breaks_17():
    c = get_controller("backstepping_like")
    f, g = model.derived_fg()
    fl, gl = model.derived_fg(lag="printed")
    r = closed_loop_rate(c.lyapunov(), fl, gl, c.law_from(f, g)) - c.lyapunov_rate_claim()
    assert abs(value_at(r, "backstepping_like")) > 1e-3
