"""``smib-analysis sweep``: robustness (drawn plants) or region-of-attraction study.

``--json`` prints, for ``robustness``: ``{"fraction_stable": {controller: {case: f}}, "meta": {...}}``;
for ``region``: ``{"area_fraction": {controller: f}, "meta": {...}}``.
"""

from __future__ import annotations

import json

from . import options as O

__all__ = ["register", "run", "DESCRIPTION", "STUDIES"]

#: --study values
STUDIES = ("robustness", "region")

DESCRIPTION = """\
Robustness or region-of-attraction study of every controller (or those given).

robustness: plants drawn around the nominal one (each of H, D, X'_d, X_d, T'_0, X_L, V_inf
times a factor uniform in [1 - spread, 1 + spread]); the controllers keep the nominal
design; the fraction of draws that stay stable in Cases 1 and 2.
region: the fraction of a (delta_0, omega_0 - omega_s) grid from which each closed loop
converges to its equilibrium.
The nominal plant is the paper's at the chosen T_r reading with the --set changes.  These
studies use the measured model (the study code has no other).

examples:
  smib-analysis sweep --study robustness --n 40 --controller backstepping_like
  smib-analysis sweep --study region --n 11 --tr-reading first --csv region.csv
"""


def register(subparsers) -> None:
    """Add the ``sweep`` sub-command."""
    p = subparsers.add_parser("sweep", help="robustness or region-of-attraction sweep",
                              description=DESCRIPTION, formatter_class=O.PlainFormatter)
    p.add_argument("--study", default="robustness", choices=STUDIES, help="robustness (default) or region")
    p.add_argument("--n", type=int, default=100, help="draws (robustness) or grid points per axis (region); "
                                                      "default 100")
    p.add_argument("--seed", type=int, default=0, help="generator seed (robustness; default 0)")
    p.add_argument("--spread", type=float, default=0.3, help="relative half-width of the draws (robustness; "
                                                             "default 0.3)")
    p.add_argument("--controller", action="append", default=None, metavar="NAME",
                   help=O.controller_help(repeatable=True))
    O.add_readings(p, measurement=False, limits=False)
    O.add_overrides(p, gains=False)
    O.add_quiet(p)
    O.add_outputs(p, csv=True)
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the study and print its summary; returns 0."""
    from ..controllers import available_controllers
    from ..errors import check_choice, check_real
    from ..jsonsafe import clean
    check_choice("study", args.study, STUDIES)
    check_real("n", args.n, lo=0.0)
    for n in args.controller or ():
        check_choice("controller", n, ("open_loop", *available_controllers()))
    O.check_outputs(args.csv, args.json)  # judged before the sweep (smib_analysis.fileio)
    params = O.plant_from(args)
    if args.study == "robustness":
        from ..studies.robustness import robustness_study
        res = robustness_study(args.controller, n=args.n, seed=args.seed, spread=args.spread, nominal=params,
                               quiet=args.quiet)
        summary = {"fraction_stable": res.fraction_stable(), "meta": res.meta}
    else:
        from ..studies.region import region_study
        res = region_study(args.controller, n_delta=args.n, n_omega=args.n, params=params, quiet=args.quiet)
        summary = {"area_fraction": res.area_fraction(), "meta": res.meta}
    summary["meta"] = dict(summary["meta"], T_r=params.T_r, measurement="measured")
    if args.csv is not None:
        O.emit(args.csv, res.to_csv())
    if args.json is not None:
        O.emit(args.json, json.dumps(clean(summary), allow_nan=False))
    if not O.wants_text(args.csv, args.json):
        return 0
    from ..plotting import controller_label
    key = "fraction_stable" if args.study == "robustness" else "area_fraction"
    print(f"{args.study} | T_r = {params.T_r:g} s | measurement measured | {key.replace('_', ' ')}")
    for c, v in summary[key].items():
        text = ", ".join(f"Case {k}: {f:.3f}" for k, f in v.items()) if isinstance(v, dict) else f"{v:.3f}"
        print(f"{controller_label(c):32s} {text}")
    return 0
