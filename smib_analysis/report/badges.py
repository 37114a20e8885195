"""Verdict badges of the HTML report: a colour class per verdict, and the legend that says what each means.

Five families (:data:`FAMILIES`), each an ordered registry ``(prefix, css class, meaning)``;
a value takes the first entry whose prefix it starts with:

``claim``
    the claims' verdicts (:mod:`smib_analysis.claims.verdicts`): supported, not supported,
    depends on ..., not measurable, not evaluated; "... where evaluated" adds a dashed border;
``cell``
    one cell of the verdict matrix (:data:`CELL_MARKS`: ✓ holds, ✗ fails, n/m, n/e);
``outcome``
    a cell's outcome in words (holds, fails, not measurable, not evaluated);
``errata``
    the errata verdicts (:mod:`smib_analysis.checks.record`): consistent, misprint, ambiguous,
    inconsistent;
``holds``
    a Lyapunov claim: yes (holds) / no.

The word is always printed in the badge: colour is never the only carrier of the verdict.
"""

from __future__ import annotations

from .escape import html_text

from ..claims.verdicts import RECONSTRUCTION

__all__ = ["FAMILIES", "CELL_MARKS", "badge_class", "badge_html", "legend_html", "PARTIAL"]

#: how a cell of the verdict matrix shows its outcome
CELL_MARKS = {"holds": "✓", "fails": "✗", "not measurable": "n/m", "not evaluated": "n/e"}
#: suffix of a verdict reached on the evaluated variants only (shown with a dashed border)
PARTIAL = " where evaluated"

#: family -> ordered ``(prefix, css class, meaning)``; the legend lists them in this order
FAMILIES = {
    "claim": (
        ("supported", "b-ok", "holds under every variant"),
        ("not supported", "b-bad", "fails under every variant"),
        ("depends on", "b-dep", "the outcome changes with the named readings"),
        ("not measurable", "b-nm", "cannot be measured honestly"),
        ("not evaluated", "b-ne", "no variant has the evidence"),
    ),
    "cell": (
        (CELL_MARKS["holds"], "b-ok", "holds under this variant"),
        (CELL_MARKS["fails"], "b-bad", "fails under this variant"),
        (CELL_MARKS["not measurable"], "b-nm", "not measurable"),
        (CELL_MARKS["not evaluated"], "b-ne", "not evaluated (the variant lacks the evidence)"),
    ),
    "outcome": (
        ("holds", "b-ok", ""),
        ("fails", "b-bad", ""),
        ("not measurable", "b-nm", ""),
        ("not evaluated", "b-ne", "the variants lack the evidence"),
    ),
    "errata": (
        ("consistent", "b-ok", "printed = derived"),
        ("misprint", "b-mis", "printed differs; the corrected form fixes it"),
        ("ambiguous", "b-amb", "several readings (see the note)"),
        ("inconsistent", "b-bad", "printed differs, no minimal edit repairs it"),
    ),
    "holds": (
        ("yes", "b-ok", "the claim holds"),
        ("no", "b-bad", "the claim does not hold"),
    ),
}
_TITLES = {"claim": "Verdicts", "cell": "Cells", "outcome": "Outcomes", "errata": "Errata verdicts", "holds": "Lyapunov checks"}


def badge_class(family: str, text: str) -> str:
    """CSS classes of a value's badge (``"badge b-ok"``; ``" b-partial"`` for a verdict "... where evaluated").

    Raises
    ------
    KeyError
        For an unknown family.
    """
    entries = FAMILIES[family]
    recon = family == "claim" and text.startswith(RECONSTRUCTION)
    if recon:
        text = text[len(RECONSTRUCTION):]
    cls = next((c for p, c, _ in entries if text.startswith(p)), "b-other")
    if recon:
        cls += " b-recon"
    if family == "claim" and text.endswith(PARTIAL):
        cls += " b-partial"
    return f"badge {cls}"


def badge_html(family: str, text: str) -> str:
    """``<span class="badge ...">text</span>`` (the text escaped)."""
    return f'<span class="{badge_class(family, text)}">{html_text(text)}</span>'


def legend_html(family: str) -> str:
    """The legend of one family: every badge with its meaning (a ``<p class="legend">``)."""
    items = [f'<span class="legend-item">{badge_html(family, p + (" …" if p == "depends on" else ""))}'
             + (f" {html_text(m)}" if m else "") + "</span>" for p, _, m in FAMILIES[family]]
    if family == "claim":
        items.append(f'<span class="legend-item"><span class="badge b-ok b-partial">… where evaluated</span> '
                     "only the variants with the evidence agree</span>")
    return f'<p class="legend"><strong>{_TITLES[family]}:</strong> ' + " ".join(items) + "</p>"
