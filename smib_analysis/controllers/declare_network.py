"""The class-level part of a user controller declared for a network system (``system = "two-area"``).

A :class:`~smib_analysis.controllers.declare.UserController` whose class sets ``system = "two-area"`` is a
law of Kundur's two-area network, not of the SMIB (the default ``system = "smib"`` leaves every existing
declaration unchanged).  What differs, and is checked here when the class is made or instantiated (each
failure one :class:`~smib_analysis.errors.SmibInputError` line):

* **gains per machine**: every declared gain is one gain per machine, ``gains = {"K_A": 50.0}`` (the same
  default for every machine) or ``{"K_A": (50.0, 50.0, 60.0, 60.0)}`` (exactly one value per machine,
  :data:`smib_analysis.choices.SYSTEM_MACHINES`; another count is refused); the gains dataclass has the
  fields ``K_A_1 .. K_A_n`` (:func:`network_gains_type`), and ``d.k.K_A`` is the tuple of their symbols;
* **units**: ``gain_units = {"K_A": "pu/pu"}`` names the unit of every declared gain (required on a network
  system; checked on the SMIB when given);
* **inputs**: ``svc_input = True`` (default): the law returns ``[u_f1, ..., u_fn, u_r]`` (pu, absolute);
  ``False``: ``[u_f1, ..., u_fn]`` and the SVC input stays at its equilibrium ``u_r = 0`` -- the only kind
  allowed on the system without an SVC (``svc_bus="none"``);
* **states**: the physical states of the network (``states`` is not read);
* **no Lyapunov candidate or claimed rate** (the composite argument on the network is the package's own
  record, :mod:`smib_analysis.systems.two_area_proof`): a class that defines ``lyapunov_candidate`` or
  ``rate_claim`` is refused.

The law itself (its free symbols, its count, that it holds ``x_e``) is checked where the network's model
is, one floor up: :mod:`smib_analysis.systems.two_area_user`, when the law is made for a system (before any
work: :meth:`smib_analysis.spec.LoopSpec.build`, the commands).
"""

from __future__ import annotations

import dataclasses
import math

from ..choices import SYSTEM_MACHINES
from ..errors import SmibInputError

__all__ = ["DEFAULT_SYSTEM", "network_gains_type", "check_network_class", "check_gain_units", "machine_gain_names"]

#: the system a declaration is for when it says nothing (the SMIB: existing user files are unchanged)
DEFAULT_SYSTEM = next(iter(SYSTEM_MACHINES))


def _positive(where, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise SmibInputError(where, value, "a positive finite number")
    return float(value)


def machine_gain_names(name: str, n: int) -> tuple:
    """``("K_A_1", ..., "K_A_n")``: the per-machine fields of the declared gain ``name``."""
    return tuple(f"{name}_{i}" for i in range(1, n + 1))


def network_gains_type(cls, base, check_name) -> type:
    """The frozen gains dataclass of a network declaration (fields ``NAME_1 .. NAME_n``, see the module docstring).

    ``base`` is the :class:`~smib_analysis.controllers.base.Gains` base class, ``check_name(where, name)`` the
    declaration's check of a gain name (identifier, not a model symbol).
    """
    system = cls.system
    n = SYSTEM_MACHINES[system]
    table = getattr(cls, "gains", {}) or {}
    where = f"controller class {cls.__qualname__}: gains"
    if not isinstance(table, dict):
        raise SmibInputError(where, table, "a dict {name: default value, or one value per machine}")
    fields = []
    for name, value in table.items():
        check_name(where, name)
        values = value if isinstance(value, (tuple, list)) else (value,) * n
        if len(values) != n:
            raise SmibInputError(f"{where}[{name!r}]", f"{len(values)} values", f"one value per machine of "
                                 f"system {system!r}: {n} (or one number for every machine)")
        for field_name, v in zip(machine_gain_names(name, n), values):
            fields.append((field_name, float, dataclasses.field(default=_positive(f"{where}[{name!r}]", v))))
    gt = dataclasses.make_dataclass(f"{cls.__name__}Gains", fields, bases=(base,), frozen=True)
    gt.__module__, gt.__qualname__ = cls.__module__, f"{cls.__name__}Gains"
    gt.__doc__ = (f"Gains of {cls.__qualname__}, one per machine of system {system!r} (positive; units "
                  + (", ".join(f"{k} {u}" for k, u in (cls.gain_units or {}).items()) or "none declared") + ").")
    return gt


def check_gain_units(cls, required: bool) -> None:
    """``gain_units``: a dict naming every declared gain's unit (a one-line text of at most 20 characters)."""
    units = getattr(cls, "gain_units", None)
    where = f"controller class {cls.__qualname__}: gain_units"
    gains = dict(getattr(cls, "gains", {}) or {})
    if units is None:
        if required and gains:
            raise SmibInputError(where, None, "a dict {gain name: unit} for every declared gain, e.g. "
                                              "{'K_A': 'pu/pu'} (required on a network system)")
        return
    if not isinstance(units, dict):
        raise SmibInputError(where, units, "a dict {gain name: unit}, e.g. {'K_A': 'pu/pu'}")
    for name in gains:
        u = units.get(name)
        if not isinstance(u, str) or not u.strip() or len(u) > 20 or "\n" in u:
            raise SmibInputError(f"{where}[{name!r}]", u, "a one-line unit of at most 20 characters, e.g. 'pu/pu', "
                                                          "'1/s', 'pu s/rad'")
    extra = sorted(set(units) - set(gains))
    if extra:
        raise SmibInputError(where, extra[0], "units only of declared gains: " + (", ".join(gains) or "none"))


def check_network_class(cls, base) -> None:
    """The class attributes of a network declaration (module docstring); ``base`` is ``UserController``."""
    where = f"controller class {cls.__qualname__}"
    if not isinstance(cls.svc_input, bool):
        raise SmibInputError(f"{where}: svc_input", cls.svc_input, "True (the law sets u_r too) or False")
    for hook in ("lyapunov_candidate", "rate_claim"):
        if getattr(cls, hook) is not getattr(base, hook):
            raise SmibInputError(f"{where}: {hook}", "defined", f"none on system {cls.system!r} (a Lyapunov "
                                 "candidate is studied on the SMIB only)")
    check_gain_units(cls, required=True)
