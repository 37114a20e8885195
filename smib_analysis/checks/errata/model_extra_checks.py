"""Errata checks of the unnumbered Section 2/4 items: V_t formula, D, x_e, parameter list, T_r, delta_e."""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import sympy as sp
from scipy.optimize import brentq

from ... import model
from ... import symbols as S
from ...transcription import PRINTED, REFS
from ..corrections import judge
from ..engine import TOLERANCE, compare
from ..numeric import numeric_eval, sample_env
from ..record import AMBIGUOUS, CONSISTENT, INCONSISTENT, MISPRINT, CheckRecord
from . import register_check
from .model_checks import resolve_x

__all__ = ["printed_vt_x", "derived_vt2_x"]

#: half a unit of the last printed digit of V_t = 0.9897 (pu)
VT_PRINT_TOL = 5e-5


def printed_vt_x():
    """The printed V_t formula with Delta resolved, in x (pu)."""
    return PRINTED["Sec. 2 V_t"].expr.xreplace({REFS["Delta"]: PRINTED["Sec. 2 Delta"].expr})


@lru_cache(maxsize=None)
def derived_vt2_x():
    """|V_t|^2 of the nodal solution, in x through the inverse of (2) (pu^2)."""
    return model.network_solution()["V_t2"].subs(model.inverse_map())


def _params():
    from ...parameters import PlantParameters
    return PlantParameters()


@register_check
def check_vt_formula():
    """The printed V_t(x) vs the nodal SVC-bus voltage (compared as squares; both are positive)."""
    item = PRINTED["Sec. 2 V_t"]
    vt = printed_vt_x()
    rec = judge(item, derived_vt2_x(), printed=vt**2, note="compared as V_t^2 (exact), Delta resolved")
    direct = compare(vt, sp.sqrt(derived_vt2_x()), exact=False)
    return CheckRecord(rec.equation, rec.item, vt, sp.sqrt(derived_vt2_x()), rec.verdict, rec.correction,
                       rec.note + f"; V_t itself: numeric residual {direct.residual:.1e}", rec.residual,
                       {**rec.details, "residual_unsquared": direct.residual})


@register_check
def check_vt_value():
    """V_t(x_e) from the printed formula vs Equilibrium.V_t and the stated 0.9897 pu."""
    item = PRINTED["Sec. 4 V_t"]
    p = _params()
    env = S.parameter_values(p)
    env.update(dict(zip(S.X, p.equilibrium().x)))
    v_formula = float(numeric_eval(printed_vt_x(), env))
    v_eq = p.equilibrium().V_t
    stated = float(item.expr)
    diff = v_formula - stated
    ok = abs(diff) <= VT_PRINT_TOL and abs(v_formula - v_eq) < TOLERANCE * max(abs(v_formula), abs(v_eq))
    note = (f"printed V_t formula at x_e: {v_formula:.6f} pu; Equilibrium.V_t (phasor divider): {v_eq:.6f} pu "
            f"(difference {v_formula - v_eq:.1e}); stated 0.9897 pu, difference {diff:+.2e} pu "
            f"({'within' if abs(diff) <= VT_PRINT_TOL else 'outside'} the printed rounding {VT_PRINT_TOL:g})")
    return CheckRecord(item.equation, item.label, item.expr, v_formula, CONSISTENT if ok else INCONSISTENT,
                       None, note, abs(diff) / stated,
                       {"V_t_formula": v_formula, "V_t_equilibrium": v_eq, "difference": diff})


@register_check
def check_delta_e():
    """delta_e = 0.4964 vs the angle at which P_m = 1 pu gives V_t = 0.9897 pu."""
    item = PRINTED["Sec. 4 delta_e"]
    p = _params()
    vals = S.parameter_values(p)
    vt2 = model.network_solution()["V_t2"].subs(S.B_L, S.B_C)

    def vt(d):
        env = dict(vals)
        env.update({S.delta: d, S.E: p.P_m * p.X_dS_prime / (p.V_inf * math.sin(d))})
        return math.sqrt(float(numeric_eval(vt2, env)))

    target = float(PRINTED["Sec. 4 V_t"].expr)
    roots = {}
    for lab, v in (("lo", target - VT_PRINT_TOL), ("mid", target), ("hi", target + VT_PRINT_TOL)):
        roots[lab] = brentq(lambda d: vt(d) - v, 0.2, 1.2, xtol=1e-14)
    lo, hi = sorted((roots["lo"], roots["hi"]))
    printed = float(item.expr)
    inside = lo - 5e-5 <= printed <= hi + 5e-5
    note = (f"with P_m = 1, V_inf = 1, B_L = B_C: V_t(delta) = 0.9897 at delta = {roots['mid']:.5f} rad "
            f"(printed 0.4964, difference {printed - roots['mid']:+.1e} rad); V_t in 0.9897 +- {VT_PRINT_TOL:g} "
            f"gives delta in [{lo:.5f}, {hi:.5f}] rad; V_t(0.4964) = {vt(printed):.6f} pu")
    return CheckRecord(item.equation, item.label, item.expr, roots["mid"], CONSISTENT if inside else INCONSISTENT,
                       None, note, abs(printed - roots["mid"]) / printed,
                       {"delta_for_Vt": roots["mid"], "interval": (lo, hi)})


@register_check
def check_region():
    """D = {0 < x1 < pi/2}: does it contain x_e, and which minimal edit makes it a valid region?"""
    item = PRINTED["Sec. 2 D"]
    rel = item.expr
    de = float(_params().delta_e)
    contains_xe = bool(rel.subs({S.x1: 0}))
    # derived validity: g31 = V sin(x1 + delta_e)/X'_dSigma != 0 and E = x3 X'dS/(V sin) > 0 need
    # sin(x1 + delta_e) > 0 on the whole region
    valid = S.V * sp.sin(S.x1 + S.delta_e) / S.X_dSp > 0
    grid = np.linspace(-math.pi, math.pi, 721)
    env = sample_env(40, seed=3)
    des = np.concatenate([[de], env[S.delta_e]])

    x1g, deg = np.meshgrid(grid, des[:8])
    genv = {S.x1: x1g.ravel(), S.delta_e: deg.ravel(), S.V: 1.0, S.X_dSp: 1.0}
    valid_g = numeric_eval(valid, genv)

    def acceptable(r):
        if not bool(numeric_eval(r, {S.x1: 0.0, S.delta_e: de})):
            return False
        inside = numeric_eval(r, genv)
        per_de = inside.reshape(x1g.shape).any(axis=1).all()
        return bool(per_de and np.all(valid_g[inside]))

    cands = [(f"replace x1 by x1 + {q}", rel.xreplace({S.x1: S.x1 + q})) for q in (S.delta_e,)]
    for k, (lhs, rhs) in enumerate([(a.lhs, a.rhs) for a in rel.args]):
        for b_old in (lhs, rhs):
            if b_old.is_number:
                for shift in (-S.delta_e, S.delta_e):
                    cands.append((f"replace bound {b_old} by {b_old + shift}",
                                  rel.xreplace({b_old: b_old + shift}) if b_old != 0 else
                                  sp.And(*[r.xreplace({sp.Integer(0): shift}) if i == k else r
                                           for i, r in enumerate(rel.args)])))
    ok = [(d, r) for d, r in cands if acceptable(r)]
    note = (f"x_e (x1 = 0) {'is' if contains_xe else 'is not'} in the printed D (strict inequality 0 < x1); "
            f"the model needs sin(x1 + delta_e) > 0 (g31 != 0, E > 0) on D. Size-1 edits that contain x_e "
            f"and keep that: {[d for d, _ in ok]}; the first is reported")
    if contains_xe:
        return CheckRecord(item.equation, item.label, rel, valid, CONSISTENT, None, note, None)
    verdict = MISPRINT if ok else INCONSISTENT
    return CheckRecord(item.equation, item.label, rel, valid, verdict, ok[0][1] if ok else None, note, None,
                       {"contains_x_e": contains_xe, "alternatives": {d: r for d, r in ok}})


@register_check
def check_equilibrium():
    """x_e = [0, 0, P_m, 0] is an equilibrium of (6) with the inputs u_f0, u_r0."""
    item = PRINTED["Sec. 2 x_e"]
    p = _params()
    eq = p.equilibrium()
    env = S.parameter_values(p)
    env.update(dict(zip(S.X, [float(v.subs(S.P_m, p.P_m)) for v in item.expr])))
    env.update({S.u_f: eq.u_f, S.u_r: eq.u_r})
    env.update({S.v1: eq.u_f / p.T_d0, S.v2: eq.u_r / p.T_r})
    xd = model.x_dynamics()
    res = [abs(float(numeric_eval(e, env))) for e in xd]
    # f(x_e) + g(x_e) u_0 = 0 judged against the size of f and g u (the engine's relative measure)
    f, g = model.derived_fg()
    rel = compare(f, -(g * sp.Matrix([S.v1, S.v2])), env=env, exact=False).residual
    rows12 = [sp.simplify(PRINTED[k].expr.subs(dict(zip(S.X, item.expr)))) for k in ("(6) dx1/dt", "(6) dx2/dt")]
    phys = [float(numeric_eval(v, env)) for v in model.inverse_map().values()]
    ok = rel < TOLERANCE and all(r == 0 for r in rows12)
    note = (f"printed rows 1-2 of (6) at x_e: {rows12} (exact); derived dx/dt at x_e with u_f0 = {eq.u_f:.4f}, "
            f"u_r0 = {eq.u_r:.4f}: max |.| = {max(res):.1e} (relative to |f|, |g u|: {rel:.1e}); x_e maps to "
            f"(delta, omega, E, B_L) = "
            f"({phys[0]:.4f}, {phys[1]:.2f}, {phys[2]:.4f}, {phys[3]:.4f})")
    return CheckRecord(item.equation, item.label, item.expr, tuple(eq.x), CONSISTENT if ok else INCONSISTENT,
                       None, note, rel)


@register_check
def check_parameter_list():
    """The printed Section 4 values vs PlantParameters.paper() (and P_ee = P_m, B_L0 = B_C vs x_e)."""
    from ...parameters import PlantParameters
    p = PlantParameters.paper()
    fields = {"Sec. 4 D": p.D, "Sec. 4 H": p.H, "Sec. 4 f": p.f, "Sec. 4 T'_0": p.T_d0, "Sec. 4 V_inf": p.V_inf,
              "Sec. 4 X_d": p.X_d, "Sec. 4 X'_d": p.X_d_prime, "Sec. 4 X_T": p.X_T, "Sec. 4 X_L": p.X_L,
              "Sec. 4 delta_e": p.delta_e, "Sec. 4 P_ee = P_m": p.P_m, "Sec. 4 B_L0 = B_C": p.B_L0}
    bad = {k: (float(PRINTED[k].expr), v) for k, v in fields.items() if float(PRINTED[k].expr) != v}
    bad.update({} if p.B_C == float(PRINTED["Sec. 4 B_L0 = B_C"].expr) else {"B_C": p.B_C})
    u_r0 = sp.solve(model.physical_rhs()[3].subs(S.B_L, PRINTED["(5) B_L"].expr.subs(S.x4, 0)), S.u_r)[0]
    note = (f"{len(fields)} printed values vs PlantParameters.paper(): "
            f"{'all equal' if not bad else 'differ: ' + str(bad)}. B_L0 = B_C: the equilibrium SVC input "
            f"(stable lag, B_L = B_L(x_e) = B_C by (5)) is u_r0 = {u_r0}, zero exactly when B_L0 = B_C, and x4e = P_svce = 0 needs "
            f"B_L = B_C; P_ee = P_m is x3e = P_m")
    item = PRINTED["Sec. 4 P_ee = P_m"]
    return CheckRecord("Sec. 4", "Sec. 4 parameter list", {k: PRINTED[k].expr for k in fields},
                       fields, CONSISTENT if not bad else INCONSISTENT, None, note, None,
                       {"u_r0": u_r0, "P_ee_item": item.latex})


@register_check
def check_tr():
    """T_r printed twice (0.2 and 0.02): both readings and what the choice changes."""
    from ...controllers import get_controller
    from ...parameters import TR_READINGS
    first, second = PRINTED["Sec. 4 T_r (first)"], PRINTED["Sec. 4 T_r (second)"]
    pole = sp.diff(model.physical_rhs()[3], S.B_L)
    poles = {k: float(pole.subs(S.T_r, v)) for k, v in TR_READINGS.items()}
    ctrl = get_controller("backstepping_like")
    f, g = model.derived_fg()
    closed = sp.ImmutableMatrix(f) + sp.ImmutableMatrix(g) * ctrl.law()
    env = sample_env(100, seed=7, extra={s: (5.0, 15.0) for s in ctrl.gain_symbols})
    vals = {}
    for k, v in TR_READINGS.items():
        e = dict(env)
        e[S.T_r] = np.full(100, v)
        vals[k] = np.array([numeric_eval(c, e) for c in closed])
    scale = max(np.max(np.abs(v)) for v in vals.values())
    dev = float(np.max(np.abs(vals["first"] - vals["second"])) / scale)
    note = (f"printed T_r = {first.expr} s (line 2) and T_r = {second.expr} s (line 4). Verified: the open-loop "
            f"SVC pole -1/T_r is {poles['first']:+.0f} 1/s (first) or {poles['second']:+.0f} 1/s (second); "
            f"the closed loop of law (16) in x does not depend on T_r (relative difference of dx/dt between the "
            f"readings at 100 random points and gains: {dev:.1e}) because (16) commands u_r/T_r; u_r itself "
            f"scales with T_r. Package default: 'second' (0.02 s)")
    return CheckRecord("Sec. 4", "Sec. 4 T_r", (first.expr, second.expr), poles, AMBIGUOUS,
                       {"first": first.expr, "second": second.expr}, note, None,
                       {"open_loop_pole": poles, "closed_loop_relative_difference": dev})
