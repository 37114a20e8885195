"""``smib-analysis linear``: eigenvalues, damping, participation factors of the open loop and every closed loop.

Output per system (``open_loop`` and each registry controller, or those of ``--controller``, all linearised
exactly at ``x_e`` in physical coordinates, see :mod:`smib_analysis.linear`; the
same computation as the report's small-signal section, :func:`smib_analysis.pipeline.linear_analysis`):
``{"eigenvalues": [[re, im], ...] (1/s), "damping": [...] (-), "wn": [...] (rad/s),
"participation": [[...], ...] ([state][eigenvalue], magnitude convention),
"modes": [{"label", "eigenvalue", "wn", "zeta", "frequency_hz", "dominant_state", ...}], "states"}``.

``--system two-area``: the open loop of the two-area system (constant field voltages and mechanical
powers, the SVC at its equilibrium; :mod:`smib_analysis.systems.two_area_linear`), its modes named by
participation (inter-area, local per area); ``--json`` prints ``{"open_loop": {"eigenvalues", "damping",
"wn", "participation", "states", "modes": [...], "named_modes": [{"name", "kind", "eigenvalue",
"frequency_hz", "zeta", "machines", "area_share"}]}}``.  With ``--controller NAME`` (repeatable; the
names of :data:`smib_analysis.systems.two_area_study.CONTROLLERS`: ``open-loop``, ``decentralised-16``,
``decentralised-16-ref1``, ``avr-pss``, ``avr-pss-tuned``): each closed loop's stability, inter-area mode
and rightmost eigenvalue (:func:`~smib_analysis.systems.two_area_study.linear_study`); ``--json`` prints
``{name: {"stable", "inter_area", "rightmost", "modes"}}``.
"""

from __future__ import annotations

from .. import choices as C
from . import options as O

__all__ = ["register", "run", "DESCRIPTION"]

DESCRIPTION = """\
Linear analysis at the equilibrium x_e: eigenvalues (1/s), damping ratios, natural
frequencies (rad/s) and participation factors of the open loop and of every closed loop.

Every system is linearised exactly in the physical states (delta, omega, E, B_L); the
numerically designed controllers (LQR, linearised law, conventional) are designed at the
analysed plant: the paper's parameters at the chosen T_r reading with the --set changes,
as in the report's small-signal section.  --tr-reading, --measurement and --limits mean what
they mean on simulate, cct, sweep and report and build the same loops: the loops are linearised
under the chosen measurement model (at x_e of the pre-fault network the controller's rebuilt or
oracle x equals the measured one, so the three give the same linearisation) and, with --limits,
built with the actuator limits as simulate builds them (their default bounds contain x_e and are
inactive there, so the linearisation is the same; the table's header says so).

examples:
  smib-analysis linear
  smib-analysis linear --tr-reading first --set H=3.5 --json
  smib-analysis linear --controller lqr --controller examples/controllers/pss_avr.py:PssAvr
  smib-analysis linear --system two-area --svc-bus 7
  smib-analysis linear --system two-area --controller decentralised-16 --controller avr-pss
"""


def register(subparsers):
    """Add the ``linear`` sub-command."""
    p = subparsers.add_parser("linear", help="linear analysis at x_e: eigenvalues, damping, participation factors",
                              description=DESCRIPTION, formatter_class=O.PlainFormatter)
    O.add_readings(p, measurement_help="what the controller measures (the same at x_e for the three, see above): "
                   + O.described(C.MEASUREMENTS, C.DEFAULT_MEASUREMENT),
                   limits_help="actuator limits (a bare --limits: default): the loops are built with them, as "
                               "simulate builds them; inactive at x_e, they leave the linearisation unchanged: "
                               + O.described(C.LIMITS_READINGS, C.DEFAULT_LIMITS))
    O.add_overrides(p, gains=False)
    O.add_user_controllers(p, "a closed loop to analyse besides the open loop (default: every registry "
                              "controller)", names=True)
    O.add_system(p)
    O.add_quiet(p)
    O.add_outputs(p, json_help="print JSON instead of a table (or write it to FILE)")
    p.set_defaults(func=run)


def _same(a: complex, b: complex, rel: float = 1e-6) -> bool:
    """``a`` and ``b`` equal up to ``rel`` of the larger magnitude (a complex pair: ``b`` or its conjugate)."""
    tol = rel * max(abs(a), abs(b), 1e-12)
    return abs(a - b) <= tol or (a.imag != 0 and abs(a - b.conjugate()) <= tol)


def _table(params, measurement, results, labels, limits=False):
    lim = ", actuator limits on (inactive at x_e)" if limits else ""
    lines = [f"Linearisation at x_e (T_r = {params.T_r:g} s, measurement {measurement}{lim}), physical states "
             f"(delta, omega, E, B_L)"]
    for name, r in results.items():
        lines.append(f"\n{labels.get(name, name)} [{name}]")
        lam = [complex(z) for z in r.eigenvalues]
        lines.append(f"  {'label':<18} {'eigenvalue (1/s)':>26} {'mult.':>5} {'zeta':>7} {'wn rad/s':>9} {'f Hz':>6}"
                     "  dominant")
        shown = []
        for m in r.modes:
            ev = m.eigenvalue
            if any(_same(ev, z) for z in shown):
                continue           # a repeated eigenvalue: one row with its multiplicity
            shown.append(ev)
            ev_s = f"{ev.real:.4f}" + (f" +/- {abs(ev.imag):.4f}j" if ev.imag else "")
            mult = sum(_same(ev, z) for z in lam) // (2 if ev.imag else 1)   # a pair: each of its two
            lines.append(f"  {m.label:<18} {ev_s:>26} {mult:>5d} {m.zeta:7.3f} {m.wn:9.3f} {m.frequency_hz:6.3f}  "
                         f"{m.dominant_state}")
        lines.append(f"  {len(lam)} eigenvalues in all; 'mult.' = algebraic multiplicity (of each eigenvalue of a "
                     "± pair)")
    return "\n".join(lines)


def _two_area_table(system, named) -> str:
    svc = (f"SVC at bus {system.svc_bus}, B_L0 = B_C = {system.B_C:g} pu, T_r = {system.T_r:g} s), states delta_i, "
           "omega_i, E_i, B_L" if system.has_svc else f"no SVC, bus {system.node_bus} a plain bus), states delta_i, "
           "omega_i, E_i")
    lines = [f"Two-area open loop at the equilibrium (constant u_f and P_m; {svc}",
             f"  {'mode':<30} {'eigenvalue (1/s)':>26} {'zeta':>7} {'f Hz':>6}  machines  area share 1/2"]
    for m in named:
        ev = m.eigenvalue
        ev_s = f"{ev.real:.4f}" + (f" +/- {ev.imag:.4f}j" if ev.imag else "")
        mach = ",".join(f"G{i}" for i in m.machines) or "-"
        lines.append(f"  {m.name:<30} {ev_s:>26} {m.zeta:7.4f} {m.frequency_hz:6.3f}  {mach:<8}  "
                     f"{m.area_share[0]:.2f}/{m.area_share[1]:.2f}")
    return "\n".join(lines)


def _two_area_closed_loops(system, names, json_out) -> int:
    import json

    from ..systems.two_area_study import linear_study
    study = linear_study(system, names)
    if json_out is not None:
        O.emit(json_out, json.dumps({k: {"stable": v["stable"], "inter_area": v["inter_area"].as_dict(),
                                         "rightmost": v["rightmost"].as_dict(),
                                         "modes": [m.as_dict() for m in v["modes"]]}
                                     for k, v in study.items()}, indent=1))
    if O.wants_text(json_out):
        for name, v in study.items():
            ia, rm = v["inter_area"], v["rightmost"]
            print(f"two-area, {name}: x_e {'asymptotically stable' if v['stable'] else 'UNSTABLE'}; inter-area "
                  f"mode {ia.eigenvalue.real:.4f}{ia.eigenvalue.imag:+.4f}j 1/s, zeta {ia.zeta:.4f}, "
                  f"{ia.frequency_hz:.3f} Hz, area share {ia.area_share[0]:.2f}/{ia.area_share[1]:.2f}; "
                  f"rightmost {rm.eigenvalue.real:.4f}{rm.eigenvalue.imag:+.4f}j 1/s")
    return 0


def _run_two_area(args) -> int:
    import json

    from ..errors import SmibInputError
    from ..systems.two_area_linear import two_area_modes
    for opt, value in (("--measurement", args.measurement), ("--limits", args.limits)):
        if value is not None:
            raise SmibInputError(opt, value, f"not with --system {args.system} (the SMIB's option)")
    O.check_outputs(args.json)
    names, args.controller = args.controller, None
    system = O.two_area_from(args, "linear")
    if names:  # the study's controllers, or user laws declared for the system (FILE.py:Class, loaded and checked now)
        from ..controllers import resolve_controller_name
        from ..systems.two_area_study import CONTROLLERS, user_law
        names = [n if n in CONTROLLERS else resolve_controller_name(n) for n in names]
        for n in names:
            if n not in CONTROLLERS:
                user_law(system, n)
        return _two_area_closed_loops(system, names, args.json)
    res, named = two_area_modes(system)
    if args.json is not None:
        d = res.as_dict()
        payload = {k: d[k] for k in ("eigenvalues", "damping", "wn", "participation", "modes", "states")}
        payload["named_modes"] = [m.as_dict() for m in named]
        O.emit(args.json, json.dumps({"open_loop": payload}, indent=1))
    if O.wants_text(args.json):
        print(_two_area_table(system, named))
    return 0


def run(args) -> int:
    """Print the modal analysis of every system (JSON with ``--json``)."""
    import json

    from ..systems import DEFAULT_SYSTEM, check_system
    check_system(args.system, "linear")
    if args.system != DEFAULT_SYSTEM:
        return _run_two_area(args)
    for opt, value in (("--svc-bus", args.svc_bus), ("--case-source", args.case_source)):
        if value is not None:
            from ..errors import SmibInputError
            raise SmibInputError(opt, value, "only with --system two-area")

    O.check_outputs(args.json)
    params = O.plant_from(args)
    measurement, limits = args.measurement or C.DEFAULT_MEASUREMENT, bool(O.limits_from(args))
    if args.controller is None:  # the registry's controllers: the answer is cached (a warm run imports no SymPy)
        from .. import cache
        key = {"what": "linear command", "params": params.as_dict()}
        if measurement != C.DEFAULT_MEASUREMENT or limits:  # the default's key is the one it always had
            key.update(measurement=measurement, limits=limits)
        out = json.loads(cache.get_or_compute("commands", key, lambda: json.dumps(
            _compute(params, None, measurement, args if limits else None)), codec="text"))
    else:
        out = _compute(params, args.controller, measurement, args if limits else None)
    if args.json is not None:
        O.emit(args.json, json.dumps(out["payload"], indent=1))
    if O.wants_text(args.json):
        print(out["table"])
    return 0


def _compute(params, controllers, measurement=C.DEFAULT_MEASUREMENT, limits_args=None) -> dict:
    """``{"payload": the JSON of every system, "table": the text table}`` for ``--controller`` values (or all).

    ``limits_args``: the options of ``--limits`` (on): each loop is first built with the limits (its spec, as
    simulate builds it: a bad combination is refused the same way).
    """
    from ..controllers import available_controllers
    from ..pipeline import linear_analysis
    from ..plotting import controller_label

    names = O.controller_names(controllers, open_loop=False) or available_controllers()
    if limits_args is not None:
        for n in ("open_loop", *names):
            O.loop_from(limits_args, n, params)
    results, _ = linear_analysis(params, names, measurement=measurement)
    payload = {}
    for name, r in results.items():
        d = r.as_dict()
        payload[name] = {k: d[k] for k in ("eigenvalues", "damping", "wn", "participation", "modes")}
        payload[name]["states"] = d["states"]
    return {"payload": payload, "table": _table(params, measurement, results,
                                                {n: controller_label(n) for n in results}, limits_args is not None)}
