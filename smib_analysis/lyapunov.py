"""Symbolic checks of the Lyapunov claims: V-dot identities, definiteness, singular sets.

:func:`lyapunov_checks` returns one dict per claim,
``{"controller", "claim", "holds": bool, "residual": str | float}``.  Every verdict
is computed here, by two opinions:

* exact: ``sin(x1 + delta_e) -> s``, ``cos(x1 + delta_e) -> c``, then
  :func:`sympy.cancel` (a rational-function zero test; no use of ``s^2 + c^2 = 1``
  is needed by any identity below);
* numeric: the same difference at random points of the corrected region
  ``0 < x1 + delta_e < pi/2`` (``x3`` in (0.3, 2) pu, ``x4`` in (-0.3, 0.3) pu),
  random positive gains and nominal parameters, code from :mod:`smib_analysis.codegen`.

``holds`` is true only if both agree that the difference vanishes; for a
claim that fails, ``residual`` is the simplified difference (or the largest
relative numeric residual when no short closed form exists).

Most identities are tested on :func:`smib_analysis.controllers.base.generic_model`
(the structure of (6) with opaque ``f3, f4, g31, g41, g42``), which proves them
for every plant of that form, including the derived model; the model-specific
claims (printed vs corrected model, singular sets, V_t) use the concrete ``f, g``.

The "printed model" of the (16) check is the controller's internal model as printed:
``f3`` with the factor-2 term of (4), ``f4 = M~ f3 + N~ (B_L - B_L0)`` of (4) without
``1/T_r``, ``g`` of (4), ``M~, N~, B_L(x)`` of (5) (from
:data:`smib_analysis.transcription.PRINTED`); the plant is the derived, corrected
model.  A second variant keeps the law on the corrected model and puts it on the
plant with the printed (unstable) lag.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp

from . import model
from . import symbols as S
from .codegen import compile_expressions
from .controllers import get_controller
from .controllers import backstepping as bs
from .controllers import immersion_invariance as ii
from .controllers.backstepping_like import pq
from .controllers.base import GENERIC_SYMBOLS, closed_loop_rate, generic_model

__all__ = ["lyapunov_checks", "printed_fg", "exact_zero", "numeric_residual", "CHECKS", "NUMERIC_TOL"]

#: relative numeric residual below which a difference counts as zero
NUMERIC_TOL = 1e-8

_s, _c = sp.symbols("s_th c_th", real=True)
_th = S.x1 + S.delta_e
_SC = {sp.sin(_th): _s, sp.cos(_th): _c, sp.sin(2 * _th): 2 * _s * _c, sp.cot(_th): _c / _s,
       sp.tan(_th): _s / _c}


def _as_expr(value) -> sp.Expr:
    """A SymPy expression for an expression or a Python number (never parses strings)."""
    if isinstance(value, (int, float)):
        return sp.Integer(value) if isinstance(value, int) else sp.Float(value)
    return value


def exact_zero(expr) -> sp.Expr:
    """``expr`` with ``sin/cos(x1 + delta_e) -> s, c``, cancelled: 0 iff identically 0.

    The aggregates (``X'_dSigma, X_1, X_2, a, b``) are first kept as independent
    symbols (an identity in independent symbols holds for every value of them,
    and the test is much faster); only a nonzero result is re-tested with the
    aggregates replaced by their definitions.
    """
    e = _as_expr(expr)
    r = sp.cancel(e.xreplace(_SC))
    if r != 0 and r.free_symbols & set(S.DEFINITIONS):
        r = sp.cancel(S.expand_definitions(e).xreplace(_SC))
    return r


def _reduce_root(expr) -> sp.Expr:
    """Exact zero test for an expression in ``ROOT = Delta``: numerator reduced with ``ROOT^2 = Delta^2``."""
    num = sp.numer(sp.together(exact_zero(expr)))
    d2 = exact_zero(ii._delta_sq())
    poly = sp.Poly(num, ii.ROOT)
    even = sum(c * d2 ** (k // 2) for (k,), c in poly.terms() if k % 2 == 0)
    odd = sum(c * d2 ** (k // 2) for (k,), c in poly.terms() if k % 2 == 1)
    return sp.cancel(even) + ii.ROOT * sp.cancel(odd)


def _points(n, seed):
    from .parameters import PlantParameters
    p = PlantParameters()
    rng = np.random.default_rng(seed)
    de = p.delta_e
    x = np.column_stack([rng.uniform(-de + 0.05, np.pi / 2 - de - 0.05, n), rng.uniform(-2, 2, n),
                         rng.uniform(0.3, 2.0, n), rng.uniform(-0.3, 0.3, n)])
    return x, S.parameter_vector(p), rng


def numeric_residual(lhs, rhs=0, n: int = 12, seed: int = 1) -> float:
    """Largest ``|lhs - rhs| / max(|lhs|, |rhs|, 1e-12)`` at ``n`` random points (see module docstring).

    Gains and the opaque symbols of the generic model are drawn in (0.5, 30) and
    (-2, 2) (``G31, G42`` in (1, 3)); :data:`~smib_analysis.controllers.immersion_invariance.ROOT`
    is replaced by ``Delta``.
    """
    back = {ii.ROOT: sp.sqrt(ii._delta_sq())}
    lhs = S.expand_definitions(_as_expr(lhs).xreplace(back))
    rhs = S.expand_definitions(_as_expr(rhs).xreplace(back))
    known = set(S.X) | set(S.PARAM_ORDER)
    extra = tuple(sorted((lhs.free_symbols | rhs.free_symbols) - known, key=str))
    fn = compile_expressions([lhs, rhs], [S.X, S.PARAM_ORDER, extra], "math")
    xs, p, rng = _points(n, seed)
    worst = 0.0
    for x in xs:
        k = [rng.uniform(1, 3) if s in (GENERIC_SYMBOLS[2], GENERIC_SYMBOLS[4])
             else rng.uniform(-2, 2) if s in GENERIC_SYMBOLS else rng.uniform(0.5, 30) for s in extra]
        a, b = fn(x, p, k)
        worst = max(worst, abs(a - b) / max(abs(a), abs(b), 1e-12))
    return worst


def _short(expr, limit=400):
    text = str(expr)
    return text if len(text) <= limit else text[:limit] + " ..."


def _identity(controller, claim, lhs, rhs=0, exact=True, **num):
    """A claim ``lhs == rhs``: exact zero test (if ``exact``) and numeric second opinion."""
    rel = numeric_residual(lhs, rhs, **num)
    if exact:
        diff = exact_zero(_as_expr(lhs) - _as_expr(rhs))
        ok = diff == 0 and rel < NUMERIC_TOL
        residual = "0" if ok else (_short(sp.factor(diff)) if diff != 0 else f"numeric {rel:.3e}")
    else:
        ok = rel < NUMERIC_TOL
        residual = rel
    return {"controller": controller, "claim": claim, "holds": bool(ok), "residual": residual}


# ------------------------------------------------------------------ models
@lru_cache(maxsize=None)
def printed_fg():
    """``(f, g)`` of (4)-(5) exactly as printed (f3 with ``b V sin 2(x1+delta_e)/X'_dSigma``, f4 without 1/T_r)."""
    from .transcription import PRINTED, REFS as R
    defs = {R["Mt"]: PRINTED["(5) M~"].expr, R["Nt"]: PRINTED["(5) N~"].expr,
            R["g31"]: PRINTED["(4) g31"].expr, R["f3"]: PRINTED["(4) f3"].expr}
    bl = {S.B_L: PRINTED["(5) B_L"].expr}

    def res(e):
        return S.expand_definitions(_as_expr(e).xreplace(defs).xreplace(bl))
    f = [PRINTED["(4) f1"].expr, PRINTED["(4) f2"].expr, PRINTED["(4) f3"].expr, PRINTED["(4) f4"].expr]
    g = [[0, 0], [0, 0], [PRINTED["(4) g31"].expr, 0], [PRINTED["(4) g41"].expr, PRINTED["(4) g42"].expr]]
    return (sp.ImmutableMatrix([res(e) for e in f]),
            sp.ImmutableMatrix([[res(e) for e in row] for row in g]))


def _gains(name):
    return get_controller(name).gains_type.symbols()


# --------------------------------------------------------- law (16), V3 of (11)
def _checks_16():
    name = "backstepping_like"
    ctl = get_controller(name)
    c1, c2, c3 = _gains(name)
    V, claim = ctl.lyapunov(), ctl.lyapunov_rate_claim()
    out = []
    fg, gg = generic_model()
    out.append(_identity(name, "(17): dV3/dt = -c1 x1^2 - (c1x1+x2)^2 - c2 P^2 - c3 Q^2 for every plant of "
                               "form (6) (generic f3, f4, g31, g41, g42)",
                         closed_loop_rate(V, fg, gg, ctl.law_from(fg, gg)), claim))
    f, g = model.derived_fg()
    out.append(_identity(name, "(17) holds on the derived, corrected model",
                         closed_loop_rate(V, f, g, ctl.law_from(f, g)), claim))
    fp, gp = printed_fg()
    rate_p = closed_loop_rate(V, f, g, ctl.law_from(fp, gp))
    r = _identity(name, "(17) holds when the law uses the printed f, g of (4) (f3 factor 2, f4 without 1/T_r) "
                        "on the derived plant", rate_p, claim, exact=False)
    d3 = sp.factor(exact_zero(fp[2] - f[2]))
    r["residual"] = f"relative {r['residual']:.3e}; f3_printed - f3_derived = {d3}"
    out.append(r)
    fl, gl = model.derived_fg(lag="printed")
    out.append(_identity(name, "(17) holds on the plant with the printed (unstable) lag of (1), law on the "
                               "corrected model", closed_loop_rate(V, fl, gl, ctl.law_from(f, g)), claim,
                         exact=False))
    # linear z-dynamics
    P, Q = pq()
    z = sp.Matrix([S.x1, c1 * S.x1 + S.x2, P, Q])
    A = sp.Matrix([[-c1, 1, 0, 0], [-1, -1, 1, 1], [0, -1, -c2, 0], [0, -1, 0, -c3]])
    u = ctl.law_from(fg, gg)
    zdot = sp.Matrix([closed_loop_rate(zi, fg, gg, u) for zi in z])
    out.append(_identity(name, "closed loop in z = (x1, c1x1+x2, P, Q) is linear: dz/dt = A z, "
                               "A = [[-c1,1,0,0],[-1,-1,1,1],[0,-1,-c2,0],[0,-1,0,-c3]]",
                         sum(((zdot - A * z)[i]) ** 2 for i in range(4)), 0))
    # definiteness
    jac = z.jacobian(sp.Matrix(S.X))
    det = sp.simplify(jac.det())
    at_xe = [sp.simplify(zi.subs({S.x1: 0, S.x2: 0, S.x3: S.P_m, S.x4: 0})) for zi in z]
    ok = sp.simplify(det - 1 / S.M ** 2) == 0 and all(e == 0 for e in at_xe)
    out.append({"controller": name, "claim": "V3 of (11) is positive definite about x_e and radially unbounded "
                                             "(V3 = |z|^2/2, z affine in x, det dz/dx = 1/M^2, z(x_e) = 0)",
                "holds": bool(ok), "residual": f"det = {det}; z(x_e) = {at_xe}"})
    out.extend(_singular_set(name, f, g))
    return out


def _singular_set(name, f, g):
    """Where law (16) (and (19)) are undefined: g31 = 0 or g42 = 0 (and x3 = 0, where x -> E fails)."""
    out = []
    g31_form = S.V * _s / S.X_dSp
    g42_form = S.X1 * S.X2 * (S.x3 + S.x4) ** 2 / (S.X_dSp * S.x3)
    out.append(_identity(name, "singular set: g31 = V sin(x1+delta_e)/X'_dSigma, zero iff sin(x1+delta_e) = 0",
                         g[2, 0].xreplace(_SC), g31_form))
    out.append(_identity(name, "singular set: derived g42 = X1 X2 (x3+x4)^2/(X'_dSigma x3), zero iff x3 + x4 = 0 "
                               "(pole at x3 = 0)", g[3, 1], g42_form))
    from .parameters import PlantParameters
    de = PlantParameters().delta_e
    from .transcription import PRINTED
    d_printed = PRINTED["Sec. 2 D"].expr
    out.append({"controller": name, "claim": "x_e (x1 = 0) lies in the printed region D = {0 < x1 < pi/2}",
                "holds": bool(d_printed.subs(S.x1, 0)),
                "residual": f"{d_printed} at x1 = 0: x1 = 0 is on the boundary of the open interval"})
    lo, hi = de, np.pi / 2 + de   # range of x1 + delta_e on the printed D
    out.append({"controller": name, "claim": "g31 != 0 on the printed D (x1 + delta_e in (delta_e, pi/2 + delta_e)"
                                             " within (0, pi))",
                "holds": bool(0 <= lo and hi <= np.pi), "residual": f"x1 + delta_e in ({lo:.4f}, {hi:.4f})"})
    xs = {S.x1: 0.1, S.x2: 0.0, S.x3: 0.5, S.x4: -0.5}
    vals = S.parameter_values(PlantParameters())
    g42v = float(S.expand_definitions(g42_form).subs(vals).subs(xs))
    out.append({"controller": name, "claim": "the printed D excludes the g42 = 0 set (x3 + x4 = P_E = 0)",
                "holds": bool(abs(g42v) > 0), "residual": f"g42({tuple(xs.values())}) = {g42v:.3g}; D only "
                                                          "restricts x1"})
    out.append({"controller": name, "claim": "x_e lies in the corrected region 0 < x1 + delta_e < pi/2, where "
                                             "g31 != 0",
                "holds": bool(0 < de < np.pi / 2), "residual": f"delta_e = {de}"})
    return out


# --------------------------------------------------------------- Appendix
def _checks_backstepping():
    out = []
    fg, gg = generic_model()
    c1, c2, c3, c4 = _gains("backstepping")
    nu = sp.Matrix([S.v1, S.v2])
    for name, variant in (("backstepping", "printed"), ("backstepping_consistent", "consistent")):
        ctl = get_controller(name)
        V, u = ctl.lyapunov(), ctl.law_from(fg, gg)
        rate = closed_loop_rate(V, fg, gg, u)
        e = bs.errors(variant)
        if variant == "printed":
            out.append(_identity(name, "(19) as printed is the law derived from V3 of (25) with the printed "
                                       "x3*, x4* (de3 = e2/M - c3e3, de4 = e2/M - c4e4)",
                                 sum((sp.Matrix(u) - bs.derive_law("printed", fg, gg))[i] ** 2 for i in range(2))))
            out.append(_identity(name, "actual dV3/dt = -c1e1^2 - (c2/M)e2^2 - c3e3^2 - c4e4^2",
                                 rate, bs.actual_rate("printed")))
            rate_any = closed_loop_rate(V, fg, gg, nu)
            on = {S.x3: S.x3 - e[2], S.x4: S.x4 - e[3]}   # x3 = x3*, x4 = x4*
            out.append(_identity(name, "with the printed x3*, x4* no law achieves -sum c_i e_i^2: on e3 = e4 = 0, "
                                       "dV3/dt = -c1e1^2 - (c2/M)e2^2 for every input",
                                 rate_any.subs(on), (-c1 * e[0] ** 2 - c2 / S.M * e[1] ** 2).subs(on)))
        out.append(_identity(name, "claimed dV3/dt = -sum_i c_i e_i^2 (after (26))", rate,
                             ctl.lyapunov_rate_claim()))
        v2 = closed_loop_rate(sum(ei ** 2 for ei in e[:2]) / 2, fg, gg, u)
        out.append(_identity(name, "(24) as printed: dV2/dt = -c1e1^2 - c2e2^2 - e2(e3+e4)/M",
                             v2, -c1 * e[0] ** 2 - c2 * e[1] ** 2 - e[1] * (e[2] + e[3]) / S.M))
        edot = [closed_loop_rate(ei, fg, gg, u) for ei in e]
        act = bs.actual_error_dynamics(variant)
        out.append(_identity(name, "closed-loop error dynamics: de1 = e2 - c1e1, de2 = -e1 - k e2 - (e3+e4)/M, "
                                   f"de3 = e2/M - c3e3, de4 = e2/M - c4e4 (k = {'c2/M' if variant == 'printed' else 'c2'})",
                             sum((a - b) ** 2 for a, b in zip(edot, act))))
        pr = _printed_27(e)
        r = _identity(name, "(27) as printed is the closed-loop error dynamics",
                      sum((a - b) ** 2 for a, b in zip(edot, pr)))
        if not r["holds"]:   # state the difference in the error variables (actual - printed)
            es = sp.symbols("e1:5", real=True)
            k2 = c2 / S.M if variant == "printed" else c2
            act = (es[1] - c1 * es[0], -es[0] - k2 * es[1] - (es[2] + es[3]) / S.M,
                   es[1] / S.M - c3 * es[2], es[1] / S.M - c4 * es[3])
            pr_e = _printed_27(es)
            r["residual"] = "actual - (27) = " + str([sp.factor(a - b) for a, b in zip(act, pr_e)])
        out.append(r)
        jac = sp.Matrix(e).jacobian(sp.Matrix(S.X)).det()
        at_xe = [sp.simplify(ei.subs({S.x1: 0, S.x2: 0, S.x3: S.P_m, S.x4: 0})) for ei in e]
        out.append({"controller": name, "claim": "V3 of (25) is positive definite about x_e (e affine in x, "
                                                 "det de/dx = 1, e(x_e) = 0)",
                    "holds": bool(sp.simplify(jac - 1) == 0 and all(a == 0 for a in at_xe)),
                    "residual": f"det = {sp.simplify(jac)}; e(x_e) = {at_xe}"})
    return out


def _printed_27(e):
    """(27) as printed, with its e_i replaced by the error coordinates ``e``."""
    from .transcription import PRINTED
    es = sp.symbols("e1:5", real=True)
    gains = dict(zip(sp.symbols("c1:5", real=True, positive=True), _gains("backstepping")))
    sub = {**dict(zip(es, e)), **gains}
    return [PRINTED[f"(27) de{i}/dt"].expr.xreplace(sub) for i in range(1, 5)]


# ------------------------------------------------------------------- I&I
def _checks_ii():
    name = "immersion_invariance"
    out = []
    fg, gg = generic_model()
    k1, k2, l1, l2 = _gains(name)
    parts = ii.law_parts(fg, gg)
    z1, z2 = ii.off_manifold(root=True)
    F3, F4, G31, G41, G42 = GENERIC_SYMBOLS
    nu1 = sp.Symbol("nu1", real=True)
    # the z1 step holds for any v1: rebuild v2 of law_parts with an opaque v1
    v2_any = (parts["sdot"] - F3 - F4 - (G31 + G41) * nu1) / G42
    sdot_any = F3 + F4 + (G31 + G41) * nu1 + G42 * v2_any
    pi = S.x3 + S.x4 - z1
    pidot = sp.diff(pi, S.x1) * fg[0] + sp.diff(pi, S.x2) * fg[1]
    out.append(_identity(name, "dz1/dt = -lambda1 z1 (z1 = x3 + x4 - pi), for any v1", sdot_any - pidot, -l1 * z1))
    xd3 = F3 + G31 * parts["v1"]
    dv = parts["dvt"]
    z2dot = dv[0] * fg[0] + dv[1] * xd3 + dv[2] * (parts["sdot"] - xd3)
    out.append(_identity(name, "dz2/dt = -lambda2 z2 (z2 = V_t - V_t0), given d(x3+x4)/dt of the z1 step",
                         z2dot, -l2 * z2))
    out.append(_identity(name, "restricted dynamics = target: dx2/dt + k1 x1 + k2 x2 = -z1/M identically "
                               "(zero on the manifold)", fg[1] + k1 * S.x1 + k2 * S.x2, -z1 / S.M))
    dvs = parts["dvt_x3_at_s"]
    form = -(S.x3 + S.x4) * S.V ** 2 * S.X1 * _s * (S.V ** 2 * S.X1 * _s + S.X2 * S.X_dSp * S.x3 * _c) / (
        ii.ROOT * S.V ** 2 * _s ** 2 * S.x3 ** 2 * S.X_dSp)
    red = _reduce_root(dvs - form)
    out.append({"controller": name, "claim": "decoupling: dV_t/dx3 at fixed x3 + x4 = -s V^2 X1 sin(V^2 X1 sin + "
                                             "X2 X'_dSigma x3 cos)/(Delta V^2 sin^2 x3^2 X'_dSigma), < 0 for x3 > 0, "
                                             "x3 + x4 > 0, 0 < x1 + delta_e < pi/2",
                "holds": bool(red == 0 and numeric_residual(dvs, form.xreplace({_s: sp.sin(_th), _c: sp.cos(_th)}))
                              < NUMERIC_TOL),
                "residual": str(red)})
    # V_t formula vs the model
    for conv in ("printed", "tcr_magnitudes"):
        vt2 = model.network_solution(model.SVC_CONVENTIONS[conv])["V_t2"].subs(model.inverse_map(conv))
        out.append(_identity(name, f"V_t(x) = (1 + x4/x3) Delta/X'_dSigma equals the nodal SVC-bus voltage "
                                   f"({conv} SVC convention; compared as squares)",
                             S.expand_definitions(ii.terminal_voltage() ** 2), vt2))
    # Lyapunov equation of the cascade
    A, P = sp.Matrix(ii.cascade_matrix()), sp.Matrix(ii.lyapunov_matrix())
    lyap = (A.T * P + P * A + sp.eye(4)).applyfunc(sp.cancel)
    out.append({"controller": name, "claim": "A^T P + P A = -I for the cascade dzeta/dt = A zeta, "
                                             "zeta = (x1, x2, z1, z2), so dV/dt = -|zeta|^2",
                "holds": bool(lyap == sp.zeros(4, 4)), "residual": str(lyap.applyfunc(sp.simplify).tolist())})
    from .parameters import PlantParameters
    vals = {**S.parameter_values(PlantParameters()), **get_controller(name).gains.substitution()}
    eig = np.linalg.eigvalsh(np.array(P.subs(vals), dtype=float))
    out.append({"controller": name, "claim": "P > 0 at the default gains and nominal M (V positive definite in zeta)",
                "holds": bool(eig.min() > 0), "residual": f"eigenvalues of P: {np.array2string(eig, precision=4)}"})
    out.append(_manifold_numeric(name))
    return out


def _manifold_numeric(name, n: int = 6):
    """Numeric: at points on z = 0 (solved with brentq) the full closed loop has dz/dt = 0."""
    from scipy.optimize import brentq

    from .parameters import PlantParameters
    ctl = get_controller(name)
    f, g = model.derived_fg()
    u = ctl.law_from(f, g)
    z1, z2 = ii.off_manifold()
    zd = [closed_loop_rate(z, f, g, u) for z in (z1, z2)]
    pi = S.x3 + S.x4 - z1
    fn = compile_expressions(zd + [z1, z2, pi], [S.X, S.PARAM_ORDER, ctl.gain_symbols], "math")
    p, k = S.parameter_vector(PlantParameters()), ctl.gains.values()
    rng = np.random.default_rng(3)
    worst = 0.0
    for _ in range(n):
        x1, x2 = rng.uniform(-0.3, 0.5), rng.uniform(-1, 1)
        pi_val = fn([x1, x2, 1.0, 0.0], p, k)[4]   # pi(x1, x2) (pu); on z1 = 0, x4 = pi - x3
        x3 = brentq(lambda x3: fn([x1, x2, x3, pi_val - x3], p, k)[3], 0.01 * pi_val, 50 * pi_val, xtol=1e-14)
        r = fn([x1, x2, x3, pi_val - x3], p, k)
        worst = max(worst, abs(r[0]), abs(r[1]))
    return {"controller": name, "claim": "manifold invariance: dz/dt = 0 at points of z = 0 (numeric, full law on "
                                         "the derived model)", "holds": bool(worst < 1e-8), "residual": worst}


#: groups of checks, run in order by :func:`lyapunov_checks`
CHECKS = (_checks_16, _checks_backstepping, _checks_ii)


@lru_cache(maxsize=1)
def _run():
    out = []
    for chk in CHECKS:
        out.extend(chk())
    return tuple(out)


def lyapunov_checks() -> list[dict]:
    """Every Lyapunov claim with its computed verdict (cached per process).

    Returns
    -------
    list of dict
        ``{"controller": str, "claim": str, "holds": bool, "residual": str | float}``.
    """
    return [dict(d) for d in _run()]
