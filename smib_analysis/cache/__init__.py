"""A persistent, content-addressed cache of expensive results, shared by every process of one user.

What it is for: the symbolic model (:mod:`smib_analysis.model`) and, through the same
API, generated closed-loop code and verification results.  A value is stored once under
a key made of a *namespace* and the *parts that change the result*, and read back by any
later process.  Nothing here imports SymPy, NumPy or SciPy.

Folder
    ``$SMIB_ANALYSIS_CACHE_DIR`` when set (``~`` expanded, made absolute), else
    ``platformdirs.user_cache_dir("smib-analysis")`` (Linux ``~/.cache/smib-analysis``,
    macOS ``~/Library/Caches/smib-analysis``, Windows ``%LOCALAPPDATA%\\smib-analysis\\Cache``).
    Layout: ``<folder>/.smib-analysis-cache`` (the marker: the package writes and deletes
    only in a folder that has it), ``<folder>/<namespace>/<env>/<sha256 of the key>.bin``,
    ``<env>`` being 16 hex digits of :func:`fingerprint`.
On / off
    On by default.  Off with ``SMIB_ANALYSIS_NO_CACHE=1`` (also ``true``/``yes``/``on``), with
    :func:`set_enabled` ``(False)`` or the CLI flag ``--no-cache``.  A folder that cannot be
    created or written, or that other users may write to (POSIX: owned by someone else or
    world-writable; a pickle is only as trustworthy as its folder), turns the cache off
    for the process with one ``logging`` debug line on ``smib_analysis.cache``, never an error.
Keys
    ``namespace`` (``[a-z0-9][a-z0-9_.-]*``) and ``key_parts``: str, int, float, bool, None,
    bytes, lists/tuples (alike), dicts with str keys, dataclass instances (by fields),
    SymPy objects (by ``srepr``).  Always added: the codec, the versions of the
    distributions named in ``versions``, and :func:`fingerprint`: package version, sha256
    of every file of the package's source tree (once per process, a few ms), SymPy
    version, Python version.  Editing any package file therefore starts fresh entries.
Entries
    A header with the lengths and the sha256 of key + payload, the full key (compared on
    read), the payload (:mod:`smib_analysis.cache.disk`).  Writes go to a temporary file
    in the same folder, moved in place by :func:`os.replace` (atomic): concurrent writers of
    one key leave one complete entry.  A truncated, altered, unreadable or undecodable
    entry, or a directory in its place, is a miss: deleted when possible, then recomputed.
    No fsync: a crash can lose an entry, never make a bad one a hit.
Size
    Small: the symbolic model is 6 entries (9 kB) after one command, 13 (20 kB) after
    ``verify``, per fingerprint.  Entries of other fingerprints (older versions or
    checkouts) stay until :func:`clear` ``(stale_only=True)`` (``smib-analysis cache clear
    --stale``); :func:`info` gives entries and bytes per namespace, current and stale.
Size cap
    At most :data:`smib_analysis.bounds.CACHE_MAX_MB` (1000 MB) or ``$SMIB_ANALYSIS_CACHE_MAX_MB``
    (:func:`max_bytes`; a bad value is a :class:`~smib_analysis.errors.SmibInputError` at the
    first use of the cache).  Enforced after writes: the first write of a process sums the
    sizes of the package-named files (no hashing), later writes add their own bytes to that
    running total, and only when it exceeds the cap does :func:`prune` run (a full, proving
    scan) and reset it.  :func:`prune` evicts, stale entries (other fingerprints) first, then
    the least recently used (modification time, set on a hit, see
    :mod:`smib_analysis.cache.disk`): ``.bin`` entries of any fingerprint and generated modules
    (with their ``__pycache__`` files) of other fingerprints -- only files :func:`scan
    <smib_analysis.cache.disk.scan>` proves the package's; never the marker, an index, a
    temporary file, or a generated module of the running fingerprint (a process may be about to
    import it).  An evicted entry another process is reading stays readable to it (POSIX);
    one opened after is a plain miss.  Generated modules are written by
    :mod:`smib_analysis.codegen`, outside this running total; indexes keep one line per write.

Caching a new result (for developers)::

    from smib_analysis import cache

    @functools.lru_cache(maxsize=None)       # optional: one object per process
    @cache.persistent("closedloop")          # key: qualified name + bound arguments
    def generated_source(controller: str, measurement: str = DEFAULT_MEASUREMENT) -> str: ...

    rows = cache.get_or_compute("verify", {"what": "errata"}, compute, codec="json",
                                versions=("numpy", "scipy"))

Codecs (:data:`CODECS`): ``"pickle"`` (default; SymPy expressions, dataclasses),
``"json"`` (the value is returned as JSON gives it back, hit or miss, cache on or off),
``"text"`` (str, e.g. generated source code), ``"bytes"``.  A value the codec cannot
encode is a programming error and raises (when the cache is on).
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import hashlib
import inspect
import os
from pathlib import Path
from typing import Any, Callable

from .. import bounds
from ..choices import DEFAULT_MEASUREMENT
from . import disk as _disk
from .disk import MARKER, MISS
from .keys import CODECS, NAMESPACE_RE, canonical, check_namespace, env_digest, fingerprint, make_key

__all__ = ["CODECS", "MISS", "MARKER", "ENV_DIR", "ENV_OFF", "CacheInfo", "cache_dir", "enabled", "set_enabled", "turned_off",
           "fingerprint", "key_digest", "usable_folder", "load", "store", "get_or_compute", "persistent", "info", "clear",
           "stats", "ENV_MAX", "max_bytes", "prune"]

#: environment variable naming the cache folder
ENV_DIR = "SMIB_ANALYSIS_CACHE_DIR"
#: environment variable that turns the cache off (``1``, ``true``, ``yes``, ``on``)
ENV_OFF = "SMIB_ANALYSIS_NO_CACHE"
#: environment variable giving the size cap in MB (10^6 bytes; default :data:`smib_analysis.bounds.CACHE_MAX_MB`)
ENV_MAX = "SMIB_ANALYSIS_CACHE_MAX_MB"
_TRUE = {"1", "true", "yes", "on"}
_state = {"enabled": None}  # None: follow ENV_OFF; True/False: set by set_enabled


def cache_dir() -> Path:
    """The cache folder (absolute; not created): ``$SMIB_ANALYSIS_CACHE_DIR`` or the user cache folder."""
    env = os.environ.get(ENV_DIR, "").strip()
    if env:
        return Path(os.path.abspath(os.path.expanduser(env)))
    try:
        from platformdirs import user_cache_dir  # only when needed: platformdirs costs import time
    except ImportError:  # an environment not reinstalled since platformdirs became a dependency
        return Path(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "smib-analysis")
    return Path(user_cache_dir("smib-analysis", appauthor=False))


def set_enabled(flag: bool | None, *, environ: bool = False) -> None:
    """Turn the cache on or off for this process (``None``: follow ``SMIB_ANALYSIS_NO_CACHE`` again).

    Parameters
    ----------
    flag : bool or None
        ``False`` off, ``True`` on (even when ``SMIB_ANALYSIS_NO_CACHE`` is set).
    environ : bool
        Also set (``flag=False``) or remove (otherwise) ``SMIB_ANALYSIS_NO_CACHE`` in
        :data:`os.environ`, so that worker processes started later by spawn or
        forkserver follow too (forked workers inherit the process flag anyway).
    """
    _state["enabled"] = None if flag is None else bool(flag)
    if environ:
        if flag is False:
            os.environ[ENV_OFF] = "1"
        else:
            os.environ.pop(ENV_OFF, None)


@contextlib.contextmanager
def turned_off():
    """The cache off within the block, ``SMIB_ANALYSIS_NO_CACHE`` set for the workers it spawns; afterwards the
    process's previous state and environment again (``--no-cache`` of one CLI call run in a Python process
    leaves the cache of that process as it was)."""
    prev, prev_env = _state["enabled"], os.environ.get(ENV_OFF)
    set_enabled(False, environ=True)
    try:
        yield
    finally:
        _state["enabled"] = prev
        if prev_env is None:
            os.environ.pop(ENV_OFF, None)
        else:
            os.environ[ENV_OFF] = prev_env


def _off_reason() -> str:
    if _state["enabled"] is False:
        return "turned off (set_enabled(False) or --no-cache)"
    if _state["enabled"] is None and os.environ.get(ENV_OFF, "").strip().lower() in _TRUE:
        return f"turned off ({ENV_OFF}={os.environ[ENV_OFF]})"
    if not fingerprint()["source"]:
        return "a file of the package's source cannot be read, so no key can be trusted"
    return ""


def enabled() -> bool:
    """``True`` unless turned off (a folder found unusable also turns it off, see :func:`info`)."""
    return not _off_reason()


def usable_folder() -> Path | None:
    """The cache folder, created and checked (marker written), or ``None`` when the cache is off or unusable.

    For files that must live on disk as themselves (generated modules that Python imports), kept
    in the subfolder of their namespace; they are covered by :func:`info` and :func:`clear`.
    """
    if not enabled():
        return None
    folder = cache_dir()
    return None if _disk.prepare(folder) else folder


def max_bytes(max_mb=None) -> int:
    """The cache's size cap in bytes: ``max_mb`` (MB, 10^6 bytes), else ``$SMIB_ANALYSIS_CACHE_MAX_MB``, else
    :data:`smib_analysis.bounds.CACHE_MAX_MB`.

    Raises
    ------
    SmibInputError
        A value that is not a number of MB in ``[0, MAX_CACHE_MAX_MB]``.
    """
    if max_mb is None:
        raw = os.environ.get(ENV_MAX, "").strip()
        if not raw:
            return int(bounds.CACHE_MAX_MB * 1e6)
        return int(bounds.check_cache_max_mb(ENV_MAX, raw) * 1e6)
    return int(bounds.check_cache_max_mb("max_mb", max_mb) * 1e6)


def key_digest(namespace: str, key_parts, *, codec: str = "pickle", versions=()) -> str:
    """The sha256 (hex) of the full key: the entry is the file ``<digest>.bin``."""
    return hashlib.sha256(make_key(namespace, key_parts, codec, versions)).hexdigest()


def _path(namespace: str, key: bytes) -> Path | None:
    """The entry's file, or None when the cache is off or the folder unusable."""
    if not enabled():
        return None
    folder = cache_dir()
    if _disk.prepare(folder):
        return None
    max_bytes()  # a bad cap is the user's one-line error before any work, not after it
    return _disk.entry_path(folder, namespace, env_digest(), key)


_USAGE: dict[str, int] = {}  # cache folder -> this process's running estimate of its size (bytes)


def _written(path: Path, nbytes: int) -> None:
    """Keep the cache under its cap after ``nbytes`` were written to the entry ``path`` (module notes)."""
    folder = path.parents[2]
    estimate = _USAGE.get(str(folder))
    estimate = _disk.folder_bytes(folder, NAMESPACE_RE) if estimate is None else estimate + nbytes
    if estimate > max_bytes():
        estimate = prune()[2]
    _USAGE[str(folder)] = estimate


def load(namespace: str, key_parts, *, codec: str = "pickle", versions=()):
    """The stored value, or :data:`MISS` (no entry, a bad entry, the cache off)."""
    key = make_key(namespace, key_parts, codec, versions)
    path = _path(namespace, key)
    value = MISS if path is None else _disk.read_entry(path, key, CODECS[codec][1])
    _disk.STATS["misses" if value is MISS else "hits"] += 1
    return value


def store(namespace: str, key_parts, value, *, codec: str = "pickle", versions=()) -> bool:
    """Store ``value``; ``True`` when written (``False``: the cache off or the folder not writable)."""
    key = make_key(namespace, key_parts, codec, versions)
    path = _path(namespace, key)
    payload = None if path is None else CODECS[codec][0](value)
    if path is None or not _disk.write_entry(path, key, payload):
        return False
    _written(path, len(key) + len(payload))
    return True


def get_or_compute(namespace: str, key_parts, compute: Callable[[], Any], *, codec: str = "pickle",
                   versions=()) -> Any:
    """The stored value of the key, or ``compute()`` (then stored).

    Parameters
    ----------
    namespace : str
        Group of entries (``"model"``, ``"closedloop"``, ...); a folder name.
    key_parts : key data
        Everything besides :func:`fingerprint` that changes the result (module notes).
    compute : callable
        ``compute() -> value``; its exceptions propagate and nothing is stored.
    codec : {"pickle", "json", "text", "bytes"}
        How the value is stored (:data:`CODECS`).
    versions : iterable of str
        Distributions whose versions also key the entry, e.g. ``("numpy", "scipy")``.

    Returns
    -------
    object
        Equal to ``compute()`` (``"json"``: as JSON gives it back).
    """
    key = make_key(namespace, key_parts, codec, versions)
    encode, decode = CODECS[codec]
    path = _path(namespace, key)
    value = MISS if path is None else _disk.read_entry(path, key, decode)
    if value is not MISS:
        _disk.STATS["hits"] += 1
        return value
    _disk.STATS["misses"] += 1
    value = compute()
    if path is None and codec != "json":
        return value
    payload = encode(value)
    if path is not None and _disk.write_entry(path, key, payload):
        _written(path, len(key) + len(payload))
    return decode(payload) if codec == "json" else value


def persistent(namespace: str, *, key: Callable[..., Any] | None = None, codec: str = "pickle",
               versions=()) -> Callable:
    """Decorator: cache a function's results on disk through :func:`get_or_compute`.

    The key parts are the function's qualified name and either its bound arguments
    (defaults applied: ``f()`` and ``f("corrected")`` share an entry) or, with ``key``,
    ``key(*args, **kwargs)``.  Arguments that cannot be key parts (see the module notes)
    make the call uncached (one debug line), so that the function judges a bad value
    itself.  The undecorated function is ``wrapper.__wrapped__``.
    """
    def decorate(fn):
        name = f"{fn.__module__}.{fn.__qualname__}"
        signature = inspect.signature(fn)

        @functools.wraps(fn)
        def wrapper(*args, **kwargs):
            if key is None:
                bound = signature.bind(*args, **kwargs)
                bound.apply_defaults()
                parts = {"function": name, "arguments": dict(bound.arguments)}
            else:
                parts = {"function": name, "key": key(*args, **kwargs)}
            try:
                canonical(parts)
            except TypeError as exc:  # e.g. a bad user value: let the function itself judge it, uncached
                _disk.debug_once("key:" + name, f"smib-analysis cache: {name} called uncached: {exc}")
                return fn(*args, **kwargs)
            return get_or_compute(namespace, parts, lambda: fn(*args, **kwargs), codec=codec, versions=versions)
        return wrapper
    return decorate


@dataclasses.dataclass(frozen=True)
class CacheInfo:
    """What :func:`info` reports (sizes in bytes).

    ``namespaces`` maps each namespace to ``{"entries", "bytes", "stale_entries",
    "stale_bytes"}``; stale entries were written under another :func:`fingerprint`.
    ``entries``/``bytes`` are totals, stale included; ``marker``: the folder has the marker.
    ``files_bytes``: what :func:`prune` holds to ``cap_bytes`` (:func:`max_bytes`): every entry, generated
    module and its compiled bytecode the package proves it wrote; ``index_bytes``: the indexes, one line per
    write (not counted against the cap, never evicted: :func:`clear` removes them with the last entry).
    """

    folder: str
    enabled: bool
    reason: str
    marker: bool
    namespaces: dict
    entries: int
    bytes: int
    files_bytes: int
    cap_bytes: int
    index_bytes: int

    def as_dict(self) -> dict:
        """Plain dict (JSON-ready)."""
        return dataclasses.asdict(self)


def info() -> CacheInfo:
    """Folder, on/off (and why off), entries and bytes per namespace, the size cap; writes nothing.

    Raises
    ------
    SmibInputError
        A bad ``$SMIB_ANALYSIS_CACHE_MAX_MB`` (:func:`max_bytes`).
    """
    cap = max_bytes()
    folder = cache_dir()
    reason = _off_reason() or _disk.recorded_reason(folder)
    if not reason and (folder.is_symlink() or os.path.lexists(folder)) and not folder.is_dir():
        reason = f"{folder} is not a folder"
    if not reason and folder.is_dir():
        reason = _disk.check_folder(folder) or ("" if os.access(folder, os.W_OK) else f"{folder} is not writable")
    spaces: dict[str, dict[str, int]] = {}
    every = indexes = 0
    if folder.is_dir() and (folder / MARKER).is_file():
        for idx in folder.glob(f"*/*/{_disk.INDEX}"):
            if NAMESPACE_RE.match(idx.parent.parent.name) and idx.is_file() and not idx.is_symlink():
                indexes += idx.stat().st_size
    for ns, stale, path in _disk.scan(folder, NAMESPACE_RE, env_digest()) if folder.is_dir() else ():
        try:
            size = path.stat().st_size
        except OSError:
            continue
        every += size
        if _disk.ENTRY_RE.match(path.name) or _disk.MODULE_RE.match(path.name):
            row = spaces.setdefault(ns, {"entries": 0, "bytes": 0, "stale_entries": 0, "stale_bytes": 0})
            row["stale_entries" if stale else "entries"] += 1
            row["stale_bytes" if stale else "bytes"] += size
    total = sum(r["entries"] + r["stale_entries"] for r in spaces.values())
    size = sum(r["bytes"] + r["stale_bytes"] for r in spaces.values())
    return CacheInfo(str(folder), not reason, reason, (folder / MARKER).is_file(), spaces, total, size, every, cap,
                     indexes)


def clear(namespace: str | None = None, *, stale_only: bool = False) -> tuple[int, int]:
    """Delete the package's entries (and leftover temporary files), nothing else.

    Only a folder holding the marker is touched, and there only the files the cache's own
    index lists with their present SHA-256 (temporary files: by name), the generated modules
    whose content has the SHA-256 of their name, and their ``__pycache__`` files
    (:func:`smib_analysis.cache.disk.scan`); folders left empty go too.

    Parameters
    ----------
    namespace : str, optional
        Only this namespace (default: all).
    stale_only : bool
        Only entries written under another :func:`fingerprint`.

    Returns
    -------
    (int, int)
        Entries deleted, and their bytes.
    """
    if namespace is not None:
        check_namespace(namespace)
    folder = cache_dir()
    if not folder.is_dir():
        return 0, 0
    count = size = 0
    for _ns, stale, path in list(_disk.scan(folder, NAMESPACE_RE, env_digest(), namespace)):
        if stale_only and not stale:
            continue
        try:
            n = path.stat().st_size
            os.unlink(path)
        except OSError:
            continue
        if _disk.ENTRY_RE.match(path.name) or _disk.MODULE_RE.match(path.name):
            count, size = count + 1, size + n
        _tidy(path)
    return count, size


def _tidy(path: Path) -> None:
    """After ``path`` was deleted: its folder's index when nothing it records is left, then empty folders."""
    env = path.parent.parent if path.parent.name == "__pycache__" else path.parent
    try:
        if os.listdir(env) == [_disk.INDEX]:  # nothing left that the index records: the index goes too
            os.unlink(env / _disk.INDEX)
    except OSError:
        pass
    for empty in (path.parent, path.parent.parent, path.parent.parent.parent):
        try:
            os.rmdir(empty)  # only succeeds when empty
        except OSError:
            pass


def prune(max_mb=None) -> tuple[int, int, int]:
    """Evict the package's entries, stale first then least recently used, until the cache fits its cap.

    What may go and in which order: see the module notes (Size cap).  The total counted is every
    file :func:`smib_analysis.cache.disk.scan` proves the package's.

    Parameters
    ----------
    max_mb : float, optional
        The cap in MB (10^6 bytes); default :func:`max_bytes` (``$SMIB_ANALYSIS_CACHE_MAX_MB`` or
        :data:`smib_analysis.bounds.CACHE_MAX_MB`).

    Returns
    -------
    (int, int, int)
        Entries (and generated modules) evicted, the bytes freed, the bytes left.

    Raises
    ------
    SmibInputError
        A bad ``max_mb`` or ``$SMIB_ANALYSIS_CACHE_MAX_MB``.
    """
    cap = max_bytes(max_mb)
    folder = cache_dir()
    if not folder.is_dir():
        return 0, 0, 0
    total = 0
    units: dict[Path, dict] = {}  # an entry, or a stale module with its __pycache__ files
    for _ns, stale, path in list(_disk.scan(folder, NAMESPACE_RE, env_digest())):
        try:
            st = path.stat()
        except OSError:
            continue
        total += st.st_size
        if _disk.ENTRY_RE.match(path.name) or (stale and _disk.MODULE_RE.match(path.name)):
            unit = path
        elif stale and path.parent.name == "__pycache__":
            unit = path.parent.parent / (path.name[:65] + ".py")
        else:
            continue
        u = units.setdefault(unit, {"stale": stale, "used": 0.0, "paths": []})
        u["paths"].append((path, st.st_size))
        u["used"] = max(u["used"], st.st_mtime)
    count = freed = 0
    for u in sorted(units.values(), key=lambda u: (not u["stale"], u["used"])):
        if total <= cap:
            break
        for i, (path, n) in enumerate(u["paths"]):
            try:
                os.unlink(path)
            except OSError:  # gone already (another process), or refused
                continue
            count += i == 0
            total, freed = total - n, freed + n
            _tidy(path)
    return count, freed, total


def stats() -> dict[str, int]:
    """Counters of this process: ``hits``, ``misses``, ``writes``, ``corrupt``, ``write_errors``."""
    return dict(_disk.STATS)
