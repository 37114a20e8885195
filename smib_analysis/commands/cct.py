"""``smib-analysis cct``: critical clearing time per controller (see :mod:`smib_analysis.studies.cct`).

``--json`` prints ``{controller: {"cct": seconds, "reclose": bool, "censored": bool, "reason": str}}``.
"""

from __future__ import annotations

import json

from . import options as O

__all__ = ["register", "run", "DESCRIPTION"]

DESCRIPTION = """\
Critical clearing time (s) of each controller, by bisection on the clearing time (1 ms).

A bolted fault at the fraction lambda of one line at 0.5 s, the line opened after the
clearing time and (by default) reclosed 0.5 s later.  Stable: synchronism kept, no
singular or resonance stop, and the state enters a small band about the post-fault
equilibrium.  Plant and controller design: the paper's parameters at the chosen T_r
reading with the --set changes; the controller sees the chosen measurement model.

examples:
  smib-analysis cct --controller backstepping_like --controller lqr
  smib-analysis cct --tr-reading first --measurement oracle --json
"""


def register(subparsers) -> None:
    """Add the ``cct`` sub-command."""
    p = subparsers.add_parser("cct", help="critical clearing time of each controller (bisection, 1 ms)",
                              description=DESCRIPTION, formatter_class=O.PlainFormatter)
    p.add_argument("--lambda", dest="location", type=float, default=0.5,
                   help="fault location on the line, 0..1 (default 0.5)")
    p.add_argument("--pm", type=float, default=None, help="operating-point P_m in pu (default: the paper's 1.0)")
    p.add_argument("--reclose", dest="reclose", action="store_true", default=True,
                   help="reclose 0.5 s after clearing (default)")
    p.add_argument("--no-reclose", dest="reclose", action="store_false", help="leave the faulted line open")
    p.add_argument("--controller", action="append", default=None, metavar="NAME",
                   help=O.controller_help(repeatable=True))
    O.add_readings(p, limits=False)
    O.add_overrides(p, gains=False)
    O.add_quiet(p)
    O.add_outputs(p, csv=True)
    p.set_defaults(func=run)


def run(args) -> int:
    """Compute and print the CCTs; returns 0."""
    from ..closedloop import DEFAULT_MEASUREMENT
    from ..controllers import available_controllers
    from ..errors import check_choice, check_real
    from ..studies.cct import cct_study
    names = args.controller
    for n in names or ():
        check_choice("controller", n, ("open_loop", *available_controllers()))
    check_real("lambda", args.location, lo=0.0, hi=1.0, lo_open=False, hi_open=False)
    if args.pm is not None:
        check_real("pm", args.pm, lo=0.0)
    O.check_outputs(args.csv, args.json)
    params = O.plant_from(args)
    res = cct_study(names, locations=(args.location,), pms=(args.pm,), reclose=(args.reclose,), params=params,
                    measurement=args.measurement or DEFAULT_MEASUREMENT, quiet=args.quiet)
    if args.csv is not None:
        O.emit(args.csv, res.to_csv())
    if args.json is not None:
        out = {p.controller: {"cct": p.cct, "reclose": p.reclose, "censored": p.censored, "reason": p.reason}
               for p in res.points}
        O.emit(args.json, json.dumps(out))
    if not O.wants_text(args.csv, args.json):
        return 0
    from ..plotting import controller_label
    print(f"T_r = {params.T_r:g} s | measurement {res.meta['measurement']} | lambda {args.location:g}")
    for p in res.points:
        flag = " (>=, stable at the search limit)" if p.censored else ""
        print(f"{controller_label(p.controller):32s} CCT {p.cct:.3f} s{flag}  "
              f"[{'reclose' if p.reclose else 'no reclose'}; beyond: {p.reason}]")
    return 0
