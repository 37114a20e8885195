"""Atomic writes of the package's output files.

(The simulation result type lives in :mod:`smib_analysis.engines.result`.)
"""

from __future__ import annotations

import os
import tempfile

from .errors import SmibInputError

__all__ = ["atomic_write"]


def atomic_write(path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder and :func:`os.replace`."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path) or not os.path.isdir(folder):
        raise SmibInputError("output file", path, "a file path in an existing folder (not a folder)")
    try:
        fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=folder)
    except OSError as exc:
        raise SmibInputError("output file", path, f"a writable location ({exc.strerror})") from None
    try:
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
