"""``smib-analysis cct``: critical clearing time per controller (see :mod:`smib_analysis.studies.cct`).

``--lambda`` and ``--pm`` take one value or several (a CCT map over fault location x P_m).
``--json`` prints, for one configuration, ``{controller: {"cct": seconds, "reclose": bool, "censored":
bool, "reason": str}}``; for several, ``{"cct": {controller: points, censored, min and max CCT (s)},
"meta": {...}}`` plus, held in memory, ``"points"`` (one row per controller and configuration).
The executor and streaming options (``--executor dask``, ``--out DIR``, ``--resume``) are those of ``sweep``.
"""

from __future__ import annotations

import json

from .sweep import add_executor_options, executor_from, task_failed

__all__ = ["register", "run"]


def register(subparsers) -> None:
    """Add the ``cct`` sub-command."""
    p = subparsers.add_parser("cct", help="critical clearing time of each controller (bisection, 1 ms)",
                              description=__doc__.splitlines()[0])
    p.add_argument("--lambda", dest="location", type=float, nargs="+", default=[0.5],
                   help="fault location(s) on the line (0..1)")
    p.add_argument("--pm", type=float, nargs="+", default=[None],
                   help="operating-point P_m (pu), one or several; default the paper's 1.0")
    p.add_argument("--reclose", dest="reclose", action="store_true", default=True, help="reclose 0.5 s after clearing (default)")
    p.add_argument("--no-reclose", dest="reclose", action="store_false", help="leave the faulted line open")
    p.add_argument("--controller", action="append", default=None,
                   help="controller name or open_loop (repeatable; default all)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print JSON")
    add_executor_options(p, "configurations")
    p.set_defaults(func=run)


def run(args) -> int:
    """Compute and print the CCTs; returns 0 (1 when a task failed)."""
    from ..controllers import available_controllers
    from ..errors import check_choice, check_real
    from ..executor import TaskError
    from ..jsonsafe import clean
    from ..studies import cct as C
    names = args.controller
    if names:
        for n in names:
            check_choice("controller", n, ("open_loop", *available_controllers()))
    for lam in args.location:
        check_real("lambda", lam, lo=0.0, hi=1.0, lo_open=False, hi_open=False)
    for pm in args.pm:
        if pm is not None:
            check_real("pm", pm, lo=0.0)
    ex = executor_from(args)
    try:
        res = C.cct_study(names, locations=tuple(args.location), pms=tuple(args.pm), reclose=(args.reclose,),
                          executor=ex, out=args.out, resume=args.resume, chunk_size=args.chunk_size,
                          quiet=args.quiet or args.json)
    except TaskError as exc:
        return task_failed(exc)
    single = len(args.location) * len(args.pm) == 1
    points = (C.load_cct(res) if single else None) if args.out else res
    if args.json:
        if single:
            out = {p.controller: {"cct": p.cct, "reclose": p.reclose, "censored": p.censored, "reason": p.reason}
                   for p in points.points}
        else:
            out = res.summary if args.out else dict(res.summary(), points=res.rows())
        print(json.dumps(clean(out), allow_nan=False))
        return 0
    if points is not None:
        for p in points.points:
            flag = " (>=, stable at the search limit)" if p.censored else ""
            where = "" if single else f" at lambda {p.location:g}, P_m {p.P_m:g} pu"
            print(f"{p.controller:32s} CCT {p.cct:.3f} s{flag}{where}  [{'reclose' if p.reclose else 'no reclose'}; "
                  f"beyond: {p.reason}]")
    else:
        for c, s in res.summary["cct"].items():
            print(f"{c:32s} CCT {s['cct_min_s']:.3f} .. {s['cct_max_s']:.3f} s over {s['points']} configurations "
                  f"({s['censored']} at the search limit)")
        print(f"parts, manifest and summary in {res.folder}")
    return 0
