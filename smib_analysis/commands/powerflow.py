"""``smib-analysis powerflow``: the Newton power flow of a multi-machine system and its dynamic equilibrium.

Only the two-area system has a power flow (the SMIB's operating point is the paper's ``delta_e``).
``--json`` prints ``{"system", "buses": {idx: {"name", "area", "v" (pu), "theta" (rad)}},
"machines": {number: {"bus", "P_g", "Q_g" (pu on 100 MVA), "delta" (rad), "E_q" (pu), "u_f" (pu),
"P_m" (pu), "I_d", "I_q" (pu)}}, "svc": {"bus", "B_C", "B_L0" (pu), "T_r" (s), "V" (pu)},
"iterations", "mismatch" (pu)}``.  Angles are referenced as the case references them (the slack
bus 1 at 0.5703 rad).
"""

from __future__ import annotations

from . import options as O

__all__ = ["register", "run", "collect", "DESCRIPTION"]

#: systems that have a power flow (systems.SYSTEMS entries whose commands include "powerflow")
_NAMES = ("two-area",)

DESCRIPTION = """\
Newton power flow of Kundur's two-area case (ANDES kundur_full: PV/PQ/slack as the case
defines them, constant-power loads), then the dynamic equilibrium of the flux-decay machines
(delta, E'_q, field voltage u_f, mechanical power P_m) and of the SVC (B_L0 = B_C).

examples:
  smib-analysis powerflow --system two-area
  smib-analysis powerflow --system two-area --svc-bus 7 --json
"""


def register(subparsers) -> None:
    """Add the ``powerflow`` sub-command."""
    p = subparsers.add_parser("powerflow", help="power flow and equilibrium of a multi-machine system (two-area)",
                              description=DESCRIPTION, formatter_class=O.PlainFormatter)
    O.add_system(p, _NAMES)
    O.add_readings(p, measurement=False, limits=False)
    O.add_outputs(p)
    p.set_defaults(func=run)


def collect(system) -> dict:
    """Everything :func:`run` prints, as plain data (see the module docstring)."""
    pf, eq, c = system.power_flow, system.equilibrium, system.case
    n = system.n
    x, u = eq["x"], eq["u"]
    buses = {str(b): {"name": nm, "area": int(a), "v": float(v), "theta": float(t)}
             for b, nm, a, v, t in zip(c.bus_ids, c.bus_names, c.bus_area, pf.v, pf.theta)}
    machines = {str(i + 1): {"bus": c.gen_bus[i], "P_g": float(pf.p_gen[i]), "Q_g": float(pf.q_gen[i]),
                             "delta": float(x[i]), "E_q": float(x[2 * n + i]), "u_f": float(u[i]),
                             "P_m": float(u[n + i]), "I_d": float(eq["I_d"][i]), "I_q": float(eq["I_q"][i])}
                for i in range(n)}
    return {"system": "two-area", "buses": buses, "machines": machines,
            "svc": {"bus": system.svc_bus, "B_C": system.B_C, "B_L0": float(x[-1]), "T_r": system.T_r,
                    "V": system.svc_voltage()},
            "iterations": pf.iterations, "mismatch": pf.mismatch}


def _text(d: dict) -> str:
    out = [f"Power flow of {d['system']} (Newton, {d['iterations']} iterations, mismatch {d['mismatch']:.1e} pu; "
           "angles as the case references them)",
           f"  {'bus':>4} {'name':>5} {'area':>4} {'|V| pu':>10} {'theta rad':>11}"]
    for b, r in d["buses"].items():
        out.append(f"  {b:>4} {r['name']:>5} {r['area']:>4} {r['v']:10.6f} {r['theta']:11.6f}")
    out.append("\nEquilibrium of the flux-decay machines (pu on 100 MVA)")
    out.append(f"  {'gen':>4} {'bus':>4} {'P_g':>8} {'Q_g':>8} {'delta rad':>10} {'E_q':>8} {'u_f':>8} {'P_m':>8}")
    for g, r in d["machines"].items():
        out.append(f"  {g:>4} {r['bus']:>4} {r['P_g']:8.4f} {r['Q_g']:8.4f} {r['delta']:10.6f} {r['E_q']:8.5f} "
                   f"{r['u_f']:8.5f} {r['P_m']:8.4f}")
    s = d["svc"]
    if s["bus"] == "none":  # the network without an SVC (TwoAreaSystem's NO_SVC)
        out.append(f"\nNo SVC (bus 8 a plain bus), |V| = {s['V']:.6f} pu")
    else:
        out.append(f"\nSVC at bus {s['bus']}: B_L0 = B_C = {s['B_C']:g} pu (net susceptance 0), T_r = {s['T_r']:g} s, "
                   f"|V| = {s['V']:.6f} pu")
    return "\n".join(out)


def run(args) -> int:
    """Print the power flow and the equilibrium (JSON with ``--json``)."""
    import json

    O.check_outputs(args.json)
    system = O.two_area_from(args, "powerflow")
    d = collect(system)
    if args.json is not None:
        O.emit(args.json, json.dumps(d, indent=1))
    if O.wants_text(args.json):
        print(_text(d))
    return 0
