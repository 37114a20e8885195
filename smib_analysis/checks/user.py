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

from dataclasses import dataclass, field

import numpy as np
import sympy as sp
from sympy.core.function import AppliedUndef

from ..choices import DEFAULT_CONVENTION, DEFAULT_LAG
from .. import model
from .. import symbols as S
from ..errors import SmibInputError
from .engine import TOLERANCE, compare, exact_test
from .numeric import numeric_eval, sample_env
from .record import CONSISTENT, EVIDENCE_DEFINITE, EVIDENCE_RATE, INCONSISTENT, CheckRecord

__all__ = ["check_expressions", "check_equilibrium", "definiteness", "rate_definiteness", "user_checks",
           "Definiteness", "SCALES", "RADII", "N_SAMPLES", "EQUATION", "CHECK_KEYS", "EQUILIBRIUM_TOL",
           "closed_loop_vector"]

#: scale of each paper state for the numeric tests: x1 0.1 rad, x2 1 rad/s, x3 0.1 pu, x4 0.1 pu
SCALES = (0.1, 1.0, 0.1, 0.1)
#: radii of the sampled neighbourhood of x_e, in scaled units (so x1 within 0.001 .. 0.05 rad)
RADII = (0.01, 0.5)
#: points of the sampled test of dV/dt
N_SAMPLES = 400
#: the "equation" of every user record
EQUATION = "declaration"
#: ``details["check"]`` of the records, read by :mod:`smib_analysis.claims.user`
CHECK_KEYS = ("equilibrium", "positive_definite", "rate_negative", "rate_claim")
#: relative residual of ``f(x_e) + g(x_e) u(x_e)`` accepted when the exact test does not decide (-)
EQUILIBRIUM_TOL = 1e-9
_XE = {S.x1: sp.Integer(0), S.x2: sp.Integer(0), S.x3: S.P_m, S.x4: sp.Integer(0)}
_BAD_ATOMS = (AppliedUndef, sp.Derivative, sp.Integral, sp.Subs)


@dataclass(frozen=True)
class Definiteness:
    """Outcome of a local definiteness test: ``holds`` (True/False/None), the method and a note with the numbers."""

    holds: bool | None
    method: str
    note: str
    details: dict = field(default_factory=dict)


# ------------------------------------------------------------------ declaration checks
def _allowed(ctrl) -> set:
    return set(ctrl.state_symbols) | set(S.PARAM_ORDER) | set(S.DEFINITIONS) | set(ctrl.gain_symbols)


def check_expressions(ctrl, what: str, value, n: int) -> list:
    """``value`` as ``n`` real SymPy expressions of the declared states, parameters and gains, or SmibInputError.

    ``n`` is 2 for the law (``[u_f/T'_0, u_r/T_r]`` or ``[u_f, u_r]``), 1 for a scalar (a candidate V,
    a claimed rate).  Strings are refused (they are never parsed).
    """
    where = f"controller {ctrl.name}: {what}"
    shape = "two expressions [u_f/T'_0, u_r/T_r] (paper states) or [u_f, u_r] (physical states)" if n == 2 \
        else "one SymPy expression"
    if isinstance(value, sp.MatrixBase):
        items = list(value) if 1 in value.shape else None
    elif isinstance(value, (list, tuple)):
        items = list(value)
    else:
        items = [value] if n == 1 else None
    if items is None or len(items) != n:
        got = getattr(value, "shape", None) or (len(value) if isinstance(value, (list, tuple))
                                                else type(value).__name__)
        raise SmibInputError(f"{where}: shape", got, shape)
    out = []
    for i, e in enumerate(items):
        at = f"{where}[{i}]" if n > 1 else where
        if isinstance(e, str):
            raise SmibInputError(at, e, "a SymPy expression (a string is never parsed)")
        if isinstance(e, bool) or not isinstance(e, (int, float, sp.Expr)):
            raise SmibInputError(at, type(e).__name__, "a SymPy expression or a number")
        e = sp.Integer(e) if isinstance(e, int) else (sp.Float(e) if isinstance(e, float) else e)
        bad = e.atoms(*_BAD_ATOMS)
        if bad:
            raise SmibInputError(at, ", ".join(sorted(map(str, bad)))[:120],
                                 "expressions without undefined functions, derivatives or integrals")
        if e.has(sp.zoo, sp.oo, -sp.oo, sp.nan, sp.I):
            raise SmibInputError(at, str(e)[:120], "a real, finite expression (no I, oo, zoo, nan)")
        stray = e.free_symbols - _allowed(ctrl)
        if stray:
            raise SmibInputError(f"{at}: free symbols", ", ".join(sorted(map(str, stray))),
                                 _stray_hint(ctrl, stray))
        out.append(e)
    return out


def _stray_hint(ctrl, stray) -> str:
    names = {str(s) for s in _allowed(ctrl)}
    same = sorted(str(s) for s in stray if str(s) in names)
    states = ", ".join(map(str, ctrl.state_symbols))
    text = (f"only the states ({states}), the plant parameters (d.p.*) and the declared gains (d.k.*: "
            + (", ".join(ctrl._gain_names()) or "none") + ")")
    if same:
        text += f"; {', '.join(same)}: a Symbol made with other assumptions is another symbol: use d.x, d.p, d.k"
    return text


def _paper_values(reading: str) -> dict:
    from ..parameters import PlantParameters
    vals = S.parameter_values(PlantParameters.paper(reading))
    return {s: v for s, v in vals.items() if s in S.PARAM_ORDER}


def _exact(values: dict) -> dict:
    return {s: sp.Rational(v) for s, v in values.items()}


def _readings():
    from ..parameters import TR_READINGS
    return tuple(TR_READINGS)


def check_equilibrium(ctrl, law) -> dict:
    """Check ``f(x_e) + g(x_e) u(x_e) = 0`` (module docstring of :mod:`smib_analysis.controllers.declare`).

    Returns ``{"exact": bool, "residual": float, "note": str}``; raises :class:`SmibInputError` when the
    law does not hold ``x_e`` (exactly or within :data:`EQUILIBRIUM_TOL`).
    """
    f, g = model.derived_fg()
    gains = _exact(ctrl.gains.substitution())
    fe = [S.expand_definitions(f[i]).xreplace(_XE) for i in (2, 3)]
    gu = [S.expand_definitions(sum(g[i, j] * law[j] for j in range(2))).xreplace(_XE).xreplace(gains) for i in (2, 3)]
    for i in (0, 1):  # the law itself must be finite at x_e with the paper's parameters
        at = S.expand_definitions(law[i]).xreplace(_XE).xreplace(gains)
        val = complex(sp.N(at.xreplace(_paper_values("second"))))
        if not (np.isfinite(val.real) and abs(val.imag) < 1e-12 * max(1.0, abs(val.real))):
            raise SmibInputError(f"controller {ctrl.name}: law[{i}] at x_e", str(val),
                                 "a finite real value at the paper's parameters (a division by zero at x_e?)")
    diff = [(a + b).xreplace({S.delta_e: S.delta}) for a, b in zip(fe, gu)]  # sin(delta_e) -> sin(delta): reduced
    if all(exact_test(d)[0] is True for d in diff):
        return {"exact": True, "residual": 0.0, "note": "f(x_e) + g(x_e) u(x_e) = 0 exactly, for every parameter value"}
    worst = 0.0
    for reading in _readings():
        vals = _paper_values(reading)
        for a, b in zip(fe, gu):
            av, bv = float(sp.N(a.xreplace(vals))), float(sp.N(b.xreplace(vals)))
            scale = max(abs(av), abs(bv))
            worst = max(worst, 0.0 if scale == 0 else abs(av + bv) / scale)
    if not worst <= EQUILIBRIUM_TOL:
        raise SmibInputError(f"controller {ctrl.name}: equilibrium", f"relative residual {worst:.3g} of "
                             "f(x_e) + g(x_e) u(x_e)", f"a law that holds the plant at x_e: residual <= "
                             f"{EQUILIBRIUM_TOL:g} (the law is the absolute input [u_f/T'_0, u_r/T_r] or "
                             "[u_f, u_r], not a deviation: add d.v_e or d.u_e)")
    return {"exact": False, "residual": worst,
            "note": f"not decided exactly; relative residual {worst:.2e} <= {EQUILIBRIUM_TOL:g} at the paper's "
                    "parameters (both T_r readings): other parameters (--set) may not be held"}


# ------------------------------------------------------------------ local definiteness
def _minors(H) -> list:
    return [sp.Matrix(H)[:k, :k].det(method="berkowitz") for k in range(1, H.shape[0] + 1)]


def _exact_minors(H) -> bool | None:
    """True when SymPy decides every leading minor positive, False when one is decided not positive, else None."""
    verdict = True
    for m in _minors(H):
        pos = sp.cancel(m).is_positive if m.free_symbols else m.is_positive
        if pos is False:
            return False
        if pos is None:
            verdict = None
    return verdict


def _scaled_numeric(E, vals) -> tuple:
    """``(value, |grad|, eigenvalues)`` of ``E`` at ``x_e`` in the scaled states, floats at ``vals``."""
    En = S.expand_definitions(E).xreplace(vals)
    sc = np.array(SCALES)
    v0 = float(sp.N(En.xreplace(_XE).xreplace(vals)))
    grad = np.array([float(sp.N(sp.diff(En, x).xreplace(_XE).xreplace(vals))) for x in S.X]) * sc
    H = np.array(sp.hessian(En, S.X).xreplace(_XE).xreplace(vals).evalf(), dtype=float) * np.outer(sc, sc)
    return v0, float(np.linalg.norm(grad)), np.linalg.eigvalsh((H + H.T) / 2)


def definiteness(expr, gains: dict, sign: int = 1, exact: bool = True) -> Definiteness:
    """Is ``sign * expr`` positive definite near ``x_e``?  (the rule of the module docstring)

    Parameters
    ----------
    expr : sympy expression
        In the paper states, the parameters and the gain symbols.
    gains : dict
        ``{gain symbol: value}``.
    sign : {1, -1}
        -1 tests negative definiteness.
    exact : bool
        Try the exact decisions first (False: numeric only).
    """
    E = sign * S.expand_definitions(expr).xreplace(_exact(gains))
    word = "positive" if sign > 0 else "negative"
    if exact:
        v0 = E.xreplace(_XE)
        grad = [sp.diff(E, x).xreplace(_XE) for x in S.X]
        zero = [exact_test(e.xreplace({S.delta_e: S.delta}))[0] for e in (v0, *grad)]
        if all(z is True for z in zero):
            H = sp.hessian(E, S.X).xreplace(_XE)
            sym = _exact_minors(H)
            if sym is True:
                return Definiteness(True, "exact for every parameter value",
                                    f"value and gradient 0 at x_e, every leading minor of the Hessian {word} "
                                    "(Sylvester), decided by SymPy for all positive parameters and these gains")
            verdicts = [_exact_minors(H.xreplace(_exact(_paper_values(r)))) for r in _readings()]
            if all(v is True for v in verdicts):
                return Definiteness(True, "exact at the paper's parameters",
                                    f"value and gradient 0 at x_e, every leading minor of the Hessian {word} "
                                    "(Sylvester), exact arithmetic at the paper's parameters (both T_r readings)")
    parts, holds = [], True
    for r in _readings():
        v0, g, eig = _scaled_numeric(E, _paper_values(r))
        big = float(np.max(np.abs(eig))) if eig.size else 0.0
        ok = big > 0 and eig.min() > TOLERANCE * big and abs(v0) <= TOLERANCE * big and g <= TOLERANCE * big
        holds = holds and ok
        parts.append(f"T_r reading {r}: scaled Hessian eigenvalues " + ", ".join(f"{sign * e:.4g}" for e in eig)
                     + f", |value| {abs(v0):.2g}, |gradient| {g:.2g}")
    return Definiteness(bool(holds), "numeric at the paper's parameters", "; ".join(parts)
                        + f" ({word} definite needs every eigenvalue of that sign, beyond {TOLERANCE:g} of the "
                          "largest)")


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
    gains = _exact(ctrl.gains.substitution())
    Ve = S.expand_definitions(V).xreplace(gains)
    if exact:
        verdicts, notes = [], []
        for r in _readings():
            vals = _exact(_paper_values(r))
            F = _closed_loop(ctrl, vals, gains)
            A = F.jacobian(sp.Matrix(S.X)).xreplace(_XE).xreplace(vals)  # x3 = P_m at x_e: substituted again
            H = sp.hessian(Ve.xreplace(vals), S.X).xreplace(_XE).xreplace(vals)
            Q = A.T * H + H * A
            verdicts.append(_exact_minors(-Q))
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
    for r in _readings():
        vals = {s: float(v) for s, v in _paper_values(r).items()}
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
        gains = _exact(ctrl.gains.substitution())
        F = closed_loop_vector(law)
        lhs = sum(sp.diff(V, x) * F[i] for i, x in enumerate(S.X)).xreplace(gains)
        cmp = compare(lhs, claim.xreplace(gains), env=_rate_env(), exact=exact)
        holds = cmp.equal if exact else cmp.numeric
        rec = _fact(ctrl, "dV/dt along the closed loop equals the declared rate", holds, cmp.opinions(),
                    "rate_claim", "exact" if cmp.symbolic is not None else "numeric", EVIDENCE_RATE, cmp.residual)
        out.append(rec)
    return out
