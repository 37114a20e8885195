"""Numba's on-disk cache of the compiled lane: a damaged entry is removed and the code recompiled.

Numba keeps the machine code of a ``cache=True`` function beside its source file (``__pycache__``)
or in ``$NUMBA_CACHE_DIR`` / its user cache folder, as an index ``<module>.<function>-<line>.pyXY.nbi``
and data ``<module>.<function>-<line>.pyXY.<n>.nbc``.  A truncated or overwritten file makes the
import of the module fail (``pickle.UnpicklingError``, ``EOFError``, ...) in every later run.
:func:`import_healing` imports a module that compiles with numba; when that fails it removes that
module's numba cache files -- only files named like numba's entries *of this module* in the folders
numba would use for its source file -- prints one warning line on stderr, and imports it again,
which recompiles the machine code from the source (the same code: the results are those of a run
with an empty cache).  A second failure is raised as it is (not a cache problem).
"""

from __future__ import annotations

import os
import re
import sys

__all__ = ["import_healing", "cache_folders", "cache_files"]


def _dummy():  # numba's locators read a function's first line number; any function will do
    pass


def cache_folders(py_file: str) -> list[str]:
    """The folders numba's cache locators would use for ``py_file`` (existing ones, first = numba's choice)."""
    try:
        from numba.core import caching
    except ImportError:
        return []
    out = []
    for cls in getattr(caching, "CacheImpl", getattr(caching, "_CacheImpl", None))._locator_classes:
        try:
            loc = cls.from_function(_dummy, py_file)
        except Exception:  # noqa: BLE001 - a locator that does not apply (IPython, zip)
            loc = None
        if loc is not None:
            path = loc.get_cache_path()
            if os.path.isdir(path) and path not in out:
                out.append(path)
    return out


def cache_files(py_file: str) -> list[str]:
    """Numba's cache entries (``.nbi`` / ``.nbc``) of the module ``py_file`` in :func:`cache_folders`."""
    stem = os.path.splitext(os.path.basename(py_file))[0]
    pat = re.compile(re.escape(stem) + r"\.[A-Za-z_][A-Za-z0-9_]*-[0-9]+\.py[0-9]+(\.[0-9]+\.nbc|\.nbi)\Z")
    out = []
    for folder in cache_folders(py_file):
        try:
            names = os.listdir(folder)
        except OSError:
            continue
        out += [os.path.join(folder, n) for n in sorted(names) if pat.match(n)
                and os.path.isfile(os.path.join(folder, n)) and not os.path.islink(os.path.join(folder, n))]
    return out


def _warn(text: str) -> None:
    if sys.stderr is not None:
        try:
            print(f"smib-analysis: warning: {' '.join(text.split())}", file=sys.stderr, flush=True)
        except (OSError, ValueError):
            pass


def import_healing(load, py_file: str, what: str):
    """``load()`` (an import that compiles ``py_file`` with numba); on failure: clear its numba cache, warn, retry.

    Parameters
    ----------
    load : callable
        Imports the module and returns what the caller needs; must undo a half import itself
        (drop the module from ``sys.modules``) so that a second call imports it afresh.
    py_file : str
        The module's source file.
    what : str
        Named in the warning.
    """
    try:
        return load()
    except (KeyboardInterrupt, MemoryError):
        raise
    except Exception as exc:  # noqa: BLE001 - numba raises what its unpickler raises
        files = cache_files(py_file)
        if not files:
            raise
        removed = 0
        for f in files:
            try:
                os.remove(f)
                removed += 1
            except OSError:
                pass
        _warn(f"the numba cache of {what} was unreadable ({type(exc).__name__}: {str(exc)[:120]}); removed its "
              f"{removed} cache files in {os.path.dirname(files[0])} and compiled it again")
    return load()
