"""``smib-analysis cache``: show (``info``, the default), empty (``clear``) or shrink (``prune``) the persistent cache.

``info --json`` prints ``{"folder", "enabled", "reason", "marker", "namespaces": {name: {"entries",
"bytes", "stale_entries", "stale_bytes"}}, "entries", "bytes"}`` (sizes in bytes; stale entries were
written by another version or checkout).  ``clear`` deletes only the entries the package wrote
(``--namespace NS`` one namespace, ``--stale`` only stale entries) and prints what it removed.
``prune [--max-mb N]`` evicts entries the package wrote, stale first then least recently used, until the
cache holds at most N MB (10^6 bytes; default ``$SMIB_ANALYSIS_CACHE_MAX_MB`` or 1000 MB), and prints what it
removed (:func:`smib_analysis.cache.prune`; the cache also does this by itself after writes).
See :mod:`smib_analysis.cache` for the folder, the keys and ``SMIB_ANALYSIS_CACHE_DIR``.
"""

from __future__ import annotations

from . import options as O

__all__ = ["register", "run", "ACTIONS"]


def register(subparsers) -> None:
    """Add the ``cache`` sub-command with its ``info``, ``clear`` and ``prune`` actions."""
    p = subparsers.add_parser("cache", help="show, clear or prune the persistent cache of symbolic derivations",
                              description="Show (info, the default), empty (clear) or shrink to a size cap (prune) "
                                          "the persistent cache of symbolic derivations.")
    actions = p.add_subparsers(dest="action", metavar="ACTION", parser_class=type(p))
    pi = actions.add_parser("info", help="folder, entries and bytes per namespace")
    O.add_outputs(pi)
    pc = actions.add_parser("clear", help="delete the entries the package wrote (nothing else)")
    pc.add_argument("--namespace", default=None, help="only this namespace (e.g. model)")
    pc.add_argument("--stale", action="store_true", help="only entries of other versions or checkouts")
    pp = actions.add_parser("prune", help="evict the least recently used entries until the cache fits a size cap")
    pp.add_argument("--max-mb", default=None, metavar="N",
                    help="the cap in MB (10^6 bytes; default $SMIB_ANALYSIS_CACHE_MAX_MB or 1000)")
    p.set_defaults(func=run, action="info", json=None)  # plain `smib-analysis cache`: info


def _size(n: int) -> str:
    return f"{n} B" if n < 1000 else f"{n / 1000:.1f} kB" if n < 1e6 else f"{n / 1e6:.1f} MB"


def _info_table(d: dict) -> str:
    state = "on" if d["enabled"] else f"off: {d['reason']}"
    lines = [f"cache folder: {d['folder']} ({state})",
             f"{'namespace':<16} {'entries':>8} {'size':>10} {'stale':>6} {'stale size':>11}"]
    for ns, r in sorted(d["namespaces"].items()):
        lines.append(f"{ns:<16} {r['entries']:>8} {_size(r['bytes']):>10} {r['stale_entries']:>6} "
                     f"{_size(r['stale_bytes']):>11}")
    lines.append(f"total: {d['entries']} entries, {_size(d['bytes'])}")
    lines.append(f"size cap: {_size(d['cap_bytes'])} (cache prune); held: {_size(d['files_bytes'])} (the entries, "
                 f"generated modules and their bytecode); indexes {_size(d['index_bytes'])}, not counted")
    return "\n".join(lines)


def _info(args) -> int:
    import json

    from ..cache import info

    O.check_outputs(args.json)
    d = info().as_dict()
    if args.json is not None:
        O.emit(args.json, json.dumps(d, indent=1))
    if O.wants_text(args.json):
        print(_info_table(d))
    return 0


def _clear(args) -> int:
    from ..cache import cache_dir, clear

    n, size = clear(args.namespace, stale_only=args.stale)
    what = " stale" if args.stale else ""
    print(f"removed {n}{what} entries ({_size(size)}) from {cache_dir()}")
    return 0


def _prune(args) -> int:
    from ..cache import cache_dir, max_bytes, prune

    cap = max_bytes(args.max_mb)  # checked (one line, exit 2) before anything is touched
    n, freed, left = prune(args.max_mb)
    print(f"removed {n} entries ({_size(freed)}) from {cache_dir()}; {_size(left)} left (cap {_size(cap)})")
    return 0


#: action name -> handler
ACTIONS = {"info": _info, "clear": _clear, "prune": _prune}


def run(args) -> int:
    """Run ``cache info``, ``cache clear`` or ``cache prune``; returns 0."""
    return ACTIONS[args.action](args)
