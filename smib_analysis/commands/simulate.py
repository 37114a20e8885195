"""``smib-analysis simulate``: run a paper case (or a TOML scenario) under one controller, or several.

Prints a short summary, or with ``--json`` a JSON object ``{"case", "controller", "label",
"measurement", "tr_reading", "limits", "params", "gains", "integrator": {"method", "rtol", "atol",
"dt_out"}, "status", "message", "metrics": {...}, "finding"}``
(angles in rad, speed deviation in rad/s, voltages and powers in pu, times in s; see
:func:`smib_analysis.metrics.result_metrics`; ``finding`` is ``null`` unless the run stopped
in one of the study's findings, :mod:`smib_analysis.commands.findings`).  ``--csv FILE``
writes the sampled signals, ``--plot FILE.png|svg`` the figure of
:meth:`SimulationResult.plot`; ``-`` is standard output for ``--csv`` and ``--json``.

``--controller`` is repeatable (at most :data:`~smib_analysis.bounds.MAX_SIMULATE_CONTROLLERS`, each once;
registry names and user controllers mixed): each controller runs on the same scenario, plant, readings and
integrator.  One controller gives the outputs above, byte for byte; with several, the summary has one block
per controller, ``--plot`` overlays them in one figure (a legend entry per controller), ``--csv`` is one
table with a ``controller`` column first (each controller's rows as its own run writes them) and ``--json``
a list of the objects above, in the order given.  ``--gain`` needs a single controller.

``--system two-area`` runs a two-area loop (the open loop, or ``--controller decentralised-16`` /
``decentralised-16-ref1``, or a user law declared with ``system = "two-area"``, ``--controller FILE.py:Class``:
:class:`~smib_analysis.systems.two_area_loop.TwoAreaLoop` of its
:class:`~smib_analysis.spec.LoopSpec`; ``--method DOPRI5`` the compiled lane) through
``--event`` (``line-trip``: the case's trip of ``Line_8`` at 2 s, the default; ``tie-fault``: a
three-phase fault at bus 8 from 1 s to 1.1 s cleared by tripping ``Line_4``; ``--fault-bus``, ``--line``
choose others); ``--json`` prints
``{"system", "controller", "provenance", "gains" (a user law's, per machine), "scenario", "status", "message", "nfev", "integrator", "svc", "metrics": {"delta_coi_max",
"omega_dev_max", "omega_dev_final", "delta_final" (per machine), "v_min" (per bus)}}``; ``--plot`` draws
every machine's delta - delta_COI, omega - omega_s, E'_q, the SVC's B_L and the bus voltages.
"""

from __future__ import annotations

import json
import math

from .. import choices as C
from ..bounds import MAX_SIMULATE_CONTROLLERS
from . import options as O

__all__ = ["register", "run", "DESCRIPTION"]

DESCRIPTION = f"""\
Simulate paper Case 1 or 2 (or a scenario file) under one controller and print a summary.
--controller is repeatable (at most {MAX_SIMULATE_CONTROLLERS}): every controller runs on the same case and
readings, --plot overlays them (a legend per controller), --csv and --json hold every run with
its controller.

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
  smib-analysis simulate --case 2 --controller backstepping_like --controller lqr --plot both.svg --csv both.csv
  smib-analysis simulate --system two-area --event tie-fault --plot two_area.png
  smib-analysis simulate --system two-area --event tie-fault --controller decentralised-16 --method DOPRI5
  smib-analysis simulate --system two-area --controller examples/controllers/two_area_avr.py:TwoAreaAvr

With --system two-area the open loop is simulated (constant field voltages, mechanical powers and
SVC input), or with --controller decentralised-16 (or decentralised-16-ref1) the decentralised
law (16) on every machine, or a law of your own declared with system = "two-area" (--controller
FILE.py:Class; examples/controllers/two_area_avr.py; --gain K_A=30 sets its gain on every machine,
--gain K_A_2=30 on machine 2); --svc-bus none is the network without an SVC (a law
with an SVC input is refused there); --method DOPRI5 is the compiled lane.  --case, --scenario, --set,
--gain (but for a user law), --measurement, --limits, --csv, --wall-budget and the SMIB's controllers are refused
(--controller open_loop is that open loop).
"""

#: the controller simulated when --controller is not given
DEFAULT_CONTROLLER = "backstepping_like"

#: --event values of the two-area system
_EVENTS = ("line-trip", "tie-fault")


def register(subparsers) -> None:
    """Add the ``simulate`` sub-command."""
    p = subparsers.add_parser("simulate", help="simulate Case 1/2 or a TOML scenario under a controller (or several)",
                              description=DESCRIPTION, formatter_class=O.PlainFormatter)
    src = p.add_mutually_exclusive_group()
    src.add_argument("--case", default=None, choices=O.CASE_NAMES,
                     help="paper case: " + O.described(C.CASES, C.DEFAULT_CASE))
    src.add_argument("--scenario", metavar="FILE.toml", help="a scenario file (format: examples/scenarios/)")
    p.add_argument("--controller", action="append", default=None, metavar="NAME|SPEC",
                   help=O.controller_help(DEFAULT_CONTROLLER) + f"; repeatable (at most {MAX_SIMULATE_CONTROLLERS}, "
                        "each once): every controller on the same case, overlaid in --plot, a controller column in "
                        "--csv, a list in --json")
    O.add_readings(p)
    O.add_overrides(p)
    O.add_integrator(p)
    p.add_argument("--t-end", type=float, default=None, metavar="S", help="horizon in s (default: the scenario's)")
    p.add_argument("--wall-budget", type=float, default=None, metavar="S",
                   help="wall-clock seconds the integration may take, and a user controller's code "
                        "(default unlimited; user code: USER_CODE_TIMEOUT = 600 s)")
    O.add_outputs(p, csv=True, json_help="print the metrics as JSON (or write them to FILE)")
    p.add_argument("--plot", metavar="FILE", default=None,
                   help="write the figure (states, P_E, V_t) to FILE.png or FILE.svg")
    p.add_argument("--no-explain", dest="explain", action="store_false",
                   help="do not re-run the case to say which option changes a finding status")
    O.add_system(p)
    p.add_argument("--event", default=None, choices=_EVENTS,
                   help="two-area only: line-trip (the case's trip of Line_8 at 2 s, default) or tie-fault (a "
                        "three-phase fault at bus 8, 1 s to 1.1 s, cleared by tripping Line_4)")
    p.add_argument("--fault-bus", type=int, default=None, metavar="BUS",
                   help="two-area tie-fault: the faulted bus (ANDES idx, default 8)")
    p.add_argument("--line", default=None, metavar="NAME",
                   help="two-area: the line tripped (ANDES Line idx; default Line_8 for line-trip, Line_4 for "
                        "tie-fault, which must be at the faulted bus); a trip that islands the network is refused")
    p.set_defaults(func=run)


def _two_area_metrics(run, system) -> dict:
    import numpy as np
    n = system.n
    dev = run.x[:, n:2 * n] - system.omega_s
    return {"delta_coi_max": np.max(np.abs(run.delta_coi(system.case.gen["M"])), axis=0).tolist(),
            "omega_dev_max": float(np.max(np.abs(dev))), "omega_dev_final": dev[-1].tolist(),
            "delta_final": run.x[-1, :n].tolist(),
            "v_min": dict(zip(map(str, run.bus_ids), np.min(run.v_bus, axis=0).tolist()))}


def _run_two_area(args) -> int:
    import argparse
    import dataclasses

    from ..errors import SmibInputError
    from ..systems import two_area_tds as TD
    refused = (("--case", args.case), ("--scenario", args.scenario),
               ("--measurement", args.measurement), ("--limits", args.limits), ("--csv", args.csv),
               ("--wall-budget", args.wall_budget))
    for opt, value in refused:
        if value:
            raise SmibInputError(opt, value, f"not with --system {args.system} (the SMIB's option)")
    O.check_outputs(args.json)
    if args.plot is not None:
        from ..fileio import check_output
        from ..plotting import figure_format
        figure_format(args.plot)
        check_output(args.plot, "figure file")
    ns = argparse.Namespace(**vars(args))
    names = ns.controller
    if names is None or names == ["open_loop"]:  # the default (unused) or the open loop itself
        names = None
    elif len(names) > 1:
        raise SmibInputError("--controller", names, f"one controller with --system {args.system}")
    name = None if names is None else names[0]
    # the loop from the spec: a two-area controller or a user law declared for the system; the rest refused there
    ns.controller = None
    O.two_area_from(ns, "simulate")
    ns.controller = None if name is None else [name]
    gains = None
    if args.gains:  # a user law's gains: NAME=V (every machine) or NAME_i=V (machine i)
        from ..systems.two_area_loop import CONTROLLERS
        if name is None or name in CONTROLLERS:
            raise SmibInputError("--gain", args.gains, f"only with a user controller with --system {args.system} "
                                                       "(NAME=VALUE for every machine, NAME_i=VALUE for machine i)")
        gains = O.parse_assignments(args.gains, "--gain")
    loop = O.two_area_loops(ns, "simulate", (), gains=gains)[0]
    system = loop.system
    t_end = 10.0 if args.t_end is None else args.t_end
    if args.event == "tie-fault":
        scenario = TD.tie_fault_scenario(system.case, bus=8 if args.fault_bus is None else args.fault_bus,
                                         circuit=args.line or "Line_4", t_end=t_end)
    else:
        if args.fault_bus is not None:
            raise SmibInputError("--fault-bus", args.fault_bus, "only with --event tie-fault")
        scenario = TD.line_trip_scenario(system.case, line=args.line or "Line_8", t_end=t_end)
    kw = {k: v for k, v in (("rtol", args.rtol), ("atol", args.atol), ("dt_out", args.dt_out),
                            ("method", args.method)) if v is not None}
    run = TD.run_loop(loop, scenario, **kw)
    m = _two_area_metrics(run, system)
    if args.plot is not None:
        from ..plotting import save_figure
        from ..systems.two_area_plot import two_area_figure
        save_figure(two_area_figure(run, system.case.gen["M"], system.omega_s), args.plot)
    if args.json is not None:
        from ..jsonsafe import clean
        out = {"system": args.system, "controller": loop.name,
               "provenance": None if loop.law is None else loop.law.provenance,
               "gains": None if not hasattr(getattr(loop.law, "controller", None), "gains") else
               dict(zip((f.name for f in dataclasses.fields(loop.law.gains)), loop.law.gains.values())),
               "scenario": scenario.name, "status": run.status,
               "message": run.message,
               "nfev": run.nfev, "integrator": {"method": kw.get("method", "LSODA"), "rtol": kw.get("rtol", 1e-10),
                                                "atol": kw.get("atol", 1e-12), "dt_out": kw.get("dt_out", 0.01)},
               "svc": {"bus": system.svc_bus, "B_C": system.B_C, "T_r": system.T_r}, "metrics": m}
        O.emit(args.json, json.dumps(clean(out), allow_nan=False))
    if O.wants_text(args.json):
        svc = f"SVC at bus {system.svc_bus}" if system.has_svc else f"no SVC (bus {system.node_bus} a plain bus)"
        print(f"two-area {'open loop' if loop.law is None else loop.name} | {scenario.name} | {svc} | t_end = {t_end:g} s")
        print(f"status: {run.status} ({run.message}); {run.nfev} evaluations")
        print("max |delta - delta_COI| (rad): " + ", ".join(f"G{i + 1} {v:.4f}" for i, v in
                                                           enumerate(m["delta_coi_max"])))
        print(f"max |omega - omega_s| {m['omega_dev_max']:.4f} rad/s; min |V| "
              f"{min(m['v_min'].values()):.4f} pu at bus {min(m['v_min'], key=m['v_min'].get)}")
        if args.plot is not None:
            print(f"figure written to {args.plot}")
    return 0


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
    """Run the simulation and print the summary; returns the exit code (0).

    ``--wall-budget S`` bounds the integration (checked between its steps) and, separately, all
    calls into a user controller's code together (:mod:`smib_analysis.controllers.usercode`: stopped
    by SIGALRM).
    """
    from .. import bounds
    from ..controllers.usercode import budget
    with budget(bounds.check_time_budget("wall_budget", args.wall_budget)):
        return _run(args)


def _controllers(args) -> list:
    """The controller names of ``--controller`` (default :data:`DEFAULT_CONTROLLER`), checked before any run."""
    from ..errors import SmibInputError
    given = args.controller or [DEFAULT_CONTROLLER]
    if len(given) > MAX_SIMULATE_CONTROLLERS:
        raise SmibInputError("--controller", f"{len(given)} controllers", f"at most {MAX_SIMULATE_CONTROLLERS} "
                                                                          "(bounds.MAX_SIMULATE_CONTROLLERS)")
    if len(given) > 1 and args.gains:
        raise SmibInputError("--gain", args.gains[0], f"only with one --controller ({len(given)} given: whose gain?)")
    return O.controller_names(given)  # resolved once: a spec is imported here, then named; each once


def _run(args) -> int:
    from ..scenarios import get_case, load_scenario
    from ..systems import DEFAULT_SYSTEM, check_system

    check_system(args.system, "simulate")
    if args.system != DEFAULT_SYSTEM:
        return _run_two_area(args)
    for opt, value in (("--svc-bus", args.svc_bus), ("--case-source", args.case_source), ("--event", args.event),
                       ("--fault-bus", args.fault_bus), ("--line", args.line)):
        if value is not None:
            from ..errors import SmibInputError
            raise SmibInputError(opt, value, "only with --system two-area")

    O.check_outputs(args.csv, args.json)  # judged before the run (smib_analysis.fileio)
    if args.plot is not None:
        from ..fileio import check_output
        from ..plotting import figure_format
        figure_format(args.plot)
        check_output(args.plot, "figure file")
    controllers = _controllers(args)
    scenario = load_scenario(args.scenario) if args.scenario else get_case("1" if args.case is None else args.case)
    runs = [_one_run(args, scenario, c) for c in controllers]
    if args.plot is not None:
        from ..plotting import save_figure
        save_figure(runs[0]["result"].plot() if len(runs) == 1 else _overlay(scenario, runs), args.plot)
    if args.csv is not None:
        O.emit(args.csv, runs[0]["result"].to_csv() if len(runs) == 1 else _stacked_csv(runs))
    if args.json is not None:
        from ..jsonsafe import clean
        out = runs[0]["json"] if len(runs) == 1 else [r["json"] for r in runs]
        O.emit(args.json, json.dumps(clean(out), allow_nan=False))
    if not O.wants_text(args.csv, args.json):
        return 0
    for i, r in enumerate(runs):
        if i:
            print()
        _summary(scenario, r)
    for path, what in ((args.plot, "figure"), (args.csv, "signals (CSV)"), (args.json, "metrics (JSON)")):
        if path is not None and path != O.STDOUT:
            print(f"{what} written to {path}")
    return 0


def _one_run(args, scenario, controller) -> dict:
    """One controller's run: ``{"controller", "result", "metrics", "finding", "json"}``."""
    from ..metrics import result_metrics
    res = _simulate(args, scenario, controller)
    found = _finding(args, scenario, res, controller)
    m = result_metrics(res)
    o = res.options
    out = {"case": scenario.name, "controller": o["controller"], "label": o["label"],
           "measurement": o["measurement"], "tr_reading": _reading(o),
           "limits": o["limits"], "params": o["params"], "gains": o["gains"],
           "integrator": {k: o.get(k) for k in ("method", "rtol", "atol", "dt_out")},
           "status": res.status, "message": res.message, "metrics": m, "finding": found}
    return {"controller": controller, "result": res, "metrics": m, "finding": found, "json": out}


def _summary(scenario, run) -> None:
    """The human-readable summary of one run."""
    from .findings import explain
    res, m, found = run["result"], run["metrics"], run["finding"]
    o = res.options
    print(f"case {scenario.name} | {o['label']} | measurement {o['measurement']} | T_r = {o['params']['T_r']:g} s"
          f"{' | limits' if o['limits'] else ''}")
    stopped = f"the run stopped at {res.t_stop:.4g} s ({res.status})"
    sync = {True: "yes", False: "no (pole slip)"}.get(res.synchronism, f"not determined: {stopped}")
    print(f"status: {res.status} ({res.message}); synchronism kept: {sync}")
    print(f"delta: max {m['delta_max']:.4f} rad, min {m['delta_min']:.4f} rad, "
          f"{'final' if res.status == 'ok' else 'last'} {m['delta_final']:.6f} rad; settling (2 %) "
          + _seconds(m['settling_time_delta'], stopped if res.status != "ok" else "not settled within the horizon"))
    print(f"|omega - omega_s| max {m['omega_dev_max']:.4f} rad/s; V_t min {m['vt_min']:.4f} pu")
    print(f"u_f in [{m['uf_min']:.3f}, {m['uf_max']:.3f}] pu; B_L in [{m['bl_min']:.4f}, {m['bl_max']:.4f}] pu")
    for k, v in res.limit_time.items():
        print(f"limit {k} active {v:.3f} s")
    if found is not None:
        print(explain(found))


def _overlay(scenario, runs):
    """One figure of every run (:func:`smib_analysis.plotting.signals_figure`): a line and a legend entry each."""
    from .. import plotting
    first = runs[0]["result"]
    o = first.options
    signals = plotting.DEFAULT_SIGNALS if all("P_E" in r["result"].columns_names for r in runs) \
        else plotting.STATE_SIGNALS
    title = (f"case {scenario.name} | {len(runs)} controllers | measurement {o.get('measurement')} | "
             f"limits {'on' if o.get('limits') else 'off'} | T_r = {o['params']['T_r']:g} s")
    return plotting.signals_figure({r["controller"]: r["result"] for r in runs}, signals, title=title)


def _stacked_csv(runs) -> str:
    """The runs' CSV tables as one: a ``controller`` column first, each run's rows as its own CSV writes them."""
    header = None
    lines = []
    for r in runs:
        head, *rows = r["result"].to_csv().splitlines()
        if header is None:
            header = head
        elif head != header:  # the same scenario and options give the same columns
            raise RuntimeError(f"the CSV columns of {r['controller']} differ from the first run's")
        lines += [f"{r['controller']},{row}" for row in rows]
    return "\n".join([f"controller,{header}", *lines]) + "\n"


def _seconds(x, why: str) -> str:
    """``'1.234 s'``, or ``'not determined: <why>'`` for a missing or non-finite value (never None/nan)."""
    if x is None or not math.isfinite(float(x)):
        return f"not determined: {why}"
    return f"{float(x):.3f} s"


def _reading(options) -> str:
    from ..parameters import TR_READINGS
    tr = options["params"]["T_r"]
    return next((k for k, v in TR_READINGS.items() if v == tr), "custom")
