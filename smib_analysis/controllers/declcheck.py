"""The declaration checks of a user's controller, on the laws' floor (they take a controller).

Run when a :class:`~smib_analysis.controllers.declare.UserController` is made (its
:meth:`~smib_analysis.controllers.declare.UserController.validate`), each failure one
:class:`~smib_analysis.errors.SmibInputError` naming the controller and what is wrong:

* :func:`check_expressions`: the shape (two components for the law, one for ``V`` or a claimed rate)
  and the free symbols (declared states, plant parameters, declared gains; no undefined function,
  nothing complex or infinite);
* :func:`check_equilibrium`: ``f(x_e) + g(x_e) u(x_e) = 0``, exactly (:func:`smib_analysis.zerotest.exact_verdict`)
  or within :data:`EQUILIBRIUM_TOL` at the paper's parameters under both ``T_r`` readings;
* :func:`definiteness`: ``V`` positive definite near ``x_e`` (the rule is documented in
  :mod:`smib_analysis.checks.user`, whose records use the same test).

They use only the plant (:mod:`smib_analysis.model`, :mod:`smib_analysis.parameters`) and the exact zero
test (:mod:`smib_analysis.zerotest`), so the declaration imports nothing of the checks above it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import model
from .. import symbols as S
from ..errors import SmibInputError
from ..optional import LazyModule
from ..zerotest import TOLERANCE, exact_verdict

__all__ = ["check_expressions", "check_equilibrium", "definiteness", "Definiteness", "SCALES", "EQUILIBRIUM_TOL",
           "paper_values", "exact_values", "tr_readings", "exact_minors"]

#: scale of each paper state for the numeric tests: x1 0.1 rad, x2 1 rad/s, x3 0.1 pu, x4 0.1 pu
SCALES = (0.1, 1.0, 0.1, 0.1)
#: relative residual of ``f(x_e) + g(x_e) u(x_e)`` accepted when the exact test does not decide (-)
EQUILIBRIUM_TOL = 1e-9

sp = LazyModule("sympy")


def _xe() -> dict:
    """The equilibrium in the paper states: x1 = x2 = x4 = 0, x3 = P_m."""
    return {S.x1: sp.Integer(0), S.x2: sp.Integer(0), S.x3: S.P_m, S.x4: sp.Integer(0)}


def _bad_atoms() -> tuple:
    """What a declared expression may not hold: undefined functions, derivatives, integrals, substitutions."""
    from sympy.core.function import AppliedUndef
    return (AppliedUndef, sp.Derivative, sp.Integral, sp.Subs)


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
        bad = e.atoms(*_bad_atoms())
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


def paper_values(reading: str) -> dict:
    from ..parameters import PlantParameters
    vals = S.parameter_values(PlantParameters.paper(reading))
    return {s: v for s, v in vals.items() if s in S.PARAM_ORDER}


def exact_values(values: dict) -> dict:
    return {s: sp.Rational(v) for s, v in values.items()}


def tr_readings():
    from ..parameters import TR_READINGS
    return tuple(TR_READINGS)


def check_equilibrium(ctrl, law) -> dict:
    """Check ``f(x_e) + g(x_e) u(x_e) = 0`` (module docstring of :mod:`smib_analysis.controllers.declare`).

    Returns ``{"exact": bool, "residual": float, "note": str}``; raises :class:`SmibInputError` when the
    law does not hold ``x_e`` (exactly or within :data:`EQUILIBRIUM_TOL`).
    """
    f, g = model.derived_fg()
    gains = exact_values(ctrl.gains.substitution())
    fe = [S.expand_definitions(f[i]).xreplace(_xe()) for i in (2, 3)]
    gu = [S.expand_definitions(sum(g[i, j] * law[j] for j in range(2))).xreplace(_xe()).xreplace(gains) for i in (2, 3)]
    for i in (0, 1):  # the law itself must be finite at x_e with the paper's parameters
        at = S.expand_definitions(law[i]).xreplace(_xe()).xreplace(gains)
        val = complex(sp.N(at.xreplace(paper_values("second"))))
        if not (np.isfinite(val.real) and abs(val.imag) < 1e-12 * max(1.0, abs(val.real))):
            raise SmibInputError(f"controller {ctrl.name}: law[{i}] at x_e", str(val),
                                 "a finite real value at the paper's parameters (a division by zero at x_e?)")
    diff = [(a + b).xreplace({S.delta_e: S.delta}) for a, b in zip(fe, gu)]  # sin(delta_e) -> sin(delta): reduced
    if all(exact_verdict(d) is True for d in diff):
        return {"exact": True, "residual": 0.0, "note": "f(x_e) + g(x_e) u(x_e) = 0 exactly, for every parameter value"}
    worst = 0.0
    for reading in tr_readings():
        vals = paper_values(reading)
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


def exact_minors(H) -> bool | None:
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
    v0 = float(sp.N(En.xreplace(_xe()).xreplace(vals)))
    grad = np.array([float(sp.N(sp.diff(En, x).xreplace(_xe()).xreplace(vals))) for x in S.X]) * sc
    H = np.array(sp.hessian(En, S.X).xreplace(_xe()).xreplace(vals).evalf(), dtype=float) * np.outer(sc, sc)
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
    E = sign * S.expand_definitions(expr).xreplace(exact_values(gains))
    word = "positive" if sign > 0 else "negative"
    if exact:
        v0 = E.xreplace(_xe())
        grad = [sp.diff(E, x).xreplace(_xe()) for x in S.X]
        zero = [exact_verdict(e.xreplace({S.delta_e: S.delta})) for e in (v0, *grad)]
        if all(z is True for z in zero):
            H = sp.hessian(E, S.X).xreplace(_xe())
            sym = exact_minors(H)
            if sym is True:
                return Definiteness(True, "exact for every parameter value",
                                    f"value and gradient 0 at x_e, every leading minor of the Hessian {word} "
                                    "(Sylvester), decided by SymPy for all positive parameters and these gains")
            verdicts = [exact_minors(H.xreplace(exact_values(paper_values(r)))) for r in tr_readings()]
            if all(v is True for v in verdicts):
                return Definiteness(True, "exact at the paper's parameters",
                                    f"value and gradient 0 at x_e, every leading minor of the Hessian {word} "
                                    "(Sylvester), exact arithmetic at the paper's parameters (both T_r readings)")
    parts, holds = [], True
    for r in tr_readings():
        v0, g, eig = _scaled_numeric(E, paper_values(r))
        big = float(np.max(np.abs(eig))) if eig.size else 0.0
        ok = big > 0 and eig.min() > TOLERANCE * big and abs(v0) <= TOLERANCE * big and g <= TOLERANCE * big
        holds = holds and ok
        parts.append(f"T_r reading {r}: scaled Hessian eigenvalues " + ", ".join(f"{sign * e:.4g}" for e in eig)
                     + f", |value| {abs(v0):.2g}, |gradient| {g:.2g}")
    return Definiteness(bool(holds), "numeric at the paper's parameters", "; ".join(parts)
                        + f" ({word} definite needs every eigenvalue of that sign, beyond {TOLERANCE:g} of the "
                          "largest)")
