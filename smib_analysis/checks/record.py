"""The one record type of every check (errata and Lyapunov): :class:`CheckRecord` and its verdicts.

Verdicts (:data:`VERDICTS`)
---------------------------
``consistent``
    printed (or claimed) equals derived, by both opinions of the zero test
    (:func:`smib_analysis.checks.engine.compare`).  For a Lyapunov claim: the claim holds.
``misprint``
    printed differs; ``correction`` is the minimal edit that makes it consistent.
``ambiguous``
    the printed item admits several readings; the note gives each and what it changes.
``inconsistent``
    printed (or claimed) differs and no edit of the correction grammar repairs it.
    For a Lyapunov claim: the claim does not hold.

>>> from smib_analysis.checks.record import CheckRecord
>>> CheckRecord("(4)", "(4) f1", "x2", "x2", "consistent").holds
True
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = ["CheckRecord", "VERDICTS", "CONSISTENT", "MISPRINT", "AMBIGUOUS", "INCONSISTENT", "EVIDENCE_RATE",
           "EVIDENCE_DEFINITE"]

CONSISTENT, MISPRINT, AMBIGUOUS, INCONSISTENT = "consistent", "misprint", "ambiguous", "inconsistent"
VERDICTS = (CONSISTENT, MISPRINT, AMBIGUOUS, INCONSISTENT)
#: evidence keys a Lyapunov record may carry in ``details["evidence"]`` (read by the claims ledger)
EVIDENCE_RATE, EVIDENCE_DEFINITE = "rate_claim_holds", "positive_definite"


@dataclass(frozen=True)
class CheckRecord:
    """The verdict on one printed item or one claim.

    Attributes
    ----------
    equation : str
        Equation number, e.g. ``"(4)"`` (or a section reference such as ``"Appendix"``).
    item : str
        The printed item's label, e.g. ``"(4) f3"``, or the text of the claim checked.
    printed, derived : Any
        The printed (claimed) and the derived (computed) side: SymPy objects, numbers or text.
    verdict : str
        One of :data:`VERDICTS`.
    correction : Any
        For a misprint: the corrected printed expression (and ``note`` says the edit);
        for an ambiguity, optionally a dict reading -> expression; else ``None``.
    note : str
        Why: which edit, which reading, poles, numbers.
    residual : float or None
        Relative numeric residual printed vs derived in the sense of
        :data:`smib_analysis.checks.engine.TOLERANCE` (dimensionless; ``None`` if not applicable).
    details : dict
        Extra numbers (JSON-serialisable after ``str``).
    controller : str or None
        Registry name of the controller a Lyapunov/closed-loop claim is about; ``None`` for
        items of the printed model.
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
    controller: str | None = None

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict = {self.verdict!r} is invalid: allowed one of {VERDICTS}")

    @property
    def holds(self) -> bool:
        """True when the verdict is ``consistent`` (a claim that holds, an item printed right)."""
        return self.verdict == CONSISTENT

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
            "controller": self.controller,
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
