"""``smib-analysis sweep``: robustness (drawn plants) or region-of-attraction study.

``--json`` prints, for ``robustness``: ``{"fraction_stable": {controller: {case: f}}, "meta": {...}}``;
for ``region``: ``{"area_fraction": {controller: f}, "meta": {...}}``.
"""

from __future__ import annotations

import json

__all__ = ["register", "run"]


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
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the study and print its summary; returns 0."""
    from ..controllers import available_controllers
    from ..errors import check_choice, check_real
    from ..jsonsafe import clean
    check_choice("study", args.study, ("robustness", "region"))
    check_real("n", args.n, lo=0.0)
    for n in args.controller or ():
        check_choice("controller", n, ("open_loop", *available_controllers()))
    if args.csv:  # judged before the sweep (smib_analysis.fileio)
        from ..fileio import check_output
        check_output(args.csv)
    quiet = args.quiet or args.json
    if args.study == "robustness":
        from ..studies.robustness import robustness_study
        res = robustness_study(args.controller, n=args.n, seed=args.seed, spread=args.spread, quiet=quiet)
        summary = {"fraction_stable": res.fraction_stable(), "meta": res.meta}
    else:
        from ..studies.region import region_study
        res = region_study(args.controller, n_delta=args.n, n_omega=args.n, quiet=quiet)
        summary = {"area_fraction": res.area_fraction(), "meta": res.meta}
    if args.csv:
        res.to_csv(args.csv)
    if args.json:
        print(json.dumps(clean(summary), allow_nan=False))
        return 0
    key = "fraction_stable" if args.study == "robustness" else "area_fraction"
    for c, v in summary[key].items():
        print(f"{c:32s} {v}")
    return 0
