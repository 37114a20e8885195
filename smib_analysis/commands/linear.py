"""``smib-analysis linear``: eigenvalues, damping, participation factors of the open loop and every closed loop.

Output per system (``open_loop`` and each registry controller, all linearised
exactly at ``x_e`` in physical coordinates, see :mod:`smib_analysis.linear`; the
same computation as the report's small-signal section, :func:`smib_analysis.pipeline.linear_analysis`):
``{"eigenvalues": [[re, im], ...] (1/s), "damping": [...] (-), "wn": [...] (rad/s),
"participation": [[...], ...] ([state][eigenvalue], magnitude convention),
"modes": [{"label", "eigenvalue", "wn", "zeta", "frequency_hz", "dominant_state", ...}]}``.
"""

from __future__ import annotations

__all__ = ["register", "run"]


def register(subparsers):
    """Add the ``linear`` sub-command."""
    p = subparsers.add_parser("linear", help="linear analysis at x_e: eigenvalues, damping, participation factors",
                              description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--tr-reading", default=None, metavar="{first,second}",
                   help="which printed T_r to use: first = 0.2 s, second = 0.02 s (default: second)")
    p.set_defaults(func=run)


def _table(params, results):
    lines = [f"Linearisation at x_e (T_r = {params.T_r} s), physical states (delta, omega, E, B_L)"]
    for name, r in results.items():
        lines.append(f"\n{name}")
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

    from ..controllers import available_controllers
    from ..errors import check_choice
    from ..parameters import DEFAULT_TR_READING, TR_READINGS, PlantParameters
    from ..pipeline import linear_analysis

    if args.tr_reading is not None:
        check_choice("--tr-reading", args.tr_reading, TR_READINGS)
    params = PlantParameters.paper(DEFAULT_TR_READING if args.tr_reading is None else args.tr_reading)
    results, _ = linear_analysis(params, available_controllers())
    if args.json:
        payload = {}
        for name, r in results.items():
            d = r.as_dict()
            payload[name] = {k: d[k] for k in ("eigenvalues", "damping", "wn", "participation", "modes")}
            payload[name]["states"] = d["states"]
        print(json.dumps(payload, indent=1))
    else:
        print(_table(params, results))
    return 0
