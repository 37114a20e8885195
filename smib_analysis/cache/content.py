"""A SHA-256 of the *content* of Python values: what a cached result was computed or drawn from.

:func:`content_digest` feeds every number, string, bytes and array (NumPy: dtype, shape and bytes,
found by duck typing -- nothing is imported here) reached through dicts (in insertion order), lists,
tuples, dataclasses (by fields) and plain objects (by ``__dict__``); a function by its code,
constants, names, defaults and closure.  Each value is tagged with its type, so ``1`` and ``1.0``
differ.  Dict keys and fields named in :data:`VOLATILE` (wall-clock measurements) are left out: two
runs of the same computation have the same digest.  Anything else (an object with ``__slots__``
only, a C extension object, a reference cycle) raises :class:`Unknown`: a caller then does not
cache, rather than guess.
"""

from __future__ import annotations

import dataclasses
import hashlib

__all__ = ["content_digest", "Unknown", "VOLATILE"]

#: dict keys and fields left out of :func:`content_digest`: wall-clock measurements (a run's wall time in s, a
#: study's ``timing``), which differ from run to run and are never an input
VOLATILE = frozenset({"wall_time_s", "timing", "timings"})


class Unknown(TypeError):
    """An argument :func:`content_digest` cannot hash faithfully (then the figure is not cached)."""


def _feed(h, obj, seen) -> None:
    t = type(obj)
    h.update(f"<{t.__module__}.{t.__qualname__}>".encode())
    if obj is None or isinstance(obj, (bool, int, float, complex, str)):
        h.update(repr(obj).encode())
        return
    if isinstance(obj, bytes):
        h.update(len(obj).to_bytes(8, "little") + obj)
        return
    if id(obj) in seen:
        raise Unknown("a reference cycle")
    seen = seen | {id(obj)}
    if hasattr(obj, "dtype") and hasattr(obj, "shape") and hasattr(obj, "tobytes"):  # NumPy array or scalar
        h.update(f"{obj.dtype.str}{tuple(obj.shape)}".encode())
        if obj.dtype.hasobject:  # by its elements: the raw bytes of an object array are addresses
            for v in obj.ravel().tolist():
                _feed(h, v, seen)
        else:
            h.update(obj.tobytes())
        return
    if isinstance(obj, dict):
        h.update(len(obj).to_bytes(8, "little"))
        for k, v in obj.items():  # insertion order: it is the legend's order
            if k in VOLATILE:
                continue
            _feed(h, k, seen)
            _feed(h, v, seen)
        return
    if isinstance(obj, (list, tuple)):
        h.update(len(obj).to_bytes(8, "little"))
        for v in obj:
            _feed(h, v, seen)
        return
    code = getattr(obj, "__code__", None)
    if code is not None:  # a plain function or lambda: its code, constants, names, defaults and closure
        _feed_code(h, code, seen)
        _feed(h, getattr(obj, "__defaults__", None), seen)
        _feed(h, [c.cell_contents for c in (obj.__closure__ or ())], seen)
        return
    if dataclasses.is_dataclass(obj):
        for f in dataclasses.fields(obj):
            if f.name in VOLATILE:
                continue
            _feed(h, f.name, seen)
            _feed(h, getattr(obj, f.name), seen)
        return
    state = getattr(obj, "__dict__", None)
    if isinstance(state, dict) and not callable(obj):
        _feed(h, state, seen)
        return
    raise Unknown(f"an argument of type {t.__qualname__}")


def _feed_code(h, code, seen) -> None:
    h.update(code.co_code)
    _feed(h, code.co_names, seen)
    for c in code.co_consts:
        if hasattr(c, "co_code"):
            _feed_code(h, c, seen)
        else:
            _feed(h, c, seen)


def content_digest(*objs) -> str:
    """SHA-256 (hex digits) of the content of ``objs`` (see the module docstring).

    Raises
    ------
    Unknown
        (a ``TypeError``) for a value it cannot hash faithfully.
    """
    h = hashlib.sha256()
    _feed(h, objs, frozenset())
    return h.hexdigest()
