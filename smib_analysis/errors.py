"""Exceptions raised by smib-analysis.

Every bad value a user can give (a parameter, a gain, a scenario file, a CLI
argument) raises :class:`SmibInputError`, a :class:`ValueError` subclass whose
message names the field, the value received and the allowed range.
"""

from __future__ import annotations

import math
from numbers import Real

__all__ = ["SmibInputError", "check_real", "check_choice", "renamed"]


class SmibInputError(ValueError):
    """A user-supplied value is invalid.

    The message always names the offending field, the value received and the
    allowed range or set of choices.  The command-line interface turns it into
    a one-line message and exit code 2.
    """

    def __init__(self, field: str, value: object, allowed: str):
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {_short(value)} is invalid: allowed {allowed}")

    def __reduce__(self):  # picklable (worker processes send it back to the parent)
        return (type(self), (self.field, self.value, self.allowed))


def _short(value: object, limit: int = 200) -> str:
    """``repr(value)``, cut to ``limit`` characters (a one-line message even for a huge value)."""
    try:
        text = repr(value)
    except Exception:  # e.g. an int of more than 4300 digits
        text = f"<{type(value).__name__} without a printable value>"
    text = text.replace("\n", " ")
    return text if len(text) <= limit else text[: limit - 4] + " ..."


def check_real(field: str, value: object, *, lo: float | None = None,
               hi: float | None = None, lo_open: bool = True,
               hi_open: bool = True) -> float:
    """Return ``value`` as a finite float, or raise :class:`SmibInputError`.

    Parameters
    ----------
    field : str
        Name used in the error message.
    value : object
        The value to check. Booleans and strings are refused.
    lo, hi : float, optional
        Bounds; ``None`` means unbounded.
    lo_open, hi_open : bool
        Whether the bound itself is excluded (default: open interval).
    """
    lo_s = "-inf" if lo is None else repr(float(lo))
    hi_s = "inf" if hi is None else repr(float(hi))
    rng = f"a finite real in {'(' if lo_open else '['}{lo_s}, {hi_s}{')' if hi_open else ']'}"
    if isinstance(value, bool) or not isinstance(value, Real):
        raise SmibInputError(field, value, rng)
    try:
        v = float(value)
    except OverflowError:  # an int beyond the float range (e.g. 10**400 from a TOML file)
        raise SmibInputError(field, value, rng) from None
    if not math.isfinite(v):
        raise SmibInputError(field, value, rng)
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise SmibInputError(field, value, rng)
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise SmibInputError(field, value, rng)
    return v


def check_choice(field: str, value: object, choices) -> object:
    """Return ``value`` if it is one of ``choices``, else raise :class:`SmibInputError`."""
    choices = tuple(choices)
    if not isinstance(value, str) or value not in choices:
        raise SmibInputError(field, value, "one of " + ", ".join(repr(c) for c in choices))
    return value


def renamed(old: str, new: str, value: object, current: object = None, *, where: str = "", stacklevel: int = 3):
    """The value of a deprecated argument ``old`` (renamed ``new``): a :class:`DeprecationWarning` naming the new
    name; given together with ``new`` (``current`` not ``None``) it is a :class:`SmibInputError`.

    Returns ``value`` when ``old`` was given (``value`` not ``None``), else ``current``.
    """
    if value is None:
        return current
    import warnings
    what = f"{where}: " if where else ""
    if current is not None:
        raise SmibInputError(f"{what}{old}", value, f"left out: it is the deprecated name of {new}, which is given")
    warnings.warn(f"{what}{old} is deprecated, use {new} (the same value)", DeprecationWarning, stacklevel=stacklevel)
    return value
