"""The verification engine and the checks built on it: errata of the printed equations, Lyapunov claims.

One zero test, one tolerance, one record type:

:mod:`~smib_analysis.checks.engine`
    :func:`~smib_analysis.checks.engine.compare`: is ``lhs - rhs`` zero?  The exact
    SymPy test first, a numeric second opinion at random points of the valid region;
    :data:`~smib_analysis.checks.engine.TOLERANCE` and its rationale.
:mod:`~smib_analysis.checks.numeric`
    the sample region and the tree interpreter of the numeric opinion.
:mod:`~smib_analysis.checks.record`
    :class:`~smib_analysis.checks.record.CheckRecord` and the verdicts.
:mod:`~smib_analysis.checks.corrections`
    the correction grammar (the minimal edit that repairs a misprint) and ``judge``.
:mod:`~smib_analysis.checks.errata`
    one record per printed item of the paper (:func:`~smib_analysis.checks.errata.run_errata`).
:mod:`~smib_analysis.checks.lyapunov`
    one record per Lyapunov claim (:func:`~smib_analysis.checks.lyapunov.lyapunov_checks`).

The checks import the plant, the transcription and the controllers (symbolic) and
nothing numeric beyond numpy/SciPy; the report and the commands read their records.

>>> from smib_analysis.checks import compare
>>> import sympy as sp
>>> from smib_analysis import symbols as S
>>> th = S.x1 + S.delta_e
>>> compare(sp.sin(2 * th), 2 * sp.sin(th) * sp.cos(th)).equal
True
"""

from __future__ import annotations

from .engine import TOLERANCE, Comparison, compare
from .errata import run_errata
from .lyapunov import lyapunov_checks, lyapunov_evidence
from .record import AMBIGUOUS, CONSISTENT, INCONSISTENT, MISPRINT, VERDICTS, CheckRecord

__all__ = ["TOLERANCE", "Comparison", "compare", "CheckRecord", "VERDICTS", "CONSISTENT", "MISPRINT",
           "AMBIGUOUS", "INCONSISTENT", "run_errata", "lyapunov_checks", "lyapunov_evidence"]
