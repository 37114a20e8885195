"""``smib-analysis sweep``: robustness (drawn plants) or region-of-attraction study.

``--json`` prints, for ``robustness``: ``{"fraction_stable": {controller: {case: f}}, "status_counts": ...,
"meta": {...}}``; for ``region``: ``{"area_fraction": {controller: f}, "status_counts": ..., "meta": {...}}``
-- the same on every executor (the timing is printed without ``--json`` only).

``--executor dask`` runs the tasks on Dask: on ``--scheduler ADDRESS`` (or ``$DASK_SCHEDULER_ADDRESS``),
else on a LocalCluster of ``--workers`` processes started and shut down by the command.  ``--out DIR``
streams one CSV part per task into DIR (a new or empty folder; ``--resume`` continues a study there).
"""

from __future__ import annotations

import json

from .. import choices as C
from . import options as O

__all__ = ["register", "run", "DESCRIPTION", "STUDIES"]

#: --study values (the SMIB's)
STUDIES = ("robustness", "region")
#: --study values with --system two-area: the tie fault's clearing time
TWO_AREA_STUDIES = ("clearing",)

DESCRIPTION = """\
Robustness or region-of-attraction study of every controller (or those given).

robustness: plants drawn around the nominal one (each of H, D, X'_d, X_d, T'_0, X_L, V_inf
times a factor uniform in [1 - spread, 1 + spread]); the controllers keep the nominal
design; the fraction of draws that stay stable in Cases 1 and 2.
region: the fraction of a (delta_0, omega_0 - omega_s) grid from which each closed loop
converges to its equilibrium.
The nominal plant is the paper's at the chosen T_r reading with the --set changes.  The
robustness study's controllers see the chosen measurement model; the region study uses the
default one (its tasks have no other); neither runs actuator limits.

--system two-area --study clearing: the tie fault of 'cct --system two-area' (bus 8 at 1 s,
Line_4 tripped to clear it, 10 s) at --n clearing times from 0.05 s to 1 s after the fault;
per controller (open-loop, decentralised-16, decentralised-16-ref1; default all) and clearing
time the run's status and the largest machine angle from the centre of inertia (rad).
robustness and region have no two-area form (one line, exit 2).

examples:
  smib-analysis sweep --study robustness --n 40 --controller backstepping_like
  smib-analysis sweep --study region --n 11 --tr-reading first --csv region.csv
  smib-analysis sweep --system two-area --study clearing --n 10
"""


def register(subparsers) -> None:
    """Add the ``sweep`` sub-command."""
    p = subparsers.add_parser("sweep", help="robustness or region-of-attraction sweep",
                              description=DESCRIPTION, formatter_class=O.PlainFormatter)
    p.add_argument("--study", default="robustness", choices=STUDIES + TWO_AREA_STUDIES,
                   help="robustness (default) or region; clearing with --system two-area")
    p.add_argument("--n", type=int, default=100, help="draws (robustness) or grid points per axis (region); "
                                                      "default 100")
    p.add_argument("--seed", type=int, default=0, help="generator seed (robustness; default 0)")
    p.add_argument("--spread", type=float, default=0.3, help="relative half-width of the draws (robustness; "
                                                             "default 0.3)")
    p.add_argument("--controller", action="append", default=None, metavar="NAME|SPEC",
                   help=O.controller_help(repeatable=True))
    O.add_readings(p, measurement_help="what the controller measures (robustness; region: only the default): "
                   + O.described(C.MEASUREMENTS, C.DEFAULT_MEASUREMENT),
                   limits_help=O.STUDY_LIMITS_HELP.format(study="robustness or region"))
    O.add_overrides(p, gains=False)
    O.add_quiet(p)
    O.add_outputs(p, csv=True)
    O.add_executor(p, "draws (robustness) or grid points (region)")
    O.add_system(p)
    p.set_defaults(func=run)


#: the clearing times of the two-area sweep: from, to (s after the fault); most points allowed
_CLEARING_RANGE = (0.05, 1.0)
_MAX_CLEARING_POINTS = 200


def _two_area(args) -> int:
    """The two-area clearing-time sweep (see the module docstring)."""
    import numpy as np

    from ..errors import SmibInputError
    from ..jsonsafe import clean
    from ..systems.tie_fault_cct import clearing_sweep
    if args.study not in TWO_AREA_STUDIES:
        raise SmibInputError("--study", args.study, f"with --system {args.system} one of "
                             + ", ".join(TWO_AREA_STUDIES) + " (robustness and region are the SMIB's studies)")
    if isinstance(args.n, bool) or not 2 <= args.n <= _MAX_CLEARING_POINTS:
        raise SmibInputError("n", args.n, f"an integer from 2 to {_MAX_CLEARING_POINTS} (clearing times)")
    smib_only = (("--seed", args.seed != 0, args.seed), ("--spread", args.spread != 0.3, args.spread),
                 ("--set", bool(args.sets), args.sets), ("--measurement", args.measurement is not None,
                                                         args.measurement),
                 ("--limits", args.limits is not None, args.limits), ("--out", args.out is not None, args.out))
    loops = O.two_area_loops(args, "sweep", smib_only)
    O.check_outputs(args.csv, args.json)
    res = clearing_sweep(loops, np.linspace(*_CLEARING_RANGE, args.n))
    summary = {"last_stable": res.summary(), "meta": {"system": args.system, "study": args.study, "n": args.n,
                                                      "t_clear_s": list(_CLEARING_RANGE)}}
    if args.csv is not None:
        O.emit(args.csv, res.to_csv())
    if args.json is not None:
        O.emit(args.json, json.dumps(clean(summary), allow_nan=False))
    if not O.wants_text(args.csv, args.json):
        return 0
    print(f"clearing | two-area tie fault | {args.n} clearing times {_CLEARING_RANGE[0]:g}-{_CLEARING_RANGE[1]:g} s")
    for c, v in summary["last_stable"].items():
        last = "none" if v["last_stable_s"] is None else f"{v['last_stable_s']:.3f} s"
        print(f"{c:24s} stable {v['stable']}/{v['runs']}; longest stable clearing time {last}")
    return 0


def _csv_fits(args) -> None:
    """With --out, --csv holds the whole table in memory: refused before the study above the in-memory limit."""
    from .. import bounds
    from ..errors import SmibInputError
    size, limit = (args.n, "MAX_DRAWS") if args.study == "robustness" else (args.n * args.n, "MAX_REGION_POINTS")
    if size > bounds.LIMITS[limit][0]:
        raise SmibInputError("--csv", args.csv, f"a table of at most {limit} = {bounds.LIMITS[limit][0]} rows per "
                                              "controller (with --out the parts in DIR are the table)")


def run(args) -> int:
    """Run the study and print its summary; returns 0 (1 when a task failed)."""
    from ..errors import check_choice, check_real
    from ..executor import TaskError
    from ..jsonsafe import clean
    from ..systems import DEFAULT_SYSTEM
    if args.system != DEFAULT_SYSTEM:
        return _two_area(args)
    O.refuse_two_area_options(args)
    check_choice("study", args.study, STUDIES)
    check_real("n", args.n, lo=0.0)
    names = O.controller_names(args.controller)
    O.refuse_limits(args, args.study)
    measurement = args.measurement or C.DEFAULT_MEASUREMENT
    if args.study == "region" and measurement != C.DEFAULT_MEASUREMENT:
        from ..errors import SmibInputError
        raise SmibInputError("--measurement", measurement, f"{C.DEFAULT_MEASUREMENT!r}: the region study integrates "
                                                         "its closed loops with the default measurement model only")
    O.check_outputs(args.csv, args.json)  # judged before the sweep (smib_analysis.fileio)
    if args.csv is not None and args.out:
        _csv_fits(args)
    params = O.plant_from(args)
    ex = O.executor_from(args)
    common = dict(executor=ex, out=args.out, resume=args.resume, chunk_size=args.chunk_size, quiet=args.quiet)
    try:
        if args.study == "robustness":
            from ..studies import robustness as R
            res = R.robustness_study(names, n=args.n, seed=args.seed, spread=args.spread, nominal=params,
                                     measurement=measurement, **common)
            load = R.load_robustness
        else:
            from ..studies import region as G
            res = G.region_study(names, n_delta=args.n, n_omega=args.n, params=params, **common)
            load = G.load_region
    except TaskError as exc:
        return O.task_failed(exc)
    summary = dict(res.summary if args.out else res.summary())
    summary["meta"] = dict(summary["meta"], T_r=params.T_r, measurement=measurement)
    if args.csv is not None:
        O.emit(args.csv, (load(res) if args.out else res).to_csv())
    if args.json is not None:
        O.emit(args.json, json.dumps(clean(summary), allow_nan=False))
    if not O.wants_text(args.csv, args.json):
        return 0
    from ..plotting import controller_label
    key = "fraction_stable" if args.study == "robustness" else "area_fraction"
    print(f"{args.study} | T_r = {params.T_r:g} s | measurement {measurement} | {key.replace('_', ' ')}")
    for c, v in summary[key].items():
        text = ", ".join(f"Case {k}: {f:.3f}" for k, f in v.items()) if isinstance(v, dict) else f"{v:.3f}"
        print(f"{controller_label(c):32s} {text}")
    O.print_timing(res.timing, res.folder if args.out else None)
    return 0
