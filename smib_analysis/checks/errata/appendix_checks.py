"""Errata checks of the Appendix: state definition, (19)-(27), the claim after (26), gains.

Derivations: the error coordinates of :mod:`smib_analysis.controllers.backstepping`
with the printed ``x3*, x4*`` (in ``x``); rates along (6) with ``f3, f4, g31, g41,
g42`` as the symbols of :data:`~smib_analysis.transcription.REFS` (so every identity
is checked for any plant of the form (6)); the closed loop under the printed law
(19).  A printed item in ``e_i`` is compared after ``e_i -> e_i(x)``.  Items
outside the engine's one-edit grammar are tested by explicit, computed hypotheses:
(26)'s two symbol typos (``f_42 -> g_42``, ``T_0^0 -> T'_0``) together with the edit of
(24) that (26) inherits (:func:`corrected_26`).
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from ... import symbols as S
from ...controllers import backstepping as bs
from ...controllers import get_controller
from ...controllers.base import closed_loop_rate, x2_dot
from ...transcription import PRINTED, REFS
from ...transcription.appendix import C, E, F42, T00, P_ee, P_svce, V1, V2
from ..corrections import judge
from ..engine import compare
from ..numeric import sample_env
from ..record import AMBIGUOUS, MISPRINT, CheckRecord
from . import register_check

__all__ = ["ref_model", "env_app", "e_of_x", "record_24", "corrected_26", "TYPOS_26"]

R = REFS


@lru_cache(maxsize=None)
def env_app():
    """Sample points with gains, ``dx2/dt``, ``f, g`` symbols, ``P_e, P_svc, P_ee, P_svce``."""
    extra = {s: (0.5, 30.0) for s in C}
    extra.update({R["xdot2"]: (-5.0, 5.0), R["f3"]: (-3.0, 3.0), R["f4"]: (-3.0, 3.0),
                  R["g41"]: (-3.0, 3.0), R["g31"]: (0.5, 3.0), R["g42"]: (0.5, 3.0),
                  R["P_e"]: (0.3, 2.0), R["P_svc"]: (-0.3, 0.3), P_ee: (0.5, 1.5), P_svce: (-0.3, 0.3),
                  F42: (0.5, 3.0), T00: (1.0, 8.0)})
    return sample_env(200, 5, extra=extra)


def ref_model():
    """``(f, g)`` of (6) with ``f3, f4, g31, g41, g42`` the REFS symbols."""
    f = sp.ImmutableMatrix([S.x2, x2_dot(), R["f3"], R["f4"]])
    g = sp.ImmutableMatrix([[0, 0], [0, 0], [R["g31"], 0], [R["g41"], R["g42"]]])
    return f, g


def e_of_x() -> dict:
    """``{e_i: e_i(x)}`` with the printed virtual controls."""
    return dict(zip(E, bs.errors("printed")))


def _res(extra=None):
    """Resolve printed items: e_i(x), V1, V2 of the Appendix, dx2/dt of (6), and ``extra``."""
    e1, e2 = E[:2]
    out = {**e_of_x(), V1: e1 ** 2 / 2, V2: e1 ** 2 / 2 + e2 ** 2 / 2,
           R["xdot2"]: x2_dot()}
    out.update(extra or {})
    return out


def _rate(expr, u=(S.v1, S.v2)):
    f, g = ref_model()
    return closed_loop_rate(expr, f, g, u)


@register_check
def check_state_definition():
    """The Appendix's ``x3 = P_e - P_ee``, ``x4 = P_svc - P_svce`` vs the main text (x3 = P_e, x4 = P_svc)."""
    e3_at_xe = bs.errors("printed")[2].subs({S.x1: 0, S.x2: 0})
    rec3 = judge(PRINTED["App. x3 definition"], R["P_e"], env=env_app(),
                 note=f"derived: the main-text state x3 = P_e; the printed x3* contains P_m, so e3 = x3 - x3* "
                      f"vanishes at x_e only if x3_e = P_m (e3 at x1 = x2 = 0: {e3_at_xe}), i.e. x3 = P_e; with "
                      f"x3 = P_e - P_ee, x3_e = 0 and e3(x_e) = -P_m")
    rec4 = judge(PRINTED["App. x4 definition"], R["P_svc"], {P_svce: sp.Integer(0)}, env=env_app(),
                 note="P_svce = 0 at x_e (B_L0 = B_C gives P_svc = 0), so the shift is void")
    return [rec3, rec4]


@lru_cache(maxsize=None)
def record_24() -> CheckRecord:
    """The record of (24) (judged once: the correction of (26) reuses its edit)."""
    e = bs.errors("printed")
    return judge(PRINTED["(24) dV2/dt"], _rate((e[0] ** 2 + e[1] ** 2) / 2), _res(), env=env_app(),
                 note="x3, x4 in dV2/dt written as e3 + x3*, e4 + x4* (printed x3*, x4*)")


@register_check
def check_steps_1_2():
    """(20)-(24) along (6) with the printed x2*, x3*, x4*."""
    e = bs.errors("printed")
    env = env_app()
    ed1, ed2 = _rate(e[0]), _rate(e[1])
    v1d = _rate(e[0] ** 2 / 2)
    v2d = _rate((e[0] ** 2 + e[1] ** 2) / 2)
    out = [judge(PRINTED["App. e2"], e[1], env=env),
           judge(PRINTED["(20) de1/dt"], ed1, _res(), env=env),
           judge(PRINTED["(21) dV1/dt"], v1d, _res(), env=env),
           judge(PRINTED["(21) dV1/dt (expanded)"], v1d, _res(), env=env),
           judge(PRINTED["(22) de2/dt"], ed2, _res(), env=env),
           judge(PRINTED["(23) dV2/dt"], v2d, _res(), env=env),
           record_24()]
    return out


@register_check
def check_law_19():
    """(19) vs the law derived from V3 of (25) (de3 = e2/M - c3 e3, de4 = e2/M - c4 e4)."""
    f, g = ref_model()
    law = bs.derive_law("printed", f, g)
    env = env_app()
    return [judge(PRINTED["(19) u_f/T'_0"], law[0], _res(), env=env),
            judge(PRINTED["(19) u_r/T_r"], law[1], _res({S.v1: PRINTED["(19) u_f/T'_0"].expr}), env=env,
                  note="u_f/T'_0 inside resolved by the first line of (19)")]


#: the two symbol typos of (26): ``f_42`` for ``g_42`` and ``T_0^0`` for ``T'_0``
TYPOS_26 = {F42: R["g42"], T00: S.T0}


def corrected_26():
    """(26) corrected: its two symbol typos and the edit of (24), which it inherits.

    (26) is ``dV3/dt = dV2/dt + e3 de3/dt + e4 de4/dt`` with (24)'s ``-e2 (e3 + e4)/M``
    moved into the two brackets: its head ``-c1 e1^2 - c2 e2^2`` is (24)'s, so the
    correction of (24) (:func:`record_24`) applies to it unchanged.
    """
    r24 = record_24()
    edit24 = 0 if r24.correction is None else r24.correction - PRINTED["(24) dV2/dt"].expr
    return PRINTED["(26) dV3/dt"].expr.xreplace(TYPOS_26) + edit24


@register_check
def check_eq26_and_claim():
    """(26) against the full dV3/dt along (6), and the claim dV3/dt = -sum c_i e_i^2 under (19)."""
    e = bs.errors("printed")
    env = env_app()
    out = []
    item = PRINTED["(26) dV3/dt"]
    # the full dV3/dt along (6) for any input u_f, u_r, and (24) as printed + e3 de3/dt + e4 de4/dt
    u = (S.u_f / S.T0, S.u_r / S.T_r)
    truth = _rate(sum(ei ** 2 for ei in e) / 2, u)
    v24 = PRINTED["(24) dV2/dt"].expr.xreplace(e_of_x())
    rel24 = v24 + e[2] * _rate(e[2], u) + e[3] * _rate(e[3], u)
    rec = judge(item, truth, _res(), env=env, max_size=1)
    typos_only = item.expr.xreplace(TYPOS_26)
    cmp_rel = compare(typos_only, rel24, _res(), env)
    cmp_typos = compare(typos_only, truth, _res(), env, exact=False)
    fixed = corrected_26()
    cmp_fix = compare(fixed, truth, _res(), env)
    if rec.verdict != "consistent" and cmp_fix.equal:
        edit24 = record_24().details.get("correction_edit", "none")
        note = (f"{rec.note}; three edits make it equal: f_42 -> g_42, T_0^0 -> T'_0 and (24)'s own correction "
                f"({edit24}; (26)'s head -c1 e1^2 - c2 e2^2 is (24)'s); then {cmp_fix.opinions()}. With the two "
                f"typos fixed alone it equals (24) as printed + e3 de3/dt + e4 de4/dt (exact {cmp_rel.symbolic}, "
                f"numeric {cmp_rel.residual:.1e}) and differs from the true dV3/dt by {cmp_typos.residual:.2e}")
        rec = CheckRecord(item.equation, item.label, item.expr, truth, MISPRINT, fixed, note, rec.residual,
                          {"correction_edit": f"f_42 -> g_42, T_0^0 -> T'_0, and (24)'s edit: {edit24}",
                           "correction_size": 3, "corrected_exact_zero": cmp_fix.symbolic,
                           "corrected_residual": cmp_fix.residual, "residual_typos_only": cmp_typos.residual,
                           "typos_only_is_24_plus_e3de3_e4de4": cmp_rel.equal})
    out.append(rec)
    law = get_controller("backstepping").law_from(*ref_model())
    actual = _rate(sum(ei ** 2 for ei in e) / 2, law)
    out.append(judge(PRINTED["App. dV3/dt claim"], actual, _res(), env=env,
                     note="derived: dV3/dt under (19) with the printed x3*, x4*"))
    return out


@register_check
def check_eq27():
    """(27) rows vs the closed-loop error dynamics under (19)."""
    e = bs.errors("printed")
    law = get_controller("backstepping").law_from(*ref_model())
    env = env_app()
    return [judge(PRINTED[f"(27) de{i}/dt"], _rate(e[i - 1], law), _res(), env=env, max_size=1,
                  note="derived: de_i/dt = grad e_i . (f + g u) under (19)") for i in range(1, 5)]


@register_check
def check_gains():
    """The printed gains vs :class:`~smib_analysis.controllers.backstepping.BacksteppingGains` defaults."""
    g = bs.BacksteppingGains()
    return [judge(PRINTED[f"App. gain {n}"], sp.Float(getattr(g, n)), env=env_app(),
                  note="the package's default gains of 'backstepping'") for n in ("c1", "c2", "c3", "c4")]


@register_check
def check_virtual_controls():
    """x3*, x4*: (24) as printed holds with them only if their c2 e2/2 terms are scaled by M (two readings)."""
    env = env_app()
    c1, c2 = C[:2]
    e1, e2 = E[:2]
    p24 = PRINTED["(24) dV2/dt"].expr
    out = []
    rates = {}
    for variant in ("printed", "consistent"):
        e = bs.errors(variant)
        v2d = _rate((e[0] ** 2 + e[1] ** 2) / 2)
        rates[variant] = compare(p24.xreplace(dict(zip(E, e))), v2d, env=env)
    alt24 = -c1 * e1 ** 2 - c2 / S.M * e2 ** 2 - e2 / S.M * (E[2] + E[3])
    e = bs.errors("printed")
    alt_ok = compare(alt24.xreplace(dict(zip(E, e))), _rate((e[0] ** 2 + e[1] ** 2) / 2), env=env)
    scaled = bs.VIRTUAL_CONTROLS["consistent"]()
    for k, label in enumerate(("App. x3*", "App. x4*")):
        item = PRINTED[label]
        printed_x = item.expr.xreplace({e1: S.x1, e2: S.x2 + c1 * S.x1})
        same = compare(printed_x, bs.VIRTUAL_CONTROLS["printed"]()[k], env=env)
        note = (f"the printed {label[5:]} (= the package's 'printed' variant: {same.equal}) and (24) as printed "
                f"cannot both hold: with the printed x3*, x4* (24) holds: {rates['printed'].equal} (residual "
                f"{rates['printed'].residual:.2e}), while (24) with -(c2/M) e2^2 holds: {alt_ok.equal}; with the "
                f"c2 e2/2 terms scaled by M (24) holds: {rates['consistent'].equal}. Readings: 'keep (24)' -> "
                f"{scaled[k]}; 'keep x*' -> (24) becomes {alt24}")
        out.append(CheckRecord(item.equation, item.label, item.expr, scaled[k], AMBIGUOUS,
                               {"keep (24)": scaled[k], "keep x*": alt24}, note, rates["printed"].residual,
                               {"x24_holds_printed": rates["printed"].equal,
                                  "x24_holds_scaled": rates["consistent"].equal}))
    return out
