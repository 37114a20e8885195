"""The tasks of the CCT study (:func:`smib_analysis.studies.cct.cct_study`): what one task carries, its table.

A :class:`CCTTask` names a controller and a few (location, P_m, reclose) configurations
(parameters only); the worker runs one bisection per configuration
(:func:`~smib_analysis.studies.cct.critical_clearing_time`), building the closed loop from
the controller's name (compiled once per process).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..parameters import PlantParameters

__all__ = ["COLUMNS", "PARSERS", "CCTTask", "cct_records", "summarize_cct"]

#: the columns of the study's table (:meth:`CCTPoint.as_dict`)
COLUMNS = ("controller", "location", "P_m", "reclose", "cct", "censored", "reason", "runs", "classical")
_B = {"True": True, "False": False}.get
#: the parser of each column's CSV text, in column order
PARSERS = (str, float, float, _B, float, _B, str, int, _B)


@dataclass(frozen=True)
class CCTTask:
    """The (location, P_m, reclose) configurations ``configs`` of one controller (parameters only)."""

    controller: str
    configs: tuple
    params: PlantParameters | None
    measurement: str
    tol: float
    t_max: float

    @property
    def size(self) -> int:
        """Configurations in the task."""
        return len(self.configs)

    def describe(self) -> str:
        """The chunk and its parameters, for error messages."""
        cf = ", ".join(f"(lambda {lam!r}, P_m {pm!r}, {'reclose' if rc else 'no reclose'})" for lam, pm, rc in
                       self.configs[:3]) + (" ..." if len(self.configs) > 3 else "")
        return f"CCT: controller {self.controller!r}, configurations {cf}, tol {self.tol!r} s, t_max {self.t_max!r} s"


def cct_records(task: CCTTask, points) -> list[list]:
    """The table rows (lists in :data:`COLUMNS` order) of a task's :class:`~.cct.CCTPoint` results."""
    return [[getattr(p, c) for c in COLUMNS] for p in points]


def summarize_cct(cells, names) -> dict:
    """``{"cct": {controller: points, censored, cct_min_s, cct_max_s}}`` from the rows' CSV cells (text)."""
    out = {c: {"points": 0, "censored": 0, "cct_min_s": None, "cct_max_s": None} for c in names}
    for r in cells:
        s, cct = out[r[0]], float(r[4])
        s["points"] += 1
        s["censored"] += r[5] == "True"
        s["cct_min_s"] = cct if s["cct_min_s"] is None else min(s["cct_min_s"], cct)
        s["cct_max_s"] = cct if s["cct_max_s"] is None else max(s["cct_max_s"], cct)
    return {"cct": out}
