"""Shared pieces of the nonlinear studies: their closed loops, the local stability margin, table export.

Equilibria, Jacobians and stop tests come from :class:`~smib_analysis.closedloop.ClosedLoop`;
local asymptotic stability is judged by the eigenvalues of the loop's exact Jacobian
(largest real part below ``-STABLE_MARGIN``).  Parallel work goes through
:func:`smib_analysis.executor.parallel_map`.
"""

from __future__ import annotations

import csv
import io
import json
import math

from ..closedloop import ClosedLoop
from ..fileio import atomic_write
from ..jsonsafe import clean

__all__ = ["write_table", "STABLE_MARGIN", "warm", "loops_for"]

#: an equilibrium is locally asymptotically stable when max Re(eig) < -STABLE_MARGIN (1/s)
STABLE_MARGIN = 1e-6


def loops_for(names, measurement="measured", params=None) -> dict:
    """``{name: ClosedLoop}`` for controller names (or ``"open_loop"``) at the nominal ``params``."""
    return {n: ClosedLoop(n, measurement, params) for n in names}


def warm(loops, backends=("math", "numpy")) -> None:
    """Compile the kernels of ``loops`` (ClosedLoop objects) in this process.

    Called before :func:`~smib_analysis.executor.parallel_map` forks, so every worker inherits the
    compiled code once.
    """
    for loop in loops:
        for b in backends:
            loop.functions(b)


def write_table(rows: list[dict], path=None, fmt="csv", meta=None) -> str:
    """Rows as CSV (header = keys of the first row) or JSON ``{"meta", "rows"}``; atomic write to ``path``."""
    if fmt == "json":
        text = json.dumps(clean({"meta": meta or {}, "rows": rows}), allow_nan=False, indent=1)
    else:
        buf = io.StringIO()
        keys = list(rows[0]) if rows else []
        w = csv.DictWriter(buf, fieldnames=keys, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()})
        text = buf.getvalue()
    if path is not None:
        atomic_write(path, text)
    return text
