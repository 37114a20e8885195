"""``smib-analysis linear``: eigenvalues, damping, participation factors of the open loop and every closed loop.

Output per system (``open_loop`` and each registry controller, or those of ``--controller``, all linearised
exactly at ``x_e`` in physical coordinates, see :mod:`smib_analysis.linear`; the
same computation as the report's small-signal section, :func:`smib_analysis.pipeline.linear_analysis`):
``{"eigenvalues": [[re, im], ...] (1/s), "damping": [...] (-), "wn": [...] (rad/s),
"participation": [[...], ...] ([state][eigenvalue], magnitude convention),
"modes": [{"label", "eigenvalue", "wn", "zeta", "frequency_hz", "dominant_state", ...}], "states"}``.
"""

from __future__ import annotations

from . import options as O

__all__ = ["register", "run", "DESCRIPTION"]

DESCRIPTION = """\
Linear analysis at the equilibrium x_e: eigenvalues (1/s), damping ratios, natural
frequencies (rad/s) and participation factors of the open loop and of every closed loop.

Every system is linearised exactly in the physical states (delta, omega, E, B_L); the
numerically designed controllers (LQR, linearised law, conventional) are designed at the
analysed plant: the paper's parameters at the chosen T_r reading with the --set changes,
as in the report's small-signal section.  Actuator limits are inactive at x_e, and the
three measurement models give the same linearisation there (at x_e of the pre-fault network
the controller's rebuilt or oracle x equals the measured one), so neither option applies.

examples:
  smib-analysis linear
  smib-analysis linear --tr-reading first --set H=3.5 --json
  smib-analysis linear --controller lqr --controller examples/controllers/pss_avr.py:PssAvr
"""


def register(subparsers):
    """Add the ``linear`` sub-command."""
    p = subparsers.add_parser("linear", help="linear analysis at x_e: eigenvalues, damping, participation factors",
                              description=DESCRIPTION, formatter_class=O.PlainFormatter)
    O.add_readings(p, measurement=False, limits=False)
    O.add_overrides(p, gains=False)
    O.add_user_controllers(p, "a closed loop to analyse besides the open loop (default: every registry "
                              "controller)", names=True)
    O.add_quiet(p)
    O.add_outputs(p, json_help="print JSON instead of a table (or write it to FILE)")
    p.set_defaults(func=run)


def _table(params, measurement, results, labels):
    lines = [f"Linearisation at x_e (T_r = {params.T_r:g} s, measurement {measurement}), physical states "
             f"(delta, omega, E, B_L)"]
    for name, r in results.items():
        lines.append(f"\n{labels.get(name, name)} [{name}]")
        lines.append(f"  {'label':<18} {'eigenvalue (1/s)':>26} {'zeta':>7} {'wn rad/s':>9} {'f Hz':>6}  dominant")
        for m in r.modes:
            ev = m.eigenvalue
            ev_s = f"{ev.real:.4f}" + (f" +/- {ev.imag:.4f}j" if ev.imag else "")
            lines.append(f"  {m.label:<18} {ev_s:>26} {m.zeta:7.3f} {m.wn:9.3f} {m.frequency_hz:6.3f}  "
                         f"{m.dominant_state}")
    return "\n".join(lines)


def run(args) -> int:
    """Print the modal analysis of every system (JSON with ``--json``)."""
    import json

    O.check_outputs(args.json)
    params = O.plant_from(args)
    if args.controller is None:  # the registry's controllers: the answer is cached (a warm run imports no SymPy)
        from .. import cache
        out = json.loads(cache.get_or_compute("commands", {"what": "linear command", "params": params.as_dict()},
                                              lambda: json.dumps(_compute(params, None)), codec="text"))
    else:
        out = _compute(params, args.controller)
    if args.json is not None:
        O.emit(args.json, json.dumps(out["payload"], indent=1))
    if O.wants_text(args.json):
        print(out["table"])
    return 0


def _compute(params, controllers) -> dict:
    """``{"payload": the JSON of every system, "table": the text table}`` for ``--controller`` values (or all)."""
    from ..closedloop import DEFAULT_MEASUREMENT as measurement
    from ..controllers import available_controllers
    from ..pipeline import linear_analysis
    from ..plotting import controller_label

    names = O.controller_names(controllers, open_loop=False) or available_controllers()
    results, _ = linear_analysis(params, names, measurement=measurement)
    payload = {}
    for name, r in results.items():
        d = r.as_dict()
        payload[name] = {k: d[k] for k in ("eigenvalues", "damping", "wn", "participation", "modes")}
        payload[name]["states"] = d["states"]
    return {"payload": payload, "table": _table(params, measurement, results,
                                                {n: controller_label(n) for n in results})}
