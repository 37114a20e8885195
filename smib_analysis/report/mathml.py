"""Presentation MathML of the report's expressions (offline: SymPy's MathML printer, no script, no CDN).

:func:`math_html` turns a value of a check record (a SymPy expression, a matrix, a tuple, a
dict of readings, a number or text) into HTML: expressions become ``<math>`` elements
(MathML Core, rendered natively by current browsers), text stays text.  Symbol names are
shown as the paper writes them: ``X'_dSigma`` as X′ with subscript dΣ, ``V_inf`` as V with
subscript ∞, ``Ptilde`` as P̃, ``xdot_2`` as ẋ with subscript 2, Greek names as letters.

>>> import sympy as sp
>>> math_html(sp.Symbol("omega_s"))  # doctest: +ELLIPSIS
'<math alttext="omega_s" displaystyle="true"><msub><mi>ω</mi><mi>s</mi></msub></math>'
"""

from __future__ import annotations

import re

import sympy as sp
from sympy.printing.conventions import split_super_sub
from sympy.printing.mathml import MathMLPresentationPrinter

from .escape import html_text

__all__ = ["math_html", "math_element", "markup", "equation_html", "symbol_parts"]

#: Greek names (as SymPy spells them) -> letters
_GREEK = {"alpha": "α", "beta": "β", "gamma": "γ", "delta": "δ", "epsilon": "ε", "zeta": "ζ", "eta": "η",
          "theta": "θ", "lambda": "λ", "mu": "μ", "xi": "ξ", "pi": "π", "rho": "ρ", "sigma": "σ", "tau": "τ",
          "phi": "φ", "chi": "χ", "psi": "ψ", "omega": "ω", "Gamma": "Γ", "Delta": "Δ", "Theta": "Θ",
          "Lambda": "Λ", "Pi": "Π", "Sigma": "Σ", "Phi": "Φ", "Psi": "Ψ", "Omega": "Ω"}
#: whole subscripts shown as a sign
_SUBSCRIPTS = {"inf": "∞"}
#: name suffix -> accent drawn over the base (``Ptilde``: P with a tilde)
_ACCENTS = {"tilde": "~", "dot": "˙", "hat": "^", "bar": "¯"}
_GREEK_RE = re.compile("|".join(sorted(_GREEK, key=len, reverse=True)))


def _letters(text: str) -> str:
    """A name part with Greek names as letters and primes as ′ (``dSigma`` -> ``dΣ``)."""
    if text in _GREEK:
        return _GREEK[text]
    if text in _SUBSCRIPTS:
        return _SUBSCRIPTS[text]
    return _GREEK_RE.sub(lambda m: _GREEK[m.group(0)], text).replace("'", "′")


def symbol_parts(name: str) -> tuple:
    """``(base, accent or None, subscripts, superscripts)`` of a symbol name, as shown.

    >>> symbol_parts("xdot_2")
    ('x', '˙', ['2'], [])
    >>> symbol_parts("X'_dSigma")
    ('X′', None, ['dΣ'], [])
    """
    base, sups, subs = split_super_sub(name)
    accent = None
    for suffix, mark in _ACCENTS.items():
        if base.endswith(suffix) and len(base) > len(suffix):
            base, accent = base[: -len(suffix)], mark
            break
    return _letters(base), accent, [_letters(s) for s in subs], [_letters(s) for s in sups]


class _Printer(MathMLPresentationPrinter):
    """SymPy's presentation printer with the paper's way of writing the package's symbol names."""

    def _print_Symbol(self, sym, style="plain"):
        base, accent, subs, sups = symbol_parts(sym.name)
        el = self._mi(base)
        if accent is not None:
            over = self.dom.createElement("mover")
            over.setAttribute("accent", "true")
            over.appendChild(el)
            mo = self.dom.createElement("mo")
            mo.appendChild(self.dom.createTextNode(accent))
            over.appendChild(mo)
            el = over
        tag = {(True, False): "msub", (False, True): "msup", (True, True): "msubsup"}.get((bool(subs), bool(sups)))
        if tag is None:
            return el
        x = self.dom.createElement(tag)
        x.appendChild(el)
        for part in ([", ".join(subs)] if subs else []) + ([", ".join(sups)] if sups else []):
            x.appendChild(self._mi(part))
        return x

    _print_RandomSymbol = _print_Symbol

    def _mi(self, text):
        """``<mi>`` of a name; a primed letter (``X′``) as the italic letter and a prime operator."""
        mi = self.dom.createElement("mi")
        letter = text.rstrip("′")
        mi.appendChild(self.dom.createTextNode(letter or text))
        if not letter or letter == text:
            return mi
        row = self.dom.createElement("mrow")
        row.appendChild(mi)
        mo = self.dom.createElement("mo")
        for k, v in (("form", "postfix"), ("lspace", "0"), ("rspace", "0")):
            mo.setAttribute(k, v)
        mo.appendChild(self.dom.createTextNode(text[len(letter):]))
        row.appendChild(mo)
        return row

    def _print_float(self, x):
        return self._print(sp.Float(x))

    def _print_str(self, s):
        mtext = self.dom.createElement("mtext")
        mtext.appendChild(self.dom.createTextNode(s))
        return mtext


def _serialize(node) -> str:
    """XML of a DOM node with ``<``/``>`` of text escaped (SymPy's own writer leaves them raw), its
    entity references (``&InvisibleTimes;``, valid HTML5 names) kept, and an operator ``-`` as the
    minus sign −."""
    if node.nodeType == node.TEXT_NODE:
        if node.data == "-" and node.parentNode is not None and node.parentNode.tagName == "mo":
            return "−"
        return node.data.replace("<", "&lt;").replace(">", "&gt;")
    attrs = "".join(f' {k}="{html_text(v)}"' for k, v in node.attributes.items())
    inner = "".join(_serialize(c) for c in node.childNodes)
    return f"<{node.tagName}{attrs}>{inner}</{node.tagName}>"


def markup(expr) -> str:
    """The presentation MathML of ``expr`` without the ``<math>`` element (to compose equations)."""
    return _serialize(_Printer()._print(expr))


def math_element(expr, display: bool = False) -> str:
    """One ``<math>`` element of a SymPy expression (or matrix, tuple of expressions, number).

    Parameters
    ----------
    expr : sympy.Basic, tuple, int or float
    display : bool
        A block equation (``display="block"``) instead of an inline one; both are in display
        style (full-size fractions).

    Returns
    -------
    str
        ``<math alttext="...">...</math>``; ``alttext`` is the plain-text form (SymPy's ``str``).
    """
    disp = ' display="block"' if display else ""
    return (f'<math alttext="{html_text(str(expr))}"{disp} displaystyle="true">'
            f"{markup(expr)}</math>")


def _is_math(v) -> bool:
    if isinstance(v, bool):
        return False
    if isinstance(v, (sp.Basic, sp.MatrixBase, int, float)):
        return True
    return isinstance(v, (tuple, list)) and bool(v) and all(_is_math(x) for x in v)


def math_html(value) -> str:
    """HTML of one value of a check record: MathML for mathematics, escaped text for text.

    ``None`` gives ``"–"``; a dict gives a list ``key: value`` (each value rendered the same way);
    a tuple or list of text gives the items separated by ``;``.
    """
    if value is None:
        return "–"
    if isinstance(value, dict):
        items = "".join(f"<li>{html_text(str(k))}: {math_html(v)}</li>" for k, v in value.items())
        return f'<ul class="readings">{items}</ul>'
    if _is_math(value):
        return math_element(tuple(value) if isinstance(value, list) else value)
    if isinstance(value, (tuple, list)):
        return "; ".join(math_html(v) for v in value)
    return html_text(str(value))


def equation_html(lhs: str, rhs, label: str = "", note: str = "", alttext: str = "") -> str:
    """A block equation ``lhs = rhs`` with its number and a note.

    Parameters
    ----------
    lhs : str
        MathML markup of the left-hand side (no ``<math>`` element, e.g. from :func:`markup`).
    rhs : sympy.Basic
    label, note : str
        The paper's equation number; a remark shown beside it.
    alttext : str
        Plain text of the whole equation (default: ``str(rhs)``).
    """
    alt = html_text(alttext or str(rhs))
    lab = f'<span class="eq-label">{html_text(label)}</span>' if label else ""
    nt = f'<span class="eq-note">{html_text(note)}</span>' if note else ""
    return (f'<div class="equation"><math display="block" displaystyle="true" alttext="{alt}"><mrow>{lhs}'
            f"<mo>=</mo>{markup(rhs)}</mrow></math>{lab}{nt}</div>")
