"""Errata: the derived model compared with the printed equations, one record per item.

A check is a function ``() -> ErratumRecord | list[ErratumRecord]`` registered
with :func:`register_check` in a module listed in :data:`CHECK_MODULES`.  Checks
compare the derivation (:mod:`smib_analysis.model`, first principles) with the
transcription (:mod:`smib_analysis.transcription`) through
:mod:`smib_analysis.errata.engine` (exact zero test + numeric second opinion +
correction search); no verdict is typed in.

Verdicts (:data:`VERDICTS`)
---------------------------
``consistent``
    printed equals derived (both opinions).
``misprint``
    printed differs; ``correction`` is the minimal edit that makes it consistent.
``ambiguous``
    the printed item admits several readings; the note gives each and what it changes.
``inconsistent``
    printed differs and no edit of the grammar repairs it.

>>> from smib_analysis.errata import run_errata      # doctest: +SKIP
>>> [r.verdict for r in run_errata()][:1]            # doctest: +SKIP
['consistent']
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Any, Callable

__all__ = ["ErratumRecord", "VERDICTS", "CHECK_MODULES", "register_check", "registered_checks",
           "run_errata", "CONSISTENT", "MISPRINT", "AMBIGUOUS", "INCONSISTENT"]

CONSISTENT, MISPRINT, AMBIGUOUS, INCONSISTENT = "consistent", "misprint", "ambiguous", "inconsistent"
VERDICTS = (CONSISTENT, MISPRINT, AMBIGUOUS, INCONSISTENT)

#: modules under smib_analysis.errata whose checks run, in order
CHECK_MODULES: tuple[str, ...] = ("model_checks", "model_extra_checks", "section3_checks", "appendix_checks")

_CHECKS: list[Callable] = []


@dataclass(frozen=True)
class ErratumRecord:
    """The verdict on one printed item.

    Attributes
    ----------
    equation : str
        Equation number, e.g. ``"(4)"``.
    item : str
        The printed item's label, e.g. ``"(4) f3"``.
    printed, derived : Any
        The printed and the derived expression (SymPy objects, numbers or text).
    verdict : str
        One of :data:`VERDICTS`.
    correction : Any
        For a misprint: the corrected printed expression (and ``note`` says the edit);
        for an ambiguity, optionally a dict reading -> expression; else ``None``.
    note : str
        Why: which edit, which reading, poles, numbers.
    residual : float or None
        Relative numeric residual printed vs derived (``NaN``-free; ``None`` if not applicable).
    details : dict
        Extra numbers (JSON-serialisable after ``str``).
    """

    equation: str
    item: str
    printed: Any
    derived: Any
    verdict: str
    correction: Any = None
    note: str = ""
    residual: float | None = None
    details: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict = {self.verdict!r} is invalid: allowed one of {VERDICTS}")

    def as_dict(self) -> dict:
        """JSON-ready dict: ``printed``/``derived`` as strings, ``correction`` as a string (or a dict
        reading -> string for ambiguities), ``details`` values as JSON scalars or strings."""
        return {
            "equation": self.equation, "item": self.item,
            "printed": _string(self.printed), "derived": _string(self.derived),
            "verdict": self.verdict, "correction": _text(self.correction),
            "note": self.note,
            "residual": None if self.residual is None else float(self.residual),
            "details": {k: _text(v) for k, v in self.details.items()},
        }


def _string(value):
    return None if value is None else str(value)


def _text(value):
    if value is None or isinstance(value, (str, bool, int, float)):
        return value
    if isinstance(value, dict):
        return {str(k): _text(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_text(v) for v in value]
    return str(value)


def register_check(fn: Callable) -> Callable:
    """Decorator: add ``fn`` (``() -> ErratumRecord | list``) to the checks run by :func:`run_errata`."""
    if fn not in _CHECKS:
        _CHECKS.append(fn)
    return fn


def registered_checks() -> tuple[Callable, ...]:
    """Import :data:`CHECK_MODULES` and return every registered check, in order."""
    for name in CHECK_MODULES:
        importlib.import_module(f"{__name__}.{name}")
    return tuple(_CHECKS)


_CACHE: dict[tuple, tuple] = {}


def run_errata(progress: Callable[[], None] | None = None) -> list[ErratumRecord]:
    """Run every registered check (cached per process); one record per printed item.

    ``progress`` (optional) is called once after each check that actually runs.
    """
    checks = registered_checks()
    key = tuple(checks)
    if key not in _CACHE:
        out = []
        for check in checks:
            res = check()
            out.extend(res if isinstance(res, (list, tuple)) else [res])
            if progress is not None:
                progress()
        _CACHE[key] = tuple(out)
    return list(_CACHE[key])
