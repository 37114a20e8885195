"""The report's equation blocks: the model (1) and the paper's laws (14), (16), (19), taken from the errata records.

Rendering only: every expression shown is one the errata checked
(:class:`~smib_analysis.checks.record.CheckRecord`): the printed form where the verdict is
``consistent`` (for an ambiguous item: the printed form, with the reading it holds under), the
corrected printed form of a ``misprint``.  The HTML shows them as MathML
(:mod:`.mathml`); the Markdown keeps plain text.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .. import symbols as S
from .document import Preformatted
from .mathml import equation_html, markup

__all__ = ["Equation", "Equations", "model_equations", "law_equations", "MODEL_TEXT"]

#: the model as plain text (Markdown, and the HTML's fallback when the errata are absent)
MODEL_TEXT = ("dδ/dt  = ω − ω_s\n"
              "dω/dt  = (P_m − P_E − D(ω − ω_s)) / M\n"
              "dE/dt  = −X_dΣ/(X'_dΣ T'_0) E + (X_d − X'_d)/(X'_dΣ T'_0) V∞ cos δ + u_f/T'_0\n"
              "dB_L/dt = (−(B_L − B_L0) + u_r)/T_r          (printed (1): +(B_L − B_L0), an unstable lag)\n"
              "P_E = E V∞ sin δ / (X'_dΣ − (X'_d + X_T) X_L (B_L − B_C))")

_P_E = sp.Symbol("P_E", real=True)
#: errata item -> (left-hand side, is a time derivative, note) of the model block
_MODEL = {"(1) ddelta/dt": (S.delta, True, ""),
          "(1) domega/dt": (S.omega, True, ""),
          "(1) dE/dt": (S.E, True, "the paper's E dynamics (reading 'paper')"),
          "(1) dB_L/dt": (S.B_L, True, "corrected: printed (1) has +(B_L − B_L0), an unstable lag"),
          "(1) P_E": (_P_E, False, "printed SVC convention B_sh = B_L − B_C")}
#: errata item -> left-hand side of the laws block
_LAWS = {"(14) P~": sp.Symbol("Ptilde"), "(14) Q~": sp.Symbol("Qtilde"),
         "(16) u_f/T'_0": S.u_f / S.T0, "(16) u_r/T_r": S.u_r / S.T_r,
         "(19) u_f/T'_0": S.u_f / S.T0, "(19) u_r/T_r": S.u_r / S.T_r}


@dataclass(frozen=True)
class Equation:
    """One displayed equation ``lhs = rhs``.

    Attributes
    ----------
    lhs, rhs : sympy.Basic
    label : str
        The paper's equation number, e.g. ``"(16)"``.
    note : str
    derivative : bool
        Show the left-hand side as its time derivative d(lhs)/dt.
    """

    lhs: object
    rhs: object
    label: str = ""
    note: str = ""
    derivative: bool = False

    @property
    def text(self) -> str:
        """Plain text: ``d(lhs)/dt = rhs  label  (note)``."""
        lhs = f"d{self.lhs}/dt" if self.derivative else str(self.lhs)
        return f"{lhs} = {self.rhs}" + (f"   {self.label}" if self.label else "") + \
            (f"   ({self.note})" if self.note else "")

    def to_html(self) -> str:
        """A ``<div class="equation">`` with the equation as MathML, its number and note."""
        lhs = markup(self.lhs)
        if self.derivative:
            lhs = f"<mfrac><mrow><mi>d</mi>{lhs}</mrow><mrow><mi>d</mi><mi>t</mi></mrow></mfrac>"
        return equation_html(lhs, self.rhs, self.label, self.note, alttext=self.text)


@dataclass(frozen=True)
class Equations:
    """A block of equations: MathML in HTML, ``text`` (or each equation's text) in Markdown."""

    equations: tuple
    text: str = ""

    def to_markdown(self) -> str:
        """A plain-text code block: ``text``, or one line per equation."""
        body = self.text or "\n".join(e.text for e in self.equations)
        return "```text\n" + body.rstrip("\n") + "\n```\n"

    def to_html(self) -> str:
        """The equations as MathML in a ``<div class="equations">``."""
        return '<div class="equations">' + "".join(e.to_html() for e in self.equations) + "</div>"


def _shown(record):
    """The expression the report shows for a record and the words on its verdict (``None`` if none fits)."""
    if record.verdict == "misprint" and isinstance(record.correction, sp.Basic):
        return record.correction, "corrected"
    if record.verdict in ("consistent", "ambiguous") and isinstance(record.printed, sp.Basic):
        return record.printed, ""
    return None, ""


def model_equations(records):
    """The model block (1) from the errata records; the plain :data:`MODEL_TEXT` when a record is missing."""
    by = {r.item: r for r in records}
    rows = []
    for item, (lhs, deriv, note) in _MODEL.items():
        expr = _shown(by[item])[0] if item in by else None
        if expr is None:
            return Preformatted(MODEL_TEXT)
        rows.append(Equation(lhs, expr, "(1)", note, deriv))
    return Equations(tuple(rows), MODEL_TEXT)


def law_equations(records):
    """The laws (14), (16), (19) as printed (corrected where a misprint); ``None`` without the errata."""
    by = {r.item: r for r in records}
    rows = []
    for item, lhs in _LAWS.items():
        if item not in by:
            continue
        expr, words = _shown(by[item])
        if expr is not None:
            label = item.split(" ", 1)[0]
            rows.append(Equation(lhs, expr, label, words))
    return Equations(tuple(rows)) if rows else None
