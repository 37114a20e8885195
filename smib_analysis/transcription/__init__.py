"""The paper's printed equations, verbatim, each with its equation number.

Every item is a :class:`PrintedItem`: the label (``"(4) f3"``), the equation number
(``"(4)"``), the LaTeX text exactly as it stands in our text copy of the paper, and
a SymPy expression built *exactly as printed* (misprints included; nothing is fixed
here: the comparison with the derivation is :mod:`smib_analysis.checks.errata`).

Convention for identities: ``expr`` is the right-hand side and ``lhs`` the
left-hand side (a SymPy symbol or expression, or ``None`` for items that are not
``lhs = rhs``, e.g. the region ``D`` whose ``expr`` is a relational).  Cross
references to other printed quantities (``P_E`` inside (1), ``f_3`` inside f4,
``M~``, ``N~`` ...) are the placeholder symbols of :data:`REFS`; a check resolves
them.

The registry :data:`PRINTED` is filled on first use from the modules named in
:data:`TRANSCRIPTION_MODULES`; each such module defines
``printed_items() -> iterable of PrintedItem``.  Add a module by appending its
name to the tuple.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any

import sympy as sp

__all__ = ["PrintedItem", "PRINTED", "TRANSCRIPTION_MODULES", "REFS", "printed_item",
           "load_printed"]

#: modules under smib_analysis.transcription that contribute items, in order
TRANSCRIPTION_MODULES: tuple[str, ...] = ("model_eqs", "section3", "appendix")

#: placeholder symbols for printed cross references (resolved by the checks)
REFS: dict[str, sp.Symbol] = {name: sp.Symbol(sym, real=True) for name, sym in {
    "P_E": "P_E", "P_e": "P_e", "P_svc": "P_svc",
    "f1": "f_1", "f2": "f_2", "f3": "f_3", "f4": "f_4",
    "g31": "g_31", "g41": "g_41", "g42": "g_42",
    "Mt": "Mtilde", "Nt": "Ntilde", "Delta": "Delta", "V_t": "V_t",
    "xdot1": "xdot_1", "xdot2": "xdot_2", "xdot3": "xdot_3", "xdot4": "xdot_4",
}.items()}


@dataclass(frozen=True)
class PrintedItem:
    """One printed equation (or one row of a printed system).

    Attributes
    ----------
    label : str
        Unique key, e.g. ``"(4) f3"`` or ``"Sec. 4 T_r (first)"``.
    equation : str
        The paper's equation number, e.g. ``"(4)"`` (or a section reference for
        unnumbered formulas, e.g. ``"Sec. 2 V_t"``).
    latex : str
        The printed text, verbatim from our text copy.
    expr : Any
        SymPy expression as printed (right-hand side for identities; a
        relational for a region; a number for a parameter value).
    lhs : Any
        Left-hand side of an identity, or ``None``.
    note : str
        Transcription remarks (extraction artefacts, reading choices).
    """

    label: str
    equation: str
    latex: str
    expr: Any
    lhs: Any = None
    note: str = ""


class _LazyRegistry(dict):
    """A ``dict`` that imports :data:`TRANSCRIPTION_MODULES` on first access."""

    _loaded: tuple = ()

    def _load(self):
        if self._loaded == TRANSCRIPTION_MODULES:
            return
        for name in TRANSCRIPTION_MODULES:
            if name in self._loaded:
                continue
            mod = importlib.import_module(f"{__name__}.{name}")
            for item in mod.printed_items():
                if dict.__contains__(self, item.label):
                    raise ValueError(f"duplicate printed item label {item.label!r}")
                dict.__setitem__(self, item.label, item)
        self._loaded = TRANSCRIPTION_MODULES

    def __getitem__(self, key):
        self._load()
        return dict.__getitem__(self, key)

    def __contains__(self, key):
        self._load()
        return dict.__contains__(self, key)

    def __iter__(self):
        self._load()
        return dict.__iter__(self)

    def __len__(self):
        self._load()
        return dict.__len__(self)

    def get(self, key, default=None):
        self._load()
        return dict.get(self, key, default)

    def keys(self):
        self._load()
        return dict.keys(self)

    def values(self):
        self._load()
        return dict.values(self)

    def items(self):
        self._load()
        return dict.items(self)


#: label -> PrintedItem, filled on first access
PRINTED: dict[str, PrintedItem] = _LazyRegistry()


def load_printed() -> dict[str, PrintedItem]:
    """The filled registry :data:`PRINTED`."""
    PRINTED._load()
    return PRINTED


def printed_item(label: str) -> PrintedItem:
    """The printed item ``label``; raises :class:`~smib_analysis.errors.SmibInputError` if unknown."""
    from ..errors import SmibInputError
    if label not in PRINTED:
        raise SmibInputError("label", label, "one of " + ", ".join(repr(k) for k in PRINTED))
    return PRINTED[label]
