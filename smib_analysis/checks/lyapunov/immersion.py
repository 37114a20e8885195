"""Lyapunov claims of the I&I reconstruction: the manifold steps, decoupling, V_t, the cascade's P.

The exact tests keep ``Delta`` as the symbol
:data:`~smib_analysis.controllers.immersion_invariance.ROOT` (reduced with
``ROOT^2 = Delta^2``); the numeric opinion gives it the value ``sqrt(Delta^2)``.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ... import model
from ... import symbols as S
from ...controllers import get_controller
from ...controllers import immersion_invariance as ii
from ...controllers.base import GENERIC_SYMBOLS, closed_loop_rate, generic_model
from ..engine import TOLERANCE
from ..numeric import numeric_eval
from .common import EVIDENCE_DEFINITE, NU1, THETA, delta_sq, fact, gains, identity

__all__ = ["checks_ii", "manifold_residual"]

NAME = "immersion_invariance"


def checks_ii() -> list:
    """Records of the I&I reconstruction (see the module docstring)."""
    alg = {ii.ROOT: delta_sq()}
    fg, gg = generic_model()
    k1, k2, l1, l2 = gains(NAME)
    parts = ii.law_parts(fg, gg)
    z1, z2 = ii.off_manifold(root=True)
    F3, F4, G31, G41, G42 = GENERIC_SYMBOLS
    # the z1 step holds for any v1: rebuild v2 of law_parts with an opaque v1
    v2_any = (parts["sdot"] - F3 - F4 - (G31 + G41) * NU1) / G42
    sdot_any = F3 + F4 + (G31 + G41) * NU1 + G42 * v2_any
    pi = S.x3 + S.x4 - z1
    pidot = sp.diff(pi, S.x1) * fg[0] + sp.diff(pi, S.x2) * fg[1]
    xd3 = F3 + G31 * parts["v1"]
    dv = parts["dvt"]
    z2dot = dv[0] * fg[0] + dv[1] * xd3 + dv[2] * (parts["sdot"] - xd3)
    s, c = sp.sin(THETA), sp.cos(THETA)
    form = -(S.x3 + S.x4) * S.V ** 2 * S.X1 * s * (S.V ** 2 * S.X1 * s + S.X2 * S.X_dSp * S.x3 * c) / (
        ii.ROOT * S.V ** 2 * s ** 2 * S.x3 ** 2 * S.X_dSp)
    out = [
        identity(NAME, "I&I", "dz1/dt = -lambda1 z1 (z1 = x3 + x4 - pi), for any v1", sdot_any - pidot, -l1 * z1,
                 algebraic=alg),
        identity(NAME, "I&I", "dz2/dt = -lambda2 z2 (z2 = V_t - V_t0), given d(x3+x4)/dt of the z1 step",
                 z2dot, -l2 * z2, algebraic=alg),
        identity(NAME, "I&I", "restricted dynamics = target: dx2/dt + k1 x1 + k2 x2 = -z1/M identically "
                              "(zero on the manifold)", fg[1] + k1 * S.x1 + k2 * S.x2, -z1 / S.M, algebraic=alg),
        identity(NAME, "I&I", "decoupling: dV_t/dx3 at fixed x3 + x4 = -s V^2 X1 sin(V^2 X1 sin + "
                              "X2 X'_dSigma x3 cos)/(Delta V^2 sin^2 x3^2 X'_dSigma), < 0 for x3 > 0, "
                              "x3 + x4 > 0, 0 < x1 + delta_e < pi/2", parts["dvt_x3_at_s"], form, algebraic=alg),
    ]
    for conv in ("printed", "tcr_magnitudes"):
        vt2 = model.network_solution(model.SVC_CONVENTIONS[conv])["V_t2"].subs(model.inverse_map(conv))
        out.append(identity(NAME, "Sec. 2 V_t", f"V_t(x) = (1 + x4/x3) Delta/X'_dSigma equals the nodal SVC-bus "
                                                f"voltage ({conv} SVC convention; compared as squares)",
                            S.expand_definitions(ii.terminal_voltage() ** 2), vt2))
    A, P = sp.Matrix(ii.cascade_matrix()), sp.Matrix(ii.lyapunov_matrix())
    lyap = A.T * P + P * A
    out.append(identity(NAME, "I&I", "A^T P + P A = -I for the cascade dzeta/dt = A zeta, zeta = (x1, x2, z1, z2), "
                                     "so dV/dt = -|zeta|^2", lyap, -sp.eye(4),
                        note=f"A^T P + P A + I = {(lyap + sp.eye(4)).applyfunc(sp.cancel).tolist()}"))
    from ...parameters import PlantParameters
    vals = {**S.parameter_values(PlantParameters()), **get_controller(NAME).gains.substitution()}
    eig = np.linalg.eigvalsh(np.array(P.subs(vals), dtype=float))
    out.append(fact(NAME, "I&I", "P > 0 at the default gains and nominal M (V positive definite in zeta)",
                    bool(eig.min() > 0), f"eigenvalues of P: {np.array2string(eig, precision=4)}",
                    evidence=EVIDENCE_DEFINITE))
    res = manifold_residual()
    out.append(fact(NAME, "I&I", "manifold invariance: dz/dt = 0 at points of z = 0 (numeric, full law on the "
                                 "derived model)", res < TOLERANCE,
                    f"relative residual {res:.3e}: max |dz_i/dt| over the largest sum_j |dz_i/dx_j dx_j/dt| "
                    f"at 6 points of z = 0 (tolerance {TOLERANCE:g})", residual=res))
    return out


def manifold_residual(n: int = 6, seed: int = 3) -> float:
    """Relative size of ``dz/dt`` at ``n`` points of ``z = 0`` (full law, derived model, nominal plant).

    The points: ``x1, x2`` random, ``x3 + x4 = pi(x1, x2)`` and ``V_t = V_t0`` solved for
    ``x3`` with :func:`scipy.optimize.brentq`.  The result is ``max |dz_i/dt|`` over
    ``max sum_j |dz_i/dx_j| |dx_j/dt|`` (the size of the terms that must cancel), in the
    sense of :data:`~smib_analysis.checks.engine.TOLERANCE` (dimensionless).
    """
    from scipy.optimize import brentq   # here: keeps `import smib_analysis.checks` free of scipy.optimize

    from ...parameters import PlantParameters
    ctl = get_controller(NAME)
    f, g = model.derived_fg()
    u = ctl.law_from(f, g)
    z1, z2 = ii.off_manifold()
    pi = S.x3 + S.x4 - z1
    vals = {**S.parameter_values(PlantParameters()), **ctl.gains.substitution()}
    rng = np.random.default_rng(seed)

    def at(expr, x):
        return float(numeric_eval(expr, {**vals, **dict(zip(S.X, x))}))

    pts = []
    for _ in range(n):
        x1, x2 = rng.uniform(-0.3, 0.5), rng.uniform(-1, 1)
        pi_val = at(pi, (x1, x2, 1.0, 0.0))   # pi(x1, x2) (pu); on z1 = 0, x4 = pi - x3
        x3 = brentq(lambda x3: at(z2, (x1, x2, x3, pi_val - x3)), 0.01 * pi_val, 50 * pi_val, xtol=1e-14)
        pts.append((x1, x2, x3, pi_val - x3))
    env = {**vals, **{xi: np.array([p[i] for p in pts]) for i, xi in enumerate(S.X)}}
    memo: dict = {}
    xdot = sp.Matrix(f) + sp.Matrix(g) * sp.Matrix(u)
    xd = [np.asarray(numeric_eval(e, env, memo), dtype=float) for e in xdot]
    worst, scale = 0.0, 0.0
    for z in (z1, z2):
        terms = [np.asarray(numeric_eval(sp.diff(z, xi), env, memo), dtype=float) * xd[j]
                 for j, xi in enumerate(S.X)]
        worst = max(worst, float(np.max(np.abs(sum(terms)))))
        scale = max(scale, float(np.max(sum(np.abs(t) for t in terms))))
    return worst / scale if scale > 0 else 0.0
