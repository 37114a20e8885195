"""The Lyapunov claims of the I&I reconstruction (smib_analysis.checks.lyapunov.immersion): invariance residuals,
the full law's error dynamics."""

from __future__ import annotations

import sympy as sp

from smib_analysis import model, symbols as S
from smib_analysis.checks.engine import exact_difference
from smib_analysis.controllers import get_controller, immersion_invariance as ii
from smib_analysis.controllers.base import GENERIC_SYMBOLS, closed_loop_rate, generic_model
from tests.helpers import value_at


def test_ii_invariance_residuals_are_zero():
    fg, gg = generic_model()
    k1, k2, l1, l2 = get_controller("immersion_invariance").gain_symbols
    parts = ii.law_parts(fg, gg)
    z1, z2 = ii.off_manifold(root=True)
    F3, F4, G31, G41, G42 = GENERIC_SYMBOLS
    x3dot = F3 + G31 * parts["v1"]
    x4dot = F4 + G41 * parts["v1"] + G42 * parts["v2"]
    pi = S.x3 + S.x4 - z1
    z1dot = x3dot + x4dot - (sp.diff(pi, S.x1) * fg[0] + sp.diff(pi, S.x2) * fg[1])
    assert exact_difference(z1dot + l1 * z1) == 0
    dv = parts["dvt"]
    z2dot = dv[0] * fg[0] + dv[1] * x3dot + dv[2] * parts["sdot"] - dv[2] * x3dot
    assert exact_difference(z2dot + l2 * z2) == 0
    assert exact_difference(fg[1] + k1 * S.x1 + k2 * S.x2 + z1 / S.M) == 0


def test_ii_full_law_on_derived_model_gives_dz_equal_minus_lambda_z_numerically():
    c = get_controller("immersion_invariance")
    f, g = model.derived_fg()
    u = c.law_from(f, g)
    z1, z2 = ii.off_manifold()
    l1, l2 = c.gain_symbols[2:]
    for z, lam in ((z1, l1), (z2, l2)):
        r = closed_loop_rate(z, f, g, u) + lam * z
        assert abs(value_at(r, "immersion_invariance")) < 1e-9 * max(1.0, abs(value_at(lam * z, "immersion_invariance")))
