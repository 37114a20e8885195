"""Keys of the persistent cache: codecs, the environment fingerprint, canonical key parts.

A key is the JSON text (sorted keys, no spaces) of ``{"namespace", "codec", "env",
"parts", "versions"}``; its sha256 names the entry file.  See :mod:`smib_analysis.cache`.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import os
import pickle
import re
import sys
from pathlib import Path
from typing import Any, Callable

from ..errors import SmibInputError

__all__ = ["CODECS", "NAMESPACE_RE", "check_namespace", "fingerprint", "env_digest", "dist_version",
           "source_digest", "canonical", "make_key"]

#: what a namespace may be called (it is a folder name)
NAMESPACE_RE = re.compile(r"[a-z0-9][a-z0-9_.-]*\Z")


def _json_encode(value) -> bytes:
    return json.dumps(value, sort_keys=True, allow_nan=True).encode("utf-8")


def _text_encode(value: str) -> bytes:
    if not isinstance(value, str):
        raise TypeError(f"codec 'text' stores str, got {type(value).__name__}")
    return value.encode("utf-8")


def _bytes_encode(value) -> bytes:
    if not isinstance(value, (bytes, bytearray)):
        raise TypeError(f"codec 'bytes' stores bytes, got {type(value).__name__}")
    return bytes(value)


#: codec name -> (encode(value) -> bytes, decode(bytes) -> value)
CODECS: dict[str, tuple[Callable[[Any], bytes], Callable[[bytes], Any]]] = {
    "pickle": (functools.partial(pickle.dumps, protocol=pickle.HIGHEST_PROTOCOL), pickle.loads),
    "json": (_json_encode, lambda b: json.loads(b.decode("utf-8"))),
    "text": (_text_encode, lambda b: b.decode("utf-8")),
    "bytes": (_bytes_encode, bytes),
}


def check_namespace(namespace: str) -> None:
    """Raise :class:`~smib_analysis.errors.SmibInputError` unless ``namespace`` matches :data:`NAMESPACE_RE`."""
    if not isinstance(namespace, str) or not NAMESPACE_RE.match(namespace):
        raise SmibInputError("namespace", namespace, "a name of [a-z0-9_.-], starting with a letter or digit")


def source_digest(root: Path) -> str:
    """sha256 (hex) of the files under ``root``, sorted by relative path (path and content; bytecode left out)."""
    files = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [d for d in dirnames if d != "__pycache__"]
        files += [Path(dirpath, n) for n in filenames if not n.endswith((".pyc", ".pyo"))]
    h = hashlib.sha256()
    for rel, path in sorted((p.relative_to(root).as_posix(), p) for p in files):
        h.update(rel.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def dist_version(name: str) -> str:
    """Version of a distribution: the imported module's ``__version__``, else its installed metadata."""
    mod = sys.modules.get(name)
    if mod is not None and isinstance(getattr(mod, "__version__", None), str):
        return mod.__version__
    from importlib import metadata  # only for distributions not imported yet (costs import time)

    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "not installed"


@functools.lru_cache(maxsize=1)
def fingerprint() -> dict[str, str]:
    """What every key includes (computed once per process).

    Returns
    -------
    dict
        ``"package"`` (version), ``"source"`` (sha256 of the package's source tree; ``""``
        when a file cannot be read, which keeps the cache off),
        ``"sympy"`` (version), ``"python"`` (implementation tag and version).
    """
    from .. import __version__

    try:
        source = source_digest(Path(__file__).parents[1])
    except OSError:  # a source file that cannot be read: no key can be trusted, the cache stays off
        source = ""
    return {"package": __version__, "source": source,
            "sympy": dist_version("sympy"),
            "python": f"{sys.implementation.cache_tag} {'.'.join(map(str, sys.version_info[:3]))}"}


def env_digest() -> str:
    """16 hex digits of :func:`fingerprint`: the folder of the current entries in each namespace."""
    return hashlib.sha256(json.dumps(fingerprint(), sort_keys=True).encode()).hexdigest()[:16]


def canonical(part):
    """``part`` as plain JSON data (tuples as lists, SymPy by ``srepr``, dataclasses by fields), or TypeError."""
    if part is None or isinstance(part, (str, bool, int, float)):
        return part
    if isinstance(part, (list, tuple)):
        return [canonical(p) for p in part]
    if isinstance(part, dict):
        if not all(isinstance(k, str) for k in part):
            raise TypeError("cache key dicts need str keys")
        return {k: canonical(v) for k, v in part.items()}
    if isinstance(part, (bytes, bytearray)):
        return {"__bytes__": bytes(part).hex()}
    if dataclasses.is_dataclass(part) and not isinstance(part, type):
        name = f"{type(part).__module__}.{type(part).__qualname__}"
        return {"__dataclass__": name, "fields": canonical(dataclasses.asdict(part))}
    if type(part).__module__.startswith("sympy.") and "sympy" in sys.modules:  # a SymPy object: sympy is loaded
        return {"__sympy__": sys.modules["sympy"].srepr(part)}
    raise TypeError(f"cannot use a {type(part).__name__} in a cache key; pass str/number/tuple/dict parts")


def make_key(namespace: str, key_parts, codec: str, versions=()) -> bytes:
    """The full key (ASCII JSON bytes) of an entry; bad namespace or codec raise SmibInputError."""
    check_namespace(namespace)
    if codec not in CODECS:
        raise SmibInputError("codec", codec, f"one of {sorted(CODECS)}")
    doc = {"namespace": namespace, "codec": codec, "env": fingerprint(), "parts": canonical(key_parts),
           "versions": {n: dist_version(n) for n in sorted(versions)}}
    return json.dumps(doc, sort_keys=True, separators=(",", ":")).encode("ascii")
