"""Reading TOML files (``tomllib`` on Python >= 3.11, ``tomli`` on 3.10) with the package's input errors, and
writing the values the package writes (:func:`toml_value`, used for a report's ``config.toml``).

The file is read by :func:`smib_analysis.fileio.read_text` (regular files only, at most
:data:`~smib_analysis.bounds.MAX_INPUT_BYTES`, UTF-8); every failure, including TOML
nested too deeply for the parser and integers too long to convert, is a
:class:`~smib_analysis.errors.SmibInputError` naming the file.
"""

from __future__ import annotations

import math
import sys

from .errors import SmibInputError
from .fileio import read_text

__all__ = ["toml_module", "read_toml", "loads", "toml_value"]


def toml_module():
    """The standard-library ``tomllib`` (3.11+) or its back-port ``tomli`` (3.10)."""
    if sys.version_info >= (3, 11):
        import tomllib
        return tomllib
    import tomli  # pragma: no cover - Python 3.10
    return tomli


def loads(text: str) -> dict:
    """Parse TOML text (no validation beyond TOML itself)."""
    return toml_module().loads(text)


def read_toml(path, what: str) -> dict:
    """Parse the TOML file ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    what : str
        How the error message names the file (e.g. ``"scenario file"``).

    Raises
    ------
    SmibInputError
        For an unreadable, special, oversized or non-UTF-8 file, or invalid TOML.
    """
    text = read_text(path, what)
    try:
        return loads(text)
    except toml_module().TOMLDecodeError as exc:
        raise SmibInputError(what, str(path), f"valid TOML ({exc})") from None
    except RecursionError:
        raise SmibInputError(what, str(path), "valid TOML (nested too deeply to parse)") from None
    except ValueError as exc:  # e.g. an integer of more than 4300 digits
        raise SmibInputError(what, str(path), f"valid TOML ({exc})") from None


def toml_value(v) -> str:
    """The TOML text of ``v``: a bool, int, float (``nan``, ``inf`` included), str, list/tuple or dict of these.

    :func:`loads` of ``f"k = {toml_value(v)}"`` gives ``{"k": v}`` back (tuples as lists).
    Raises :class:`TypeError` for any other type.
    """
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")
