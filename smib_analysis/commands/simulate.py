"""``smib-analysis simulate``: run a paper case (or a TOML scenario) under one controller.

Prints a short summary, or with ``--json`` a JSON object ``{"case", "controller", "label",
"measurement", "tr_reading", "limits", "params", "gains", "integrator": {"method", "rtol", "atol",
"dt_out"}, "status", "message", "metrics": {...}, "finding"}``
(angles in rad, speed deviation in rad/s, voltages and powers in pu, times in s; see
:func:`smib_analysis.metrics.result_metrics`; ``finding`` is ``null`` unless the run stopped
in one of the study's findings, :mod:`smib_analysis.commands.findings`).  ``--csv FILE``
writes the sampled signals, ``--plot FILE.png|svg`` the figure of
:meth:`SimulationResult.plot`; ``-`` is standard output for ``--csv`` and ``--json``.
"""

from __future__ import annotations

import json

from .. import choices as C
from . import options as O

__all__ = ["register", "run", "DESCRIPTION"]

DESCRIPTION = """\
Simulate paper Case 1 or 2 (or a scenario file) under one controller and print a summary.

The controller is designed at the same parameters as the simulated plant: the paper's
Section 4 values at the chosen T_r reading, with the --set changes.  Units: angles in rad,
speed deviation in rad/s, times in s, everything else in pu.  A run that stops in
resonance, lost_synchronism or singular is one of the study's findings; the summary then
says what it means and which single change of --tr-reading, --measurement or --limits
makes the same run complete (measured by re-running it; --no-explain skips that).

examples:
  smib-analysis simulate --case 1
  smib-analysis simulate --case 1 --tr-reading first --json
  smib-analysis simulate --case 2 --controller lqr --set H=3.5 --plot case2.svg
  smib-analysis simulate --controller backstepping_like --gain c1=5 --csv - | head
"""


def register(subparsers) -> None:
    """Add the ``simulate`` sub-command."""
    p = subparsers.add_parser("simulate", help="simulate Case 1/2 or a TOML scenario under a controller",
                              description=DESCRIPTION, formatter_class=O.PlainFormatter)
    src = p.add_mutually_exclusive_group()
    src.add_argument("--case", default=None, choices=O.CASE_NAMES,
                     help="paper case: " + O.described(C.CASES, C.DEFAULT_CASE))
    src.add_argument("--scenario", metavar="FILE.toml", help="a scenario file (format: examples/scenarios/)")
    p.add_argument("--controller", default="backstepping_like", metavar="NAME|SPEC",
                   help=O.controller_help("backstepping_like"))
    O.add_readings(p)
    O.add_overrides(p)
    O.add_integrator(p)
    p.add_argument("--t-end", type=float, default=None, metavar="S", help="horizon in s (default: the scenario's)")
    p.add_argument("--wall-budget", type=float, default=None, metavar="S",
                   help="wall-clock seconds the integration may take (default unlimited)")
    O.add_outputs(p, csv=True, json_help="print the metrics as JSON (or write them to FILE)")
    p.add_argument("--plot", metavar="FILE", default=None,
                   help="write the figure (states, P_E, V_t) to FILE.png or FILE.svg")
    p.add_argument("--no-explain", dest="explain", action="store_false",
                   help="do not re-run the case to say which option changes a finding status")
    p.set_defaults(func=run)


def _simulate(args, scenario, controller):
    from ..simulate import simulate
    loop = O.loop_from(args, controller)
    return simulate(scenario, loop, t_end=args.t_end, wall_budget=args.wall_budget, **O.integrator_kwargs(args))


def _finding(args, scenario, res, controller):
    from .findings import MEANINGS, alternatives, finding
    if not args.explain or res.status not in MEANINGS:
        return None
    from ..engines import integrate
    outcomes = []
    for text, alt in alternatives(args):  # the status is all a finding needs: no samples, no outputs
        kw = {k: v for k, v in O.integrator_kwargs(alt).items() if k != "dt_out"}
        r = integrate(O.loop_from(alt, controller), scenario, t_end=args.t_end, dt_out=None, outputs=False,
                      **kw)
        outcomes.append((text, str(r.status)))
    return finding(str(res.status), outcomes)


def run(args) -> int:
    """Run the simulation and print the summary; returns the exit code (0)."""
    from ..metrics import result_metrics
    from ..scenarios import get_case, load_scenario

    O.check_outputs(args.csv, args.json)  # judged before the run (smib_analysis.fileio)
    if args.plot is not None:
        from ..fileio import check_output
        from ..plotting import figure_format
        figure_format(args.plot)
        check_output(args.plot, "figure file")
    scenario = load_scenario(args.scenario) if args.scenario else get_case("1" if args.case is None else args.case)
    controller = O.controller_name(args.controller)  # resolved once: a spec is imported here, then named
    res = _simulate(args, scenario, controller)
    found = _finding(args, scenario, res, controller)
    if args.plot is not None:
        from ..plotting import save_figure
        save_figure(res.plot(), args.plot)
    if args.csv is not None:
        O.emit(args.csv, res.to_csv())
    m = result_metrics(res)
    o = res.options
    if args.json is not None:
        from ..jsonsafe import clean
        out = {"case": scenario.name, "controller": o["controller"], "label": o["label"],
               "measurement": o["measurement"], "tr_reading": _reading(o),
               "limits": o["limits"], "params": o["params"], "gains": o["gains"],
               "integrator": {k: o.get(k) for k in ("method", "rtol", "atol", "dt_out")},
               "status": res.status, "message": res.message, "metrics": m, "finding": found}
        O.emit(args.json, json.dumps(clean(out), allow_nan=False))
    if not O.wants_text(args.csv, args.json):
        return 0
    from .findings import explain
    print(f"case {scenario.name} | {o['label']} | measurement {o['measurement']} | T_r = {o['params']['T_r']:g} s"
          f"{' | limits' if o['limits'] else ''}")
    print(f"status: {res.status} ({res.message}); synchronism kept: {res.synchronism}")
    print(f"delta: max {m['delta_max']:.4f} rad, min {m['delta_min']:.4f} rad, final {m['delta_final']:.6f} rad; "
          f"settling (2 %) {m['settling_time_delta']:.3f} s")
    print(f"|omega - omega_s| max {m['omega_dev_max']:.4f} rad/s; V_t min {m['vt_min']:.4f} pu")
    print(f"u_f in [{m['uf_min']:.3f}, {m['uf_max']:.3f}] pu; B_L in [{m['bl_min']:.4f}, {m['bl_max']:.4f}] pu")
    for k, v in res.limit_time.items():
        print(f"limit {k} active {v:.3f} s")
    if found is not None:
        print(explain(found))
    for path, what in ((args.plot, "figure"), (args.csv, "signals (CSV)"), (args.json, "metrics (JSON)")):
        if path is not None and path != O.STDOUT:
            print(f"{what} written to {path}")
    return 0


def _reading(options) -> str:
    from ..parameters import TR_READINGS
    tr = options["params"]["T_r"]
    return next((k for k, v in TR_READINGS.items() if v == tr), "custom")
