"""Reading TOML files (``tomllib`` on Python >= 3.11, ``tomli`` on 3.10) with the package's input errors."""

from __future__ import annotations

import os
import sys

from .errors import SmibInputError

__all__ = ["toml_module", "read_toml", "loads"]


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
        For an unreadable file or invalid TOML.
    """
    toml = toml_module()
    try:
        with open(path, "rb") as fh:
            return toml.load(fh)
    except OSError as exc:
        raise SmibInputError(what, os.fspath(path), f"a readable file ({exc.strerror})") from None
    except toml.TOMLDecodeError as exc:
        raise SmibInputError(what, os.fspath(path), f"valid TOML ({exc})") from None
