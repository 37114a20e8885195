"""Shared pieces of the nonlinear studies: loops, local stability margin, parallel map, export.

Equilibria, Jacobians and stop tests come from :class:`~smib_analysis.closedloop.ClosedLoop`;
local asymptotic stability is judged by the eigenvalues of the loop's exact Jacobian
(largest real part below ``-STABLE_MARGIN``).
"""

from __future__ import annotations

import concurrent.futures as cf
import csv
import io
import json
import math
import multiprocessing

from ..closedloop import ClosedLoop
from ..jsonsafe import clean
from ..results import atomic_write

__all__ = ["parallel_map", "write_table", "STABLE_MARGIN", "DEFAULT_WORKERS", "warm", "loops_for"]

#: an equilibrium is locally asymptotically stable when max Re(eig) < -STABLE_MARGIN (1/s)
STABLE_MARGIN = 1e-6
#: worker processes of the sweeps (this project's machine has 2 cores)
DEFAULT_WORKERS = 2


def loops_for(names, measurement="measured", params=None) -> dict:
    """``{name: ClosedLoop}`` for controller names (or ``"open_loop"``) at the nominal ``params``."""
    return {n: ClosedLoop(n, measurement, params) for n in names}


def warm(loops, backends=("math", "numpy")) -> None:
    """Compile the kernels of ``loops`` (ClosedLoop objects) in this process.

    Called before :func:`parallel_map` forks, so every worker inherits the compiled code once.
    """
    for loop in loops:
        for b in backends:
            loop.functions(b)


def parallel_map(fn, jobs, *, workers=DEFAULT_WORKERS, progress=None):
    """``[fn(job) for job in jobs]`` on ``workers`` processes (fork: the parent's compiled caches are inherited).

    ``fn`` must be a module-level function (picklable).  ``progress`` (a
    :class:`~smib_analysis.progress.Progress`) is stepped by the size of each
    finished job (its ``size`` attribute, or ``len(job[-1])`` when the last item is a list, else 1).
    """
    jobs = list(jobs)

    def size(job):
        if hasattr(job, "size"):
            return job.size
        return len(job[-1]) if isinstance(job, tuple) and isinstance(job[-1], list) else 1
    if workers <= 1 or len(jobs) <= 1:
        out = []
        for j in jobs:
            out.append(fn(j))
            if progress is not None:
                progress.step(size(j))
        return out
    ctx = multiprocessing.get_context("fork") if "fork" in multiprocessing.get_all_start_methods() else None
    out = [None] * len(jobs)
    with cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as ex:
        futs = {ex.submit(fn, j): i for i, j in enumerate(jobs)}
        for fu in cf.as_completed(futs):
            i = futs[fu]
            out[i] = fu.result()
            if progress is not None:
                progress.step(size(jobs[i]))
    return out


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
