"""``smib-analysis cct``: critical clearing time per controller (see :mod:`smib_analysis.studies.cct`).

``--lambda`` and ``--pm`` take one value or several (a CCT map over fault location x P_m).
``--json`` prints, for one configuration, ``{controller: {"cct": seconds, "reclose": bool, "censored":
bool, "reason": str}}``; for several, ``{"cct": {controller: points, censored, min and max CCT (s)},
"meta": {...}}`` plus, held in memory, ``"points"`` (one row per controller and configuration).
The executor and streaming options (``--executor dask``, ``--out DIR``, ``--resume``) are those of ``sweep``.

``--system two-area``: the CCT of the tie fault (bus 8, cleared by tripping ``Line_4``, not reclosed) for each
two-area controller with a time domain (:data:`smib_analysis.systems.two_area_loop.CONTROLLERS`, or those of
``--controller``), by bisection (:func:`smib_analysis.systems.tie_fault_cct.tie_fault_cct`); ``--json`` prints
``{controller: {"cct", "censored", "reason", "runs"}}``.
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

With --system two-area: a three-phase fault at bus 8 (the receiving end of the 7-8 tie) at 1 s,
cleared by tripping one tie circuit (Line_4), 10 s horizon; stable: every machine's angle from
the centre of inertia stays below pi rad.  --controller takes the two-area controllers
(open-loop, decentralised-16, decentralised-16-ref1; default all); --svc-bus, --case-source and
--tr-reading (the SVC's T_r) apply; the SMIB's options (--lambda, --pm, --no-reclose, --set,
--measurement, --limits, --out) are refused.

examples:
  smib-analysis cct --controller backstepping_like --controller lqr
  smib-analysis cct --tr-reading first --measurement oracle --json
  smib-analysis cct --system two-area --controller open-loop --controller decentralised-16
"""


def register(subparsers) -> None:
    """Add the ``cct`` sub-command."""
    p = subparsers.add_parser("cct", help="critical clearing time of each controller (bisection, 1 ms)",
                              description=DESCRIPTION, formatter_class=O.PlainFormatter)
    p.add_argument("--lambda", dest="location", type=float, nargs="+", default=[0.5],
                   help="fault location(s) on the line, 0..1 (default 0.5); several make a CCT map")
    p.add_argument("--pm", type=float, nargs="+", default=[None],
                   help="operating-point P_m in pu, one or several (default: the paper's 1.0)")
    p.add_argument("--reclose", dest="reclose", action="store_true", default=True,
                   help="reclose 0.5 s after clearing (default)")
    p.add_argument("--no-reclose", dest="reclose", action="store_false", help="leave the faulted line open")
    p.add_argument("--controller", action="append", default=None, metavar="NAME|SPEC",
                   help=O.controller_help(repeatable=True))
    O.add_readings(p, limits_help=O.STUDY_LIMITS_HELP.format(study="CCT"))
    O.add_overrides(p, gains=False)
    O.add_quiet(p)
    O.add_outputs(p, csv=True)
    O.add_executor(p, "configurations")
    O.add_system(p)
    p.set_defaults(func=run)


def _two_area(args) -> int:
    """The two-area tie-fault CCT of each controller (see the module docstring)."""
    from ..jsonsafe import clean
    from ..systems.tie_fault_cct import tie_fault_cct
    smib_only = (("--lambda", args.location != [0.5], args.location), ("--pm", args.pm != [None], args.pm),
                 ("--no-reclose", not args.reclose, False), ("--set", bool(args.sets), args.sets),
                 ("--measurement", args.measurement is not None, args.measurement),
                 ("--limits", args.limits is not None, args.limits), ("--out", args.out is not None, args.out))
    loops = O.two_area_loops(args, "cct", smib_only)
    O.check_outputs(args.csv, args.json)
    res = [tie_fault_cct(loop) for loop in loops]
    if args.csv is not None:
        from ..export import render_rows
        O.emit(args.csv, render_rows([r.rows()[0] for r in res], res[0].csv_columns()))
    if args.json is not None:
        O.emit(args.json, json.dumps(clean({r.controller: {"cct": r.cct, "censored": r.censored, "reason": r.reason,
                                                           "runs": r.runs} for r in res}), allow_nan=False))
    if not O.wants_text(args.csv, args.json):
        return 0
    r0 = res[0]
    print(f"two-area tie fault at bus {r0.bus} from {r0.t_fault:g} s, cleared by tripping {r0.circuit}, "
          f"t_end = {r0.t_end:g} s")
    for r in res:
        if r.cct != r.cct:  # NaN: not judged
            what = "CCT not judged"
        elif r.cct == 0.0 and not r.censored:
            what = "unstable at every clearing time tried"
        else:
            what = f"CCT {'>= ' if r.censored else ''}{r.cct:.3f} s"
        print(f"{r.controller:24s} {what}  [{r.runs} runs; beyond: {r.reason}]")
    return 0


def run(args) -> int:
    """Compute and print the CCTs; returns 0 (1 when a task failed)."""
    from ..closedloop import DEFAULT_MEASUREMENT
    from ..errors import check_real
    from ..executor import TaskError
    from ..jsonsafe import clean
    from ..studies import cct as C
    from ..systems import DEFAULT_SYSTEM
    if args.system != DEFAULT_SYSTEM:
        return _two_area(args)
    O.refuse_two_area_options(args)
    names = O.controller_names(args.controller)
    O.refuse_limits(args, "CCT")
    for lam in args.location:
        check_real("lambda", lam, lo=0.0, hi=1.0, lo_open=False, hi_open=False)
    for pm in args.pm:
        if pm is not None:
            check_real("pm", pm, lo=0.0)
    O.check_outputs(args.csv, args.json)
    params = O.plant_from(args)
    ex = O.executor_from(args)
    try:
        res = C.cct_study(names, locations=tuple(args.location), pms=tuple(args.pm), reclose=(args.reclose,),
                          params=params, measurement=args.measurement or DEFAULT_MEASUREMENT, executor=ex,
                          out=args.out, resume=args.resume, chunk_size=args.chunk_size, quiet=args.quiet)
    except TaskError as exc:
        return O.task_failed(exc)
    single = len(args.location) * len(args.pm) == 1
    points = (C.load_cct(res) if single else None) if args.out else res
    if args.csv is not None:
        O.emit(args.csv, (C.load_cct(res) if args.out else res).to_csv())
    if args.json is not None:
        if single:
            out = {p.controller: {"cct": p.cct, "reclose": p.reclose, "censored": p.censored, "reason": p.reason}
                   for p in points.points}
        else:
            out = res.summary if args.out else dict(res.summary(), points=res.rows())
        O.emit(args.json, json.dumps(clean(out), allow_nan=False))
    if not O.wants_text(args.csv, args.json):
        return 0
    from ..plotting import controller_label
    print(f"T_r = {params.T_r:g} s | measurement {args.measurement or DEFAULT_MEASUREMENT}")
    if points is not None:
        for p in points.points:
            flag = " (>=, stable at the search limit)" if p.censored else ""
            where = f" at lambda {p.location:g}, P_m {p.P_m:g} pu"
            if p.cct == 0.0 and not p.censored:
                what = f"unstable at every clearing time tried (≥ {C.T_MIN * 1e3:g} ms)"
                tail = f"at {C.T_MIN * 1e3:g} ms: {p.reason}"
            else:
                what, tail = f"CCT {p.cct:.3f} s{flag}", f"beyond: {p.reason}"
            print(f"{controller_label(p.controller):32s} {what}{where}  "
                  f"[{'reclose' if p.reclose else 'no reclose'}; {tail}]")
    else:
        for c, s in res.summary["cct"].items():
            lo = ("unstable at every clearing time tried (≥ " f"{C.T_MIN * 1e3:g} ms)") if s['cct_min_s'] == 0.0 \
                else f"{s['cct_min_s']:.3f} s"
            print(f"{controller_label(c):32s} CCT {lo} .. {s['cct_max_s']:.3f} s over {s['points']} "
                  f"configurations ({s['censored']} at the search limit)")
        print(f"parts, manifest and summary in {res.folder}")
    return 0
