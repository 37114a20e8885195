"""``smib-analysis list``: what the other commands accept -- controllers, cases, measurement models, readings, options.

Read from the registries themselves (:data:`smib_analysis.controllers.REGISTRY`,
:data:`smib_analysis.scenarios.CASES`, :data:`smib_analysis.closedloop.MEASUREMENTS`,
:data:`smib_analysis.parameters.TR_READINGS`, the model options of :mod:`smib_analysis.model`,
:data:`smib_analysis.engines.METHODS`, the fields of :class:`~smib_analysis.parameters.PlantParameters`).
Installed controller plug-ins (entry-point group ``smib_analysis.controllers``,
:mod:`smib_analysis.controllers.plugins`) are listed with their entry point; each is imported to show
its label (a plug-in that fails to import is listed with its error).  ``--controller SPEC`` adds a
user controller of a file or module (imported and checked now).
``--json`` prints ``{"systems": [{"name", "description", "commands", "default"}], "controllers": [{"name", "label", "provenance", "gains": {name: value}}],
"user_controllers": [{"name", "label", "provenance", "gains", "spec", "states", "system", "gain_units"}], "plugins": [{"name",
"value", "distribution", "label" or "error"}], "cases": [...],
"measurements": [...], "tr_readings": [...], "model_options": {...}, "methods": [...], "limits": {...},
"parameters": [{"name", "value", "unit"}]}``.
"""

from __future__ import annotations

import json

from . import options as O

__all__ = ["register", "run", "collect", "PARAMETER_UNITS", "DESCRIPTION"]

DESCRIPTION = """\
List what the other commands accept: the systems, the controllers (name, label, where the law comes
from, gains), the paper's cases, the measurement models, the T_r readings, the model
options, the integrators, the default actuator limits and the plant parameters with their
paper values and units (for --set NAME=VALUE).

Installed controller plug-ins (entry-point group smib_analysis.controllers) are listed
too; --controller path/to/file.py:ClassName adds a controller of your own (checked now).

examples:
  smib-analysis list
  smib-analysis list --json
  smib-analysis list --controller examples/controllers/pss_avr.py:PssAvr
"""

#: unit of each PlantParameters field
PARAMETER_UNITS = {"f": "Hz", "D": "pu/(rad/s)", "H": "s", "T_d0": "s", "T_r": "s", "V_inf": "pu", "X_d": "pu",
                   "X_d_prime": "pu", "X_T": "pu", "X_L": "pu", "delta_e": "rad", "P_m": "pu", "B_L0": "pu",
                   "B_C": "pu"}


def register(subparsers) -> None:
    """Add the ``list`` sub-command."""
    p = subparsers.add_parser("list", help="list controllers, cases, measurement models, readings and options",
                              description=DESCRIPTION, formatter_class=O.PlainFormatter)
    O.add_outputs(p)
    O.add_user_controllers(p, "also list this controller of your own (imported and checked now)")
    p.set_defaults(func=run)


def _user_entry(name) -> dict:
    import dataclasses

    from ..controllers import lookup
    cls = lookup(name, load=False)
    return {"name": str(name), "label": cls.label, "provenance": cls.provenance, "states": cls.states,
            "system": cls.system, "gain_units": dict(cls.gain_units or {}),
            "gains": dataclasses.asdict(cls.gains_type()), "spec": getattr(name, "spec", "")}


def _plugin_group() -> str:
    """The plug-ins' entry-point group (cached: reading it from its registry would import every law, and SymPy)."""
    from .. import cache

    def group():
        from ..controllers.plugins import ENTRY_POINT_GROUP
        return ENTRY_POINT_GROUP
    return cache.get_or_compute("commands", {"what": "plug-in group"}, group, codec="text")


def _plugins() -> list:
    from importlib import metadata

    if not list(metadata.entry_points(group=_plugin_group())):  # none installed: nothing to import
        return []
    from ..controllers import plugins
    from ..errors import SmibInputError
    out = []
    for ep in plugins.installed_plugins():
        try:
            entry = dict(ep, label=plugins.controller_class(plugins.resolve(ep["name"])).label)
        except SmibInputError as exc:
            entry = dict(ep, error=str(exc))
        out.append(entry)
    return out


def collect(user=()) -> dict:
    """Everything :func:`run` prints, as plain data (see the module docstring); ``user``: user controller names.

    What the package's own registries give is kept in the persistent cache (keyed by the package's
    source tree): a warm run imports no SymPy unless a plug-in or a user controller is listed.
    """
    from .. import cache

    d = json.loads(cache.get_or_compute("commands", {"what": "list command"}, lambda: json.dumps(_registries()),
                                        codec="text"))
    plug = _plugins()
    names = list(dict.fromkeys([*user, *(p["name"] for p in plug if "error" not in p)]))
    out = {"controllers": d.pop("controllers"), "user_controllers": [_user_entry(n) for n in names], "plugins": plug}
    out.update(d)
    return out


def _registries() -> dict:
    """The registries' part of :func:`collect` (no plug-in, no user controller)."""
    import dataclasses

    from .. import model
    from ..closedloop import DEFAULT_MEASUREMENT, MEASUREMENTS
    from ..controllers import REGISTRY, available_controllers
    from ..engines import DEFAULT_METHOD, METHODS
    from ..kernel import ModelOptions
    from ..parameters import DEFAULT_TR_READING, TR_READINGS, PlantParameters
    from ..saturation import Limits
    from ..scenarios import CASES

    ctrls = []
    for name in available_controllers(open_loop=True):  # the same names, in the same order
        if name not in REGISTRY:  # the open loop
            ctrls.append({"name": name, "label": "Open loop", "gains": {},
                          "provenance": "no controller: the constant inputs u_f0, u_r0 that hold the equilibrium"})
            continue
        cls = REGISTRY[name]
        ctrls.append({"name": name, "label": cls.label or name, "provenance": cls.provenance,
                      "gains": dataclasses.asdict(cls.gains_type())})
    defaults = ModelOptions()
    choices = {"lag": tuple(model.LAG_VARIANTS), "convention": tuple(model.SVC_CONVENTIONS),
               "e_dynamics": tuple(model.E_DYNAMICS)}
    p = PlantParameters.paper()
    from ..systems import DEFAULT_SYSTEM, SYSTEMS
    return {
        "systems": [{"name": k, "description": v.description, "commands": list(v.commands),
                     "default": k == DEFAULT_SYSTEM} for k, v in SYSTEMS.items()],
        "controllers": ctrls,
        "cases": [{"name": k, "description": f().description, "t_end": f().t_end} for k, f in CASES.items()],
        "measurements": [{"name": k, "description": m.description, "default": k == DEFAULT_MEASUREMENT}
                         for k, m in MEASUREMENTS.items()],
        "tr_readings": [{"name": k, "T_r": v, "default": k == DEFAULT_TR_READING} for k, v in TR_READINGS.items()],
        "model_options": {k: {"choices": list(v), "default": getattr(defaults, k)} for k, v in choices.items()},
        "methods": [{"name": m, "default": m == DEFAULT_METHOD} for m in METHODS],
        "limits": dataclasses.asdict(Limits.default(p)),
        "parameters": [{"name": f.name, "value": getattr(p, f.name), "unit": PARAMETER_UNITS[f.name]}
                       for f in dataclasses.fields(p)],
    }


def _mark(d) -> str:
    return " (default)" if d.get("default") else ""


def _text(d: dict) -> str:
    out = ["systems (--system):"]
    out += [f"  {x['name']:<29} {x['description']}{_mark(x)} [{', '.join(x['commands'])}]" for x in d["systems"]]
    out += ["", "controllers (--controller NAME; --gain NAME=VALUE changes a gain; your own: --controller "
           "path/to/file.py:ClassName, see smib-analysis new-controller):"]
    for c in d["controllers"]:
        gains = ", ".join(f"{k}={v:g}" for k, v in c["gains"].items())
        out.append(f"  {c['name']:<29} {c['label']}: {c['provenance']}" + (f" [gains {gains}]" if gains else ""))
    if d["user_controllers"]:
        out.append("\nyour controllers (--controller NAME or SPEC):")
        for c in d["user_controllers"]:
            gains = ", ".join(f"{k}={v:g}" for k, v in c["gains"].items())
            out.append(f"  {c['name']:<29} {c['label']}: {c['provenance']}" + (f" [gains {gains}]" if gains else "")
                       + (f" ({c['states']} states; {c['spec']})" if c["system"] == O.SYSTEM_NAMES[0]
                          else f" (system {c['system']}; {c['spec']})"))
    out.append(f"\ninstalled controller plug-ins (entry-point group {_plugin_group()}):"
               + ("" if d["plugins"] else " none"))
    for p in d["plugins"]:
        state = f"error: {p['error']}" if "error" in p else p["label"]
        out.append(f"  {p['name']:<29} {p['value']} ({p['distribution'] or 'unknown distribution'}): {state}")
    out.append("\ncases (--case):")
    out += [f"  {c['name']:<29} {c['description']} ({c['t_end']:g} s)" for c in d["cases"]]
    out.append("\nmeasurement models (--measurement):")
    out += [f"  {m['name']:<29} {m['description']}{_mark(m)}" for m in d["measurements"]]
    out.append("\nT_r readings (--tr-reading): the paper prints T_r twice")
    out += [f"  {r['name']:<29} T_r = {r['T_r']:g} s{_mark(r)}" for r in d["tr_readings"]]
    out.append("\nmodel options (Python API: ClosedLoop(..., lag=, convention=, e_dynamics=)):")
    out += [f"  {k:<29} {', '.join(v['choices'])} (default {v['default']})" for k, v in d["model_options"].items()]
    out.append("\nintegrators (--method): " + ", ".join(m["name"] + _mark(m) for m in d["methods"]))
    lim = d["limits"]
    out.append(f"default actuator limits (--limits): u_f in [{lim['uf_min']:g}, {lim['uf_max']:.4g}] pu, "
               f"B_L in [{lim['bl_min']:g}, {lim['bl_max']:g}] pu")
    out.append("\nplant parameters (--set NAME=VALUE; paper values at the default reading):")
    out += [f"  {p['name']:<29} {p['value']:g} {p['unit']}" for p in d["parameters"]]
    return "\n".join(out)


def run(args) -> int:
    """Print the lists (JSON with ``--json``); returns 0."""
    O.check_outputs(args.json)
    user = ()
    if args.controller is not None:  # only then the controllers' modules (and SymPy) are imported
        from ..controllers.plugins import is_user_controller
        user = tuple(n for n in O.controller_names(args.controller) if is_user_controller(n))
    d = collect(user)
    if args.json is not None:
        O.emit(args.json, json.dumps(d, indent=1))
    if O.wants_text(args.json):
        print(_text(d))
    return 0
