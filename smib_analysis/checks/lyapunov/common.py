"""Shared pieces of the Lyapunov checks: the sample region, identity and fact records, the printed f, g.

An *identity* claim ``lhs == rhs`` is decided by the engine's zero test
(:func:`smib_analysis.checks.engine.compare`: exact test, numeric second opinion on
:func:`lyapunov_env`, :data:`~smib_analysis.checks.engine.TOLERANCE`); a *fact* is a
computed yes/no (a region boundary, a determinant, eigenvalues) with its numbers in
the note.  Both are :class:`~smib_analysis.checks.record.CheckRecord` with the
controller's registry name, verdict ``consistent`` (the claim holds) or
``inconsistent`` (it does not).
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from ... import symbols as S
from ...controllers import get_controller
from ...controllers import immersion_invariance as ii
from ...controllers.base import GENERIC_SYMBOLS
from ..engine import compare
from ..numeric import as_basic, sample_env
from ..record import CONSISTENT, EVIDENCE_DEFINITE, EVIDENCE_RATE, INCONSISTENT, CheckRecord

__all__ = ["lyapunov_env", "delta_sq", "identity", "fact", "short", "printed_fg", "gains", "NU1",
           "EVIDENCE_RATE", "EVIDENCE_DEFINITE", "THETA"]

#: ``x1 + delta_e`` (rad), the angle of every trigonometric term of the state-space model
THETA = S.x1 + S.delta_e
#: an opaque first input ``u_f/T'_0`` (pu/s) for claims that hold for any ``v1``
NU1 = sp.Symbol("nu1", real=True)

_CONTROLLERS = ("backstepping_like", "backstepping", "immersion_invariance")


def gains(name) -> tuple[sp.Symbol, ...]:
    """The gain symbols of the registry controller ``name``."""
    return get_controller(name).gains_type.symbols()


def delta_sq() -> sp.Expr:
    """``Delta(x1, x3)^2`` (pu^2) of the I&I reconstruction, from its public ``V_t``.

    ``V_t = (1 + x4/x3) Delta/X'_dSigma`` (:func:`~smib_analysis.controllers.immersion_invariance.terminal_voltage`),
    so ``Delta = V_t X'_dSigma/(1 + x4/x3)``; SymPy cancels the factor exactly.
    """
    return (ii.terminal_voltage() * S.X_dSp / (1 + S.x4 / S.x3)) ** 2


@lru_cache(maxsize=None)
def lyapunov_env() -> dict:
    """The sample of the Lyapunov checks: :func:`~smib_analysis.checks.numeric.sample_env` (200 points, seed 1).

    Adds every controller gain in (0.5, 30), the opaque ``F3, F4, G41`` of
    :func:`~smib_analysis.controllers.base.generic_model` in (-2, 2) and ``G31, G42`` in
    (1, 3) (away from the singular set), :data:`NU1` in (-2, 2) pu/s, and the I&I
    :data:`~smib_analysis.controllers.immersion_invariance.ROOT` = ``sqrt(Delta^2)``.
    """
    F3, F4, G31, G41, G42 = GENERIC_SYMBOLS
    extra = {s: (0.5, 30.0) for name in _CONTROLLERS for s in gains(name)}
    extra.update({F3: (-2.0, 2.0), F4: (-2.0, 2.0), G41: (-2.0, 2.0), G31: (1.0, 3.0), G42: (1.0, 3.0),
                  NU1: (-2.0, 2.0)})
    return sample_env(200, 1, extra=extra, derived={ii.ROOT: sp.sqrt(delta_sq())})


def short(expr, limit: int = 400) -> str:
    """``str(expr)``, cut after ``limit`` characters (`` ...`` appended)."""
    text = str(expr)
    return text if len(text) <= limit else text[:limit] + " ..."


def _difference_text(diff: tuple) -> str:
    parts = [short(sp.factor(d)) if d != 0 else "0" for d in diff]
    return parts[0] if len(parts) == 1 else "[" + ", ".join(parts) + "]"


def identity(controller, equation, claim, lhs, rhs=0, exact=True, evidence=None, algebraic=None,
             note: str = "") -> CheckRecord:
    """The claim ``lhs == rhs`` (scalars or equal-length vectors) as a record.

    Parameters
    ----------
    controller, equation, claim : str
        Registry name, the paper's equation the claim is about, the claim's text (the ``item``).
    lhs, rhs : sympy expressions or vectors
        The computed side and the claimed side.
    exact : bool
        Run the exact test (False: the numeric opinion alone decides).
    evidence : str, optional
        Evidence key for the claims ledger (:data:`EVIDENCE_RATE`, :data:`EVIDENCE_DEFINITE`).
    algebraic : dict, optional
        Radical symbols for the exact test (``{ROOT: Delta^2}``).
    note : str
        Text appended to the generated note.
    """
    cmp = compare(lhs, rhs, env=lyapunov_env(), exact=exact, algebraic=algebraic)
    holds = cmp.equal if exact else cmp.numeric
    details = {} if evidence is None else {"evidence": evidence}
    if exact:
        details["difference"] = "0" if cmp.symbolic else _difference_text(cmp.difference)
        text = (f"{'holds' if holds else 'does not hold'} ({cmp.opinions()})"
                + ("" if cmp.symbolic else f"; computed - claimed = {details['difference']}"))
    else:
        text = (f"{'holds' if holds else 'does not hold'} (numeric opinion only: relative residual "
                f"{cmp.residual:.3e} on the sample points)")
    return CheckRecord(equation, claim, _side(rhs), _side(lhs), CONSISTENT if holds else INCONSISTENT, None,
                       text + (f"; {note}" if note else ""), cmp.residual, details, controller)


def _side(value) -> str:
    return short(list(value) if isinstance(value, (sp.MatrixBase, tuple)) else value)


def fact(controller, equation, claim, holds: bool, note: str, evidence=None, residual=None) -> CheckRecord:
    """A computed yes/no claim (no zero test): ``holds`` and the numbers behind it in ``note``.

    ``residual`` (dimensionless) only for a fact that is itself a relative residual.
    """
    details = {} if evidence is None else {"evidence": evidence}
    return CheckRecord(equation, claim, None, None, CONSISTENT if holds else INCONSISTENT, None, note,
                       residual, details, controller)


@lru_cache(maxsize=None)
def printed_fg():
    """``(f, g)`` of (4)-(5) exactly as printed (f3 with ``b V sin 2(x1+delta_e)/X'_dSigma``, f4 without 1/T_r)."""
    from ...transcription import PRINTED, REFS as R
    defs = {R["Mt"]: PRINTED["(5) M~"].expr, R["Nt"]: PRINTED["(5) N~"].expr,
            R["g31"]: PRINTED["(4) g31"].expr, R["f3"]: PRINTED["(4) f3"].expr}
    bl = {S.B_L: PRINTED["(5) B_L"].expr}

    def res(e):
        return S.expand_definitions(as_basic(e).xreplace(defs).xreplace(bl))

    f = [PRINTED["(4) f1"].expr, PRINTED["(4) f2"].expr, PRINTED["(4) f3"].expr, PRINTED["(4) f4"].expr]
    g = [[0, 0], [0, 0], [PRINTED["(4) g31"].expr, 0], [PRINTED["(4) g41"].expr, PRINTED["(4) g42"].expr]]
    return (sp.ImmutableMatrix([res(e) for e in f]),
            sp.ImmutableMatrix([[res(e) for e in row] for row in g]))
