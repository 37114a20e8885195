"""Errata checks of Section 3, (8)-(17): each printed step of the backstepping-like design vs its derivation.

The derivation uses only the chain rule along (6): ``dx1/dt = x2``; ``dx2/dt``,
``dx3/dt``, ``dx4/dt`` stay symbols (:data:`~smib_analysis.transcription.REFS`
``xdot2..4``) so that each line is checked as the algebraic step it is;
``P, Q, P~, Q~`` are the placeholders of :mod:`smib_analysis.transcription.section3`,
and ``dP/dt``, ``dQ/dt`` are derived from (12).  Where ``dx2/dt`` must be the
plant's (the cross term of (13)), it is resolved by row 2 of (6).  The
definitions (7), (9), (11), (12) are the design's choices and get no verdict.

Verdicts come from :func:`smib_analysis.checks.corrections.judge` (exact + numeric +
correction search).  Two printed errors lie outside the engine's one-edit grammar
and are tested here by an explicit, computed hypothesis: the cross term missing
in the first line of (13) (printed + ``(c1 x1 + x2)(P + Q)`` compared with the
derivation), and the ``x2/3`` that occurs in *both* brackets of the second line of
(13) (every ``1/3`` replaced by each constant of the grammar in turn).
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from ... import symbols as S
from ...controllers.base import x2_dot
from ...transcription import PRINTED, REFS
from ...transcription.section3 import C, C_PRINTED, CAL
from ..corrections import CONSTANT_FACTORS, judge
from ..engine import compare
from ..numeric import sample_env
from ..record import MISPRINT, CheckRecord
from . import register_check

__all__ = ["derived_rates", "env3"]

R = REFS
_c1, _c2, _c3 = C
_P, _Q, _Pt, _Qt, _Pd, _Qd = (CAL[k] for k in ("P", "Q", "Ptilde", "Qtilde", "Pdot", "Qdot"))


@lru_cache(maxsize=None)
def env3():
    """Sample points with the gains, the printed ``c``, ``dx_i/dt``, ``P, Q, P~, Q~`` and ``f, g`` symbols."""
    extra = {s: (0.5, 30.0) for s in (*C, C_PRINTED)}
    extra.update({R[f"xdot{i}"]: (-5.0, 5.0) for i in (2, 3, 4)})
    extra.update({s: (-3.0, 3.0) for s in CAL.values()})
    extra.update({R["f3"]: (-3.0, 3.0), R["f4"]: (-3.0, 3.0), R["g41"]: (-3.0, 3.0),
                  R["g31"]: (0.5, 3.0), R["g42"]: (0.5, 3.0)})
    return sample_env(200, 3, extra=extra)


def _rate(expr):
    """``d expr/dt`` by the chain rule, ``dx1/dt = x2``, ``dx2..4/dt`` as symbols."""
    xd = [S.x2, R["xdot2"], R["xdot3"], R["xdot4"]]
    return sum(sp.diff(expr, xi) * xd[i] for i, xi in enumerate(S.X))


@lru_cache(maxsize=None)
def derived_rates() -> dict:
    """Derived counterparts (see the module docstring)."""
    z = _c1 * S.x1 + S.x2
    P12, Q12 = PRINTED["(12) P"].expr, PRINTED["(12) Q"].expr
    Pdot, Qdot = _rate(P12), _rate(Q12)
    v1 = _rate(S.x1 ** 2 / 2)
    v2 = _rate(S.x1 ** 2 / 2 + z ** 2 / 2)
    head = -_c1 * S.x1 ** 2 - z ** 2
    # (13): dV3/dt = dV2/dt + P dP/dt + Q dQ/dt, with dV2/dt = head + z (P + Q) once dx2/dt is the plant's
    v3 = v2 + _P * Pdot + _Q * Qdot
    return {"dV1": v1, "dV2": v2, "dV3": v3, "Pdot": Pdot, "Qdot": Qdot,
            "Ptilde": _c2 * _P + z + Pdot + R["xdot3"] / S.M,
            "Qtilde": _c3 * _Q + z + Qdot + R["xdot4"] / S.M, "head": head, "z": z}


def _plant_x2():
    return {R["xdot2"]: x2_dot()}


def _pq_values():
    return {_P: PRINTED["(12) P"].expr, _Q: PRINTED["(12) Q"].expr}


@register_check
def check_eq8():
    """(8): dV1/dt = x1 x2 = -c1 x1^2 + x1 (c1 x1 + x2)."""
    d = derived_rates()
    return [judge(PRINTED["(8) dV1/dt"], d["dV1"], env=env3()),
            judge(PRINTED["(8) dV1/dt (split)"], d["dV1"], env=env3())]


@register_check
def check_eq10():
    """(10): the three members of the dV2/dt chain (the last with the printed 'c')."""
    d = derived_rates()
    res = {R["xdot1"]: S.x2}
    out = [judge(PRINTED["(10) line 1"], d["dV2"], res, env=env3(), note="dx1/dt resolved by x2"),
           judge(PRINTED["(10) line 2"], d["dV2"], env=env3())]
    item = PRINTED["(10) line 3"]
    rec = judge(item, d["dV2"], env=env3(), max_size=1)
    if rec.verdict != "consistent":
        # the bare 'c' is not a symbol of the derivation's kinds: try each design constant for it
        for ci in C:
            cmp = compare(item.expr.xreplace({C_PRINTED: ci}), d["dV2"], env=env3())
            if cmp.equal:
                rec = CheckRecord(item.equation, item.label, item.expr, d["dV2"], MISPRINT,
                                  item.expr.xreplace({C_PRINTED: ci}),
                                  rec.note + f"; reading the printed 'c' as {ci} makes it equal (exact "
                                  f"{cmp.symbolic}, numeric residual {cmp.residual:.1e})", rec.residual,
                                  {"correction_edit": f"replace c by {ci}"})
                break
    out.append(rec)
    return out


@register_check
def check_eq13():
    """(13): first member (cross term), second member (x2/3), third member (with (14))."""
    d = derived_rates()
    env = env3()
    # derived dV3/dt with dx2/dt of the plant and P, Q of (12): the exact value of each member
    full = {**_plant_x2(), **_pq_values(), _Pd: d["Pdot"], _Qd: d["Qdot"]}
    truth = d["dV3"].xreplace(full)
    out = []
    item = PRINTED["(13) line 1"]
    base = judge(item, truth, full, env=env, note="P, Q of (12) and dx2/dt of (6) substituted")
    if base.verdict != "consistent":
        cross = d["z"] * (_P + _Q)
        fixed = item.expr + cross
        cmp = compare(fixed, truth, full, env)
        if cmp.equal:
            base = CheckRecord(item.equation, item.label, item.expr, truth, MISPRINT, fixed,
                               base.note + f"; adding the omitted cross term {cross} makes it equal "
                               f"(exact {cmp.symbolic}, numeric residual {cmp.residual:.1e})",
                               base.residual, {"correction_edit": f"add term {cross}"})
    out.append(base)
    item = PRINTED["(13) line 2"]
    rec = judge(item, truth, full, env=env, note="same substitution", max_size=1)
    if rec.verdict != "consistent":
        for k in CONSTANT_FACTORS:
            new = item.expr.xreplace({sp.Rational(1, 3): sp.Rational(1, 3) * k})
            if new == item.expr:
                continue
            cmp = compare(new, truth, full, env)
            if cmp.equal:
                rec = CheckRecord(item.equation, item.label, item.expr, truth, MISPRINT, new,
                                  rec.note + f"; replacing every 1/3 by {sp.Rational(1, 3) * k} (both brackets: "
                                  f"x2/3 -> x2*{sp.Rational(1, 3) * k}) makes it equal (exact {cmp.symbolic}, "
                                  f"numeric residual {cmp.residual:.1e})", rec.residual,
                                  {"correction_edit": f"x2/3 -> {sp.Rational(1, 3) * k} x2 in both brackets"})
                break
    out.append(rec)
    res14 = {_Pt: PRINTED["(14) P~"].expr, _Qt: PRINTED["(14) Q~"].expr, **full}
    out.append(judge(PRINTED["(13) line 3"], truth, res14, env=env, note="P~, Q~ of (14) substituted"))
    return out


@register_check
def check_eq14():
    """(14): P~, Q~ are what (13)'s third member needs given the derived dP/dt, dQ/dt."""
    d = derived_rates()
    return [judge(PRINTED["(14) P~"], d["Ptilde"], env=env3(),
                  note="derived P~ = c2 P + (c1 x1 + x2) + dP/dt + (dx3/dt)/M"),
            judge(PRINTED["(14) Q~"], d["Qtilde"], env=env3(),
                  note="derived Q~ = c3 Q + (c1 x1 + x2) + dQ/dt + (dx4/dt)/M")]


def _xdot_model():
    """``dx3/dt``, ``dx4/dt`` of (6) with ``f, g`` kept as the symbols of REFS."""
    return {R["xdot3"]: R["f3"] + R["g31"] * S.v1, R["xdot4"]: R["f4"] + R["g41"] * S.v1 + R["g42"] * S.v2}


@register_check
def check_eq15_to_17():
    """(15) from (13) with (6); (16) as the solution of the bracket equations; (17) as the closed-loop rate."""
    d = derived_rates()
    env = env3()
    line3 = d["head"] - _c2 * _P ** 2 - _c3 * _Q ** 2 + _P * (_Pt - R["xdot3"] / S.M) + _Q * (_Qt - R["xdot4"] / S.M)
    v15 = line3.xreplace(_xdot_model())
    out = [judge(PRINTED["(15) dV3/dt"], v15, env=env, note="(13) third member with dx3/dt, dx4/dt of (6)")]
    # (16): solve the two brackets of (15) for v1, then v2
    b3 = sp.expand(_Pt - (R["f3"] + R["g31"] * S.v1) / S.M)
    v1 = sp.solve(b3, S.v1)[0]
    b4 = sp.expand(_Qt - (R["f4"] + R["g41"] * S.v1 + R["g42"] * S.v2) / S.M)
    v2 = sp.solve(b4, S.v2)[0]
    out.append(judge(PRINTED["(16) u_f/T'_0"], v1, env=env, note="v1 solves the P-bracket of (15) = 0"))
    out.append(judge(PRINTED["(16) u_r/T_r"], v2, env=env,
                     note="v2 solves the Q-bracket of (15) = 0 (u_f/T'_0 kept as v1)"))
    v17 = v15.xreplace({S.v2: v2}).xreplace({S.v1: v1})
    out.append(judge(PRINTED["(17) dV3/dt"], sp.simplify(v17), env=env, note="(15) under (16)"))
    return out
