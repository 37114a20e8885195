"""``smib-analysis cct``: critical clearing time per controller (see :mod:`smib_analysis.studies.cct`).

``--json`` prints ``{controller: {"cct": seconds, "reclose": bool, "censored": bool, "reason": str}}``.
"""

from __future__ import annotations

import json

__all__ = ["register", "run"]


def register(subparsers) -> None:
    """Add the ``cct`` sub-command."""
    p = subparsers.add_parser("cct", help="critical clearing time of each controller (bisection, 1 ms)",
                              description=__doc__.splitlines()[0])
    p.add_argument("--lambda", dest="location", type=float, default=0.5, help="fault location on the line (0..1)")
    p.add_argument("--pm", type=float, default=None, help="operating-point P_m (pu); default the paper's 1.0")
    p.add_argument("--reclose", dest="reclose", action="store_true", default=True, help="reclose 0.5 s after clearing (default)")
    p.add_argument("--no-reclose", dest="reclose", action="store_false", help="leave the faulted line open")
    p.add_argument("--controller", action="append", default=None,
                   help="controller name or open_loop (repeatable; default all)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    """Compute and print the CCTs; returns 0."""
    from ..controllers import available_controllers
    from ..errors import check_choice, check_real
    from ..studies.cct import cct_study
    names = args.controller
    if names:
        for n in names:
            check_choice("controller", n, ("open_loop", *available_controllers()))
    check_real("lambda", args.location, lo=0.0, hi=1.0, lo_open=False, hi_open=False)
    if args.pm is not None:
        check_real("pm", args.pm, lo=0.0)
    res = cct_study(names, locations=(args.location,), pms=(args.pm,), reclose=(args.reclose,),
                    quiet=args.quiet or args.json)
    if args.json:
        out = {p.controller: {"cct": p.cct, "reclose": p.reclose, "censored": p.censored, "reason": p.reason}
               for p in res.points}
        print(json.dumps(out))
        return 0
    for p in res.points:
        flag = " (>=, stable at the search limit)" if p.censored else ""
        print(f"{p.controller:32s} CCT {p.cct:.3f} s{flag}  [{'reclose' if p.reclose else 'no reclose'}; "
              f"beyond: {p.reason}]")
    return 0
