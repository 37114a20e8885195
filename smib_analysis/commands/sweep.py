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
import sys

__all__ = ["register", "run", "add_executor_options", "executor_from", "task_failed"]


def add_executor_options(p, chunk_what: str) -> None:
    """The executor and streaming options shared by ``sweep`` and ``cct``."""
    from ..executor import DEFAULT_WORKERS, EXECUTORS, SCHEDULER_ENV
    p.add_argument("--executor", default="processes", choices=tuple(EXECUTORS),
                   help="where the tasks run: local processes (default), serial, or dask (the [dask] extra)")
    p.add_argument("--workers", type=int, default=DEFAULT_WORKERS,
                   help=f"local processes, or LocalCluster workers with dask (default {DEFAULT_WORKERS})")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help=f"dask: an existing scheduler (default ${SCHEDULER_ENV}, else a LocalCluster)")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="stream the rows to DIR: one CSV part per task, manifest.json, summary.json")
    p.add_argument("--resume", action="store_true", help="with --out: skip the tasks already on disk")
    p.add_argument("--chunk-size", type=int, default=None, help=f"{chunk_what} per task (a study parameter)")


def executor_from(args):
    """The :class:`~smib_analysis.executor.Executor` of the options (checked before any work)."""
    from ..errors import SmibInputError
    from ..executor import Executor
    if args.resume and not args.out:
        raise SmibInputError("resume", True, "only with --out DIR (the folder of the study to continue)")
    if args.out:
        from ..fileio import StudyFolder
        StudyFolder(args.out, resume=args.resume)  # the path itself is judged when the study opens it
    return Executor(args.executor, workers=args.workers, scheduler=args.scheduler)


def task_failed(exc) -> int:
    """Print a failed task (:class:`~smib_analysis.executor.TaskError`) as one line on stderr; returns 1."""
    print(f"smib-analysis: error: {' '.join(str(exc).split())}", file=sys.stderr, flush=True)
    return 1


def register(subparsers) -> None:
    """Add the ``sweep`` sub-command."""
    p = subparsers.add_parser("sweep", help="robustness or region-of-attraction sweep",
                              description=__doc__.splitlines()[0])
    p.add_argument("--study", default="robustness", help="robustness (default) or region")
    p.add_argument("--n", type=int, default=100, help="draws (robustness) or grid points per axis (region)")
    p.add_argument("--seed", type=int, default=0, help="generator seed (robustness)")
    p.add_argument("--spread", type=float, default=0.3, help="relative half-width of the draws (robustness)")
    p.add_argument("--controller", action="append", default=None, help="controller or open_loop (repeatable)")
    p.add_argument("--csv", metavar="FILE", help="write the per-point table")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print JSON")
    add_executor_options(p, "draws (robustness) or grid points (region)")
    p.set_defaults(func=run)


def _csv_fits(args) -> None:
    """With --out, --csv holds the whole table in memory: refused before the study above the in-memory limit."""
    from .. import bounds
    from ..errors import SmibInputError
    size, limit = (args.n, "MAX_DRAWS") if args.study == "robustness" else (args.n * args.n, "MAX_REGION_POINTS")
    if size > bounds.LIMITS[limit][0]:
        raise SmibInputError("csv", args.csv, f"a table of at most {limit} = {bounds.LIMITS[limit][0]} rows per "
                                              "controller (with --out the parts in DIR are the table)")


def run(args) -> int:
    """Run the study and print its summary; returns 0 (1 when a task failed)."""
    from ..controllers import available_controllers
    from ..errors import check_choice, check_real
    from ..executor import TaskError
    from ..jsonsafe import clean
    check_choice("study", args.study, ("robustness", "region"))
    check_real("n", args.n, lo=0.0)
    for n in args.controller or ():
        check_choice("controller", n, ("open_loop", *available_controllers()))
    if args.csv:  # judged before the sweep (smib_analysis.fileio)
        from ..fileio import check_output
        check_output(args.csv)
        if args.out:
            _csv_fits(args)
    ex = executor_from(args)
    quiet = args.quiet or args.json
    common = dict(executor=ex, out=args.out, resume=args.resume, chunk_size=args.chunk_size, quiet=quiet)
    try:
        if args.study == "robustness":
            from ..studies import robustness as R
            res = R.robustness_study(args.controller, n=args.n, seed=args.seed, spread=args.spread, **common)
            load = R.load_robustness
        else:
            from ..studies import region as G
            res = G.region_study(args.controller, n_delta=args.n, n_omega=args.n, **common)
            load = G.load_region
    except TaskError as exc:
        return task_failed(exc)
    summary = res.summary if args.out else res.summary()
    if args.csv:
        (load(res) if args.out else res).to_csv(args.csv)
    if args.json:
        print(json.dumps(clean(summary), allow_nan=False))
        return 0
    key = "fraction_stable" if args.study == "robustness" else "area_fraction"
    for c, v in summary[key].items():
        print(f"{c:32s} {v}")
    _print_timing(res.timing, res.folder if args.out else None)
    return 0


def _print_timing(t: dict, folder) -> None:
    where = t["executor"] + (f" on {t['scheduler']}" if t.get("scheduler") else f", {t['workers']} workers")
    skipped = f", {t['tasks_skipped']} tasks already on disk" if t.get("tasks_skipped") else ""
    print(f"{t['scenarios']} scenarios in {t['wall_time_s']:.2f} s ({t['scenarios_per_s']:.0f}/s; {t['tasks']} "
          f"tasks on {where}{skipped})")
    if folder:
        print(f"parts, manifest and summary in {folder}")
