"""Errata: the derived model compared with the printed equations, one record per item.

A check is a function ``() -> CheckRecord | list[CheckRecord]`` registered
with :func:`register_check` in a module listed in :data:`CHECK_MODULES`.  Checks
compare the derivation (:mod:`smib_analysis.model`, first principles) with the
transcription (:mod:`smib_analysis.transcription`) through the verification
engine (:func:`smib_analysis.checks.engine.compare`: exact zero test + numeric
second opinion) and the correction grammar (:mod:`smib_analysis.checks.corrections`);
no verdict is typed in.  Verdicts and the record type:
:mod:`smib_analysis.checks.record`.

>>> from smib_analysis.checks.errata import run_errata   # doctest: +SKIP
>>> [r.verdict for r in run_errata()][:1]                # doctest: +SKIP
['consistent']
"""

from __future__ import annotations

import importlib
from typing import Callable

from ..record import CheckRecord

__all__ = ["CHECK_MODULES", "register_check", "registered_checks", "run_errata"]

#: modules under smib_analysis.checks.errata whose checks run, in order
CHECK_MODULES: tuple[str, ...] = ("model_checks", "model_extra_checks", "section3_checks", "appendix_checks",
                                  "wording_checks")

_CHECKS: list[Callable] = []


def register_check(fn: Callable) -> Callable:
    """Decorator: add ``fn`` (``() -> CheckRecord | list``) to the checks run by :func:`run_errata`."""
    if fn not in _CHECKS:
        _CHECKS.append(fn)
    return fn


def registered_checks() -> tuple[Callable, ...]:
    """Import :data:`CHECK_MODULES` and return every registered check, in order."""
    for name in CHECK_MODULES:
        importlib.import_module(f"{__name__}.{name}")
    return tuple(_CHECKS)


_CACHE: dict[tuple, tuple] = {}


def run_errata(progress: Callable[[], None] | None = None) -> list[CheckRecord]:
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
