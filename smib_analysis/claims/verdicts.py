"""The verdict framework: a claim judged on every variant, and one verdict that says what it depends on.

A :class:`Claim` has a pure ``check(evidence) -> (text, holds)``; ``holds`` is ``True``,
``False`` or :data:`NOT_MEASURABLE` (the criterion cannot be measured honestly), and a
check raises :class:`MissingEvidence` when the evidence it needs is absent.  Evaluated on
the evidence of one variant it gives one :class:`Cell` with the outcome

``holds`` / ``fails`` / ``not measurable``
    what the check returned;
``not evaluated``
    the variant lacks the evidence (never dropped: the cell says so).

:func:`evaluate_claims` turns the cells of every variant into one verdict
(:data:`VERDICTS`):

``supported`` / ``not supported`` / ``not measurable``
    every variant agrees (every cell evaluated);
``supported where evaluated`` / ``not supported where evaluated`` / ``not measurable where evaluated``
    every evaluated cell agrees, and some cells are ``not evaluated``;
``depends on <axes>``
    the outcome changes between variants; ``<axes>`` is the smallest set of axes
    (:data:`~.readings.AXIS_ORDER`) whose values determine the outcome of every evaluated
    cell, and :attr:`ClaimResult.by_reading` gives the outcome for each combination of
    their values (the compact table of the report);
``not evaluated``
    no variant has the evidence.

A claim whose evidence rests on the package's reconstruction of the I&I law of [15] (the
paper does not print it) has ``reconstruction=True``: its verdict reads ``on the
reconstruction: <verdict>`` and it is never counted as a verdict on the law of [15].

Every claim declares its **kind** (:data:`KINDS`); the kind decides the criterion:

``structural``
    an identity, a form, a number printed in the paper: symbolic or exact checks;
``asymptotic``
    a limit as ``t -> inf`` (stability of ``x_e``, "settles to", "regulated to"): convergence on
    the run continued to the long horizon, in absolute bands (:mod:`.criteria`, "Asymptotic claims"),
    or the linearisation at ``x_e``;
``transient``
    what a figure shows within its window (peaks, "quick", "damps"): read up to the figures' horizon;
``comparative``
    law A against law B on a transient measure, beyond the tie tolerance;
``regional``
    a statement for every initial state of a set (the region study's grid).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Callable

from .readings import AXIS_LABELS, AXIS_ORDER

__all__ = ["KINDS", "RECONSTRUCTION", "Claim", "ClaimResult", "Cell", "MissingEvidence", "NOT_MEASURABLE", "OUTCOMES", "VERDICTS",
           "evaluate_claims", "dependence", "all_parts"]

#: a check's ``holds`` when its criterion cannot be measured honestly
NOT_MEASURABLE = "not measurable"
#: outcome of one cell (claim x variant)
OUTCOMES = ("holds", "fails", NOT_MEASURABLE, "not evaluated")
#: the verdicts (plus ``"depends on <axes>"``)
VERDICTS = ("supported", "not supported", NOT_MEASURABLE, "supported where evaluated",
            "not supported where evaluated", "not measurable where evaluated", "depends on <axes>", "not evaluated")
#: kind -> the criterion it implies (see the module docstring)
KINDS = {
    "structural": "symbolic identity, form or printed number, checked exactly",
    "asymptotic": "convergence to x_e on the run continued to the long horizon (absolute bands, at rest), or the "
                  "linearisation at x_e",
    "transient": "what the figures show, read up to the figures' horizon",
    "comparative": "law against law on a transient measure, beyond the tie tolerance",
    "regional": "every initial state of a set (the region study's grid)",
}
#: prefix of the verdict of a claim that rests on the I&I reconstruction
RECONSTRUCTION = "on the reconstruction: "
_UNIFORM = {"holds": "supported", "fails": "not supported", NOT_MEASURABLE: NOT_MEASURABLE}


class MissingEvidence(Exception):
    """Evidence a claim needs is absent."""


@dataclass(frozen=True)
class Claim:
    """One claim of the paper.

    Attributes
    ----------
    key : str
    source : str
        Where it is made (abstract, section, equation).
    quote : str
        The paper's words.
    criterion : str
        The quantitative test applied (constants of :mod:`.criteria`).
    check : callable
        ``check(evidence) -> (text, holds)``; raises :class:`MissingEvidence` for absent evidence.
    kind : str
        One of :data:`KINDS`.
    reconstruction : bool
        The evidence rests on the reconstruction of the I&I law of [15] (verdict class of its own).
    parameters : tuple of str
        The criterion parameters (:data:`~.criteria.PARAMETERS`) the check reads: the sensitivity
        sweep varies each over its range.
    """

    key: str
    source: str
    quote: str
    criterion: str
    check: Callable
    kind: str = "transient"
    reconstruction: bool = False
    parameters: tuple = ()

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"claim {self.key!r}: kind {self.kind!r} is not one of {', '.join(KINDS)}")


@dataclass(frozen=True)
class Cell:
    """One claim on one variant: its outcome (:data:`OUTCOMES`) and the measured numbers as text."""

    outcome: str
    text: str


@dataclass(frozen=True)
class ClaimResult:
    """A claim with its cells on every variant and its verdict.

    Attributes
    ----------
    verdict : str
        One of :data:`VERDICTS` (``depends on`` followed by the axes' labels).
    evidence : str
        The text of the default variant's cell.
    cells : dict
        ``{variant: Cell}`` for every variant, in the variants' order.
    depends_on : tuple of str
        The axes the outcome depends on (empty when it does not).
    by_reading : tuple
        ``((value on each axis of depends_on, ...), outcome)`` for every combination of their values.
    coverage : (int, int)
        Cells evaluated, cells in all.
    kind : str
        The claim's kind (:data:`KINDS`).
    reconstruction : bool
        The verdict is on the I&I reconstruction, not on the law of [15].
    sensitivity : tuple
        ``(text, ...)`` of the criterion sweep (:mod:`.sensitivity`): empty when not computed.
    robust : bool or None
        ``True`` when the verdict holds over every parameter's range, ``False`` when some parameter
        flips it, ``None`` when not computed.
    """

    key: str
    source: str
    quote: str
    criterion: str
    verdict: str
    evidence: str
    cells: dict = field(default_factory=dict)
    depends_on: tuple = ()
    by_reading: tuple = ()
    coverage: tuple = (0, 0)
    kind: str = "transient"
    reconstruction: bool = False
    sensitivity: tuple = ()
    robust: object = None

    @property
    def base_verdict(self) -> str:
        """The verdict without the ``on the reconstruction:`` prefix."""
        return self.verdict[len(RECONSTRUCTION):] if self.verdict.startswith(RECONSTRUCTION) else self.verdict

    def _repr_html_(self) -> str:
        """This claim as a one-row ledger table for Jupyter (:func:`smib_analysis.richdisplay.claims_html`)."""
        from ..richdisplay import claims_html
        return claims_html([self])

    @property
    def per_variant(self) -> dict:
        """``{variant: (text, holds)}`` with ``holds`` ``True``/``False``/``"not measurable"``/``None``."""
        conv = {"holds": True, "fails": False, NOT_MEASURABLE: NOT_MEASURABLE, "not evaluated": None}
        return {k: (c.text, conv[c.outcome]) for k, c in self.cells.items()}

    def as_dict(self) -> dict:
        """Plain data (JSON-ready)."""
        return {"key": self.key, "source": self.source, "quote": self.quote, "criterion": self.criterion,
                "verdict": self.verdict, "kind": self.kind, "reconstruction": self.reconstruction,
                "sensitivity": list(self.sensitivity), "robust": self.robust, "evidence": self.evidence, "depends_on": list(self.depends_on),
                "by_reading": [{"reading": list(v), "outcome": o} for v, o in self.by_reading],
                "coverage": {"evaluated": self.coverage[0], "variants": self.coverage[1]},
                "cells": {k: {"outcome": c.outcome, "evidence": c.text} for k, c in self.cells.items()}}


def all_parts(parts):
    """``(joined texts, every holds)`` of ``[(text, holds), ...]`` (``NOT_MEASURABLE`` is not allowed here)."""
    return "; ".join(t for t, _ in parts), all(h is True for _, h in parts)


def _cell(claim, ev) -> Cell:
    try:
        text, holds = claim.check(ev)
    except MissingEvidence as exc:
        return Cell("not evaluated", f"missing evidence: {exc}")
    if holds == NOT_MEASURABLE:
        return Cell(NOT_MEASURABLE, text)
    return Cell("holds" if bool(holds) else "fails", text)


def _value(reading, axis):
    return reading.get(axis) if hasattr(reading, "get") else getattr(reading, axis)


def dependence(outcomes: dict, readings: dict, axes=AXIS_ORDER) -> tuple:
    """The smallest set of ``axes`` whose values determine every outcome of ``outcomes``.

    Parameters
    ----------
    outcomes : dict
        ``{variant: outcome}`` of the evaluated cells.
    readings : dict
        ``{variant: Reading or {axis: value}}``.
    axes : sequence of str
        Candidate axes, in the order preferred (among sets of one size the first found wins).

    Returns
    -------
    tuple of str
        Empty when every outcome is the same.
    """
    if len(set(outcomes.values())) <= 1:
        return ()
    varying = [a for a in axes if len({_value(readings[v], a) for v in outcomes}) > 1]
    for size in range(1, len(varying) + 1):
        for subset in itertools.combinations(varying, size):
            seen = {}
            if all(seen.setdefault(tuple(_value(readings[v], a) for a in subset), o) == o
                   for v, o in outcomes.items()):
                return subset
    return tuple(varying)


def _by_reading(cells, readings, axes):
    combos = {}
    for v, c in cells.items():
        key = tuple(_value(readings[v], a) for a in axes)
        combos.setdefault(key, set())
        if c.outcome != "not evaluated":
            combos[key].add(c.outcome)
    return tuple((k, next(iter(o)) if o else "not evaluated") for k, o in combos.items())


def evaluate_claims(evidence: dict, readings: dict | None = None, *, claims, default: str | None = None,
                    axes=AXIS_ORDER) -> list:
    """Judge every claim on every variant (see the module docstring).

    Parameters
    ----------
    evidence : dict
        ``{variant: evidence dict}`` (:mod:`.evidence`), in the order the variants are shown.
    readings : dict, optional
        ``{variant: Reading or {axis: value}}``; default: each variant its own value of one axis
        ``"variant"``.
    claims : sequence of Claim
        E.g. :data:`smib_analysis.claims.CLAIMS` + :data:`smib_analysis.claims.STUDY_CLAIMS`.
    default : str, optional
        The variant whose cell text is :attr:`ClaimResult.evidence` (default: the first).
    axes : sequence of str
        Axes considered for ``depends on`` (default :data:`~.readings.AXIS_ORDER`).

    Returns
    -------
    list of ClaimResult
    """
    if not evidence:
        raise ValueError("evidence of at least one variant is needed")
    if readings is None:
        readings, axes = {v: {"variant": v} for v in evidence}, ("variant",)
    missing = [v for v in evidence if v not in readings]
    if missing:
        raise ValueError(f"no reading given for variant(s) {', '.join(missing)}")
    default = next(iter(evidence)) if default is None else default
    if default not in evidence:
        raise ValueError(f"default variant {default!r} has no evidence")
    out = []
    for cl in claims:
        cells = {v: _cell(cl, ev) for v, ev in evidence.items()}
        done = {v: c.outcome for v, c in cells.items() if c.outcome != "not evaluated"}
        dep = dependence(done, readings, axes)
        if not done:
            verdict = "not evaluated"
        elif not dep:
            verdict = _UNIFORM[next(iter(done.values()))]
            if len(done) < len(cells):
                verdict += " where evaluated"
        else:
            verdict = "depends on " + " and ".join(AXIS_LABELS.get(a, a) for a in dep)
        if cl.reconstruction:
            verdict = RECONSTRUCTION + verdict
        out.append(ClaimResult(cl.key, cl.source, cl.quote, cl.criterion, verdict, cells[default].text, cells,
                               dep, _by_reading(cells, readings, dep) if dep else (), (len(done), len(cells)),
                               cl.kind, cl.reconstruction))
    return out
