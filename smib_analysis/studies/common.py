"""Shared pieces of the nonlinear studies: their closed loops, the local stability margin.

Equilibria, Jacobians and stop tests come from :class:`~smib_analysis.closedloop.ClosedLoop`;
local asymptotic stability is judged by the eigenvalues of the loop's exact Jacobian
(largest real part below ``-STABLE_MARGIN``).  Parallel work goes through
an :class:`smib_analysis.executor.Executor` (:mod:`smib_analysis.studies.runner`).
"""

from __future__ import annotations

from ..choices import DEFAULT_MEASUREMENT
from ..spec import LoopSpec

__all__ = ["STABLE_MARGIN", "warm", "loops_for"]

#: an equilibrium is locally asymptotically stable when max Re(eig) < -STABLE_MARGIN (1/s)
STABLE_MARGIN = 1e-6


def loops_for(names, measurement=DEFAULT_MEASUREMENT, params=None) -> dict:
    """``{name: ClosedLoop}`` for controller names (or ``"open_loop"``) at the nominal ``params``."""
    return {n: LoopSpec(n, measurement=measurement, params=params).build() for n in names}


def warm(loops, backends=("math", "numpy")) -> None:
    """Compile the kernels of ``loops`` (ClosedLoop objects) in this process.

    Called before :func:`~smib_analysis.executor.parallel_map` forks, so every worker inherits the
    compiled code once.
    """
    for loop in loops:
        for b in backends:
            loop.functions(b)
