"""Checks of a user's controller (:class:`~smib_analysis.controllers.declare.UserController`).

Two kinds:

* **declaration checks** (raise :class:`~smib_analysis.errors.SmibInputError` when the controller is
  made): :func:`check_expressions` (shape, free symbols, no undefined functions) and
  :func:`check_equilibrium` (``u(x_e)`` holds the plant at ``x_e``);
* **records** (:func:`user_checks`, one :class:`~smib_analysis.checks.record.CheckRecord` each, shown in
  the report's Lyapunov table): the equilibrium, ``V`` positive definite near ``x_e``
  (:func:`definiteness`), ``dV/dt`` along the closed loop negative definite near ``x_e``
  (:func:`rate_definiteness`) and, when the design claims a rate, the identity
  ``dV/dt = claimed`` (the engine's zero test, :func:`smib_analysis.checks.engine.compare`).

Local definiteness at x_e (the rule, for V and for -dV/dt)
----------------------------------------------------------
``E`` is positive definite near ``x_e`` when ``E(x_e) = 0``, ``grad E(x_e) = 0`` and the Hessian
``H = d^2E/dx^2 (x_e)`` is positive definite.  Decided, in this order, and the record says by which:

1. ``exact for every parameter value``: SymPy decides every leading principal minor of ``H``
   positive with the parameters and gains as positive symbols (Sylvester's criterion);
2. ``exact at the paper's parameters``: the same with the paper's parameters (both ``T_r``
   readings) and the gains as exact rationals (SymPy decides the sign of each exact minor);
3. ``numeric``: the eigenvalues of ``H`` in the scaled states ``(x - x_e)/SCALES`` at the paper's
   parameters: positive definite when the smallest exceeds ``TOLERANCE`` times the largest
   magnitude, and ``|E(x_e)|``, ``|grad E(x_e)|`` (scaled) are below ``TOLERANCE`` times it.

For ``dV/dt`` the Hessian at ``x_e`` is ``A^T H_V + H_V A`` (``A`` the closed loop's Jacobian at
``x_e``, ``H_V`` the Hessian of ``V``): exact because ``F(x_e) = 0`` and ``grad V(x_e) = 0``.  When
SymPy does not decide it (at the paper's parameters), ``dV/dt`` is **sampled**:
:data:`N_SAMPLES` points ``x_e + r u`` (``u`` uniform on the unit sphere of the scaled states, ``r``
log-uniform in :data:`RADII`), and the claim holds when ``dV/dt < 0`` at every point.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ..choices import DEFAULT_CONVENTION, DEFAULT_LAG
from .. import model
from .. import symbols as S
from ..controllers.declare import X_E
from ..controllers.declcheck import (EQUILIBRIUM_TOL, SCALES, Definiteness, check_equilibrium, check_expressions,
                                     definiteness, exact_minors, exact_values, paper_values, tr_readings)
from .engine import compare
from .numeric import numeric_eval, sample_env
from .record import CONSISTENT, EVIDENCE_DEFINITE, EVIDENCE_RATE, INCONSISTENT, CheckRecord

__all__ = ["check_expressions", "check_equilibrium", "definiteness", "rate_definiteness", "user_checks",
           "Definiteness", "SCALES", "RADII", "N_SAMPLES", "EQUATION", "CHECK_KEYS", "EQUILIBRIUM_TOL",
           "closed_loop_vector"]

#: radii of the sampled neighbourhood of x_e, in scaled units (so x1 within 0.001 .. 0.05 rad)
RADII = (0.01, 0.5)
#: points of the sampled test of dV/dt
N_SAMPLES = 400
#: the "equation" of every user record
EQUATION = "declaration"
#: ``details["check"]`` of the records, read by :mod:`smib_analysis.claims.user`
CHECK_KEYS = ("equilibrium", "positive_definite", "rate_negative", "rate_claim")
def closed_loop_vector(law, lag: str = DEFAULT_LAG, convention: str = DEFAULT_CONVENTION) -> sp.Matrix:
    """``F(x) = f(x) + g(x) u(x)`` of the derived model (:func:`smib_analysis.model.derived_fg`) under ``law``."""
    f, g = model.derived_fg(lag, convention)
    return sp.Matrix(f) + sp.Matrix(g) * sp.Matrix(law)


def _closed_loop(ctrl, vals, gains):
    F = closed_loop_vector(ctrl.law())
    return F.applyfunc(lambda e: S.expand_definitions(e).xreplace(gains).xreplace(vals))


def rate_definiteness(ctrl, exact: bool = True, seed: int = 0) -> Definiteness:
    """Is ``dV/dt`` along the closed loop (derived model) negative definite near ``x_e``?  (module docstring)."""
    V = ctrl.lyapunov()
    gains = exact_values(ctrl.gains.substitution())
    Ve = S.expand_definitions(V).xreplace(gains)
    if exact:
        verdicts, notes = [], []
        for r in tr_readings():
            vals = exact_values(paper_values(r))
            F = _closed_loop(ctrl, vals, gains)
            A = F.jacobian(sp.Matrix(S.X)).xreplace(X_E).xreplace(vals)  # x3 = P_m at x_e: substituted again
            H = sp.hessian(Ve.xreplace(vals), S.X).xreplace(X_E).xreplace(vals)
            Q = A.T * H + H * A
            verdicts.append(exact_minors(-Q))
            eig = np.linalg.eigvalsh(np.array(Q.evalf(), dtype=float))
            notes.append(f"T_r reading {r}: " + ", ".join(f"{e:.4g}" for e in eig))
        if all(v is True for v in verdicts):
            return Definiteness(True, "exact at the paper's parameters",
                                "the Hessian of dV/dt at x_e, A^T H + H A, is negative definite (every leading minor "
                                "of its negative decided positive by SymPy, exact arithmetic, both T_r readings); "
                                "eigenvalues " + "; ".join(notes))
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(N_SAMPLES, 4))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    rad = np.exp(rng.uniform(np.log(RADII[0]), np.log(RADII[1]), N_SAMPLES))
    worst, parts = -np.inf, []
    for r in tr_readings():
        vals = {s: float(v) for s, v in paper_values(r).items()}
        F = _closed_loop(ctrl, vals, gains)
        rate = sum(sp.diff(Ve.xreplace(vals), x) * F[i] for i, x in enumerate(S.X))
        pm = vals[S.P_m]
        env = {x: np.array([0.0, 0.0, pm, 0.0])[i] + rad * u[:, i] * SCALES[i] for i, x in enumerate(S.X)}
        with np.errstate(all="ignore"):
            vdot = np.asarray(numeric_eval(rate, env), dtype=complex).real * np.ones(N_SAMPLES)
        mx = float(np.max(vdot)) if np.all(np.isfinite(vdot)) else np.inf
        worst = max(worst, mx)
        parts.append(f"T_r reading {r}: max dV/dt {mx:.3g}, {int(np.sum(vdot < 0))}/{N_SAMPLES} points negative")
    return Definiteness(bool(worst < 0), "sampled", f"{N_SAMPLES} points x_e + r u (u uniform on the unit sphere of "
                        f"the states scaled by {SCALES}, r log-uniform in {RADII}), paper's parameters: "
                        + "; ".join(parts), {"max": worst})


# ------------------------------------------------------------------ records
def _fact(ctrl, claim, holds, note, check, method=None, evidence=None, residual=None) -> CheckRecord:
    details = {"check": check}
    if method is not None:
        details["method"] = method
    if evidence is not None:
        details["evidence"] = evidence
    return CheckRecord(EQUATION, claim, None, None, CONSISTENT if holds else INCONSISTENT, None, note, residual,
                       details, ctrl.name)


def _rate_env() -> dict:
    """The sample of the claimed-rate identity: :func:`~smib_analysis.checks.numeric.sample_env` (200, seed 1)."""
    if not _ENV:
        _ENV.append(sample_env(200, 1))
    return _ENV[0]


_ENV: list = []


def user_checks(ctrl, exact: bool = True) -> list:
    """The records of a user's controller (module docstring), in order: equilibrium, V, dV/dt, claimed rate."""
    law = ctrl.law()
    eq = check_equilibrium(ctrl, law)
    out = [_fact(ctrl, "the law holds the plant at x_e: f(x_e) + g(x_e) u(x_e) = 0", True,
                 eq["note"], "equilibrium", "exact" if eq["exact"] else "numeric", residual=eq["residual"])]
    V = ctrl.lyapunov()
    if V is None:
        return out
    pd = definiteness(V, ctrl.gains.substitution(), exact=exact)
    out.append(_fact(ctrl, "V is positive definite near x_e", pd.holds, f"{pd.method}: {pd.note}",
                     "positive_definite", pd.method, EVIDENCE_DEFINITE))
    rate = rate_definiteness(ctrl, exact=exact)
    out.append(_fact(ctrl, "dV/dt along the closed loop is negative definite near x_e", rate.holds,
                     f"{rate.method}: {rate.note}", "rate_negative", rate.method))
    claim = ctrl.lyapunov_rate_claim()
    if claim is not None:
        gains = exact_values(ctrl.gains.substitution())
        F = closed_loop_vector(law)
        lhs = sum(sp.diff(V, x) * F[i] for i, x in enumerate(S.X)).xreplace(gains)
        cmp = compare(lhs, claim.xreplace(gains), env=_rate_env(), exact=exact)
        holds = cmp.equal if exact else cmp.numeric
        rec = _fact(ctrl, "dV/dt along the closed loop equals the declared rate", holds, cmp.opinions(),
                    "rate_claim", "exact" if cmp.symbolic is not None else "numeric", EVIDENCE_RATE, cmp.residual)
        out.append(rec)
    return out
