"""Shared pieces of the nonlinear studies: their closed loops, the local stability margin, table export.

Equilibria, Jacobians and stop tests come from :class:`~smib_analysis.closedloop.ClosedLoop`;
local asymptotic stability is judged by the eigenvalues of the loop's exact Jacobian
(largest real part below ``-STABLE_MARGIN``).  Parallel work goes through
an :class:`smib_analysis.executor.Executor` (:mod:`smib_analysis.studies.runner`).
"""

from __future__ import annotations

import json

from ..choices import DEFAULT_MEASUREMENT
from ..fileio import atomic_write
from ..jsonsafe import clean
from ..spec import LoopSpec
from .store import render_rows

__all__ = ["write_table", "STABLE_MARGIN", "warm", "loops_for"]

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


def write_table(rows: list[dict], path=None, fmt="csv", meta=None, columns=None) -> str:
    """Rows as CSV (header = ``columns``, default the keys of the first row) or JSON ``{"meta", "rows"}``.

    CSV cells: non-finite floats empty (:func:`smib_analysis.studies.store.render_rows`, the parts' formatter);
    written atomically to ``path`` when given.
    """
    if fmt == "json":
        text = json.dumps(clean({"meta": meta or {}, "rows": rows}), allow_nan=False, indent=1)
    else:
        keys = list(columns) if columns is not None else (list(rows[0]) if rows else [])
        text = render_rows(rows, keys)
    if path is not None:
        atomic_write(path, text)
    return text
