"""``smib-analysis simulate``: run a paper case (or a TOML scenario) under one controller.

Prints a short summary, or with ``--json`` a JSON object
``{"case", "controller", "measurement", "status", "message", "metrics": {...}}``
(angles in rad, speed deviation in rad/s, voltages and powers in pu, times in s;
see :func:`smib_analysis.metrics.result_metrics`).  ``--csv FILE`` writes the sampled
signals atomically.
"""

from __future__ import annotations

import json

__all__ = ["register", "run"]


def register(subparsers) -> None:
    """Add the ``simulate`` sub-command."""
    p = subparsers.add_parser("simulate", help="simulate Case 1/2 or a TOML scenario under a controller",
                              description=__doc__.splitlines()[0])
    src = p.add_mutually_exclusive_group()
    src.add_argument("--case", default=None, help="paper case: 1 (temporary fault) or 2 (P_m +20 %%); default 1")
    src.add_argument("--scenario", metavar="FILE.toml", help="user scenario file (see smib_analysis.scenarios)")
    p.add_argument("--controller", default="backstepping_like",
                   help="registered controller name or 'open_loop' (default backstepping_like)")
    p.add_argument("--measurement", default="measured", help="measured (default), nominal or oracle")
    p.add_argument("--limits", action="store_true", help="apply the default actuator limits")
    p.add_argument("--t-end", type=float, default=None, metavar="S", help="horizon (s)")
    p.add_argument("--wall-budget", type=float, default=None, metavar="S",
                   help="wall-clock seconds the integration may take (default unlimited)")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")
    p.add_argument("--csv", metavar="FILE", help="write the sampled signals to FILE (CSV)")
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the simulation and print the summary; returns the exit code (0)."""
    from ..metrics import result_metrics
    from ..scenarios import get_case, load_scenario
    from ..simulate import simulate

    if args.csv:  # judged before the run (smib_analysis.fileio)
        from ..fileio import check_output
        check_output(args.csv)
    scenario = load_scenario(args.scenario) if args.scenario else get_case("1" if args.case is None else args.case)
    res = simulate(scenario, args.controller, measurement=args.measurement,
                   limits=True if args.limits else None, t_end=args.t_end, wall_budget=args.wall_budget)
    if args.csv:
        res.to_csv(args.csv)
    m = result_metrics(res)
    if args.json:
        from ..jsonsafe import clean
        out = {"case": scenario.name, "controller": res.options["controller"],
               "measurement": res.options["measurement"], "limits": res.options["limits"],
               "status": res.status, "message": res.message, "metrics": m}
        print(json.dumps(clean(out), allow_nan=False))
        return 0
    print(f"case {scenario.name} | {res.options['label']} | measurement {args.measurement}"
          f"{' | limits' if args.limits else ''}")
    print(f"status: {res.status} ({res.message}); synchronism kept: {res.synchronism}")
    print(f"delta: max {m['delta_max']:.4f} rad, min {m['delta_min']:.4f} rad, final {m['delta_final']:.6f} rad; "
          f"settling (2 %) {m['settling_time_delta']:.3f} s")
    print(f"|omega - omega_s| max {m['omega_dev_max']:.4f} rad/s; V_t min {m['vt_min']:.4f} pu")
    print(f"u_f in [{m['uf_min']:.3f}, {m['uf_max']:.3f}] pu; B_L in [{m['bl_min']:.4f}, {m['bl_max']:.4f}] pu")
    for k, v in res.limit_time.items():
        print(f"limit {k} active {v:.3f} s")
    return 0
