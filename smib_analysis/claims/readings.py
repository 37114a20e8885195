"""Named readings of what the paper leaves open, and the variants the claims are judged on.

A *reading* is one value of one named ambiguity (an **axis**, :data:`AXIS_ORDER`):

``tr_reading``
    which printed ``T_r`` (:data:`smib_analysis.parameters.TR_READINGS`: 0.2 s or 0.02 s);
``measurement``
    what the controller receives (:data:`smib_analysis.closedloop.MEASUREMENTS`);
``limits``
    ``"off"`` (the paper has none) or ``"on"`` (the report's actuator limits);
``lag``, ``convention``, ``e_dynamics``
    the model options of :mod:`smib_analysis.model` (sign of the SVC lag, SVC sign
    convention, the d-axis current in ``dE/dt``).

A **variant** (:class:`Reading`) is one point of the product of the axes: one value on
each.  The report simulates every variant and judges every claim on each
(:func:`smib_analysis.claims.evaluate_claims`).  The registries are read lazily (the
model's registries import SymPy), so importing this module costs nothing.
"""

from __future__ import annotations

import itertools
from dataclasses import asdict, dataclass, fields

from ..choices import (DEFAULT_CONVENTION, DEFAULT_E_DYNAMICS, DEFAULT_LAG, DEFAULT_LIMITS, DEFAULT_MEASUREMENT,
                       DEFAULT_TR_READING)

__all__ = ["Reading", "AXIS_ORDER", "AXIS_LABELS", "axis_choices", "model_defaults", "product", "value_text"]

#: the axes, in the order they are listed, varied and named
AXIS_ORDER = ("tr_reading", "measurement", "limits", "lag", "convention", "e_dynamics")
#: axis -> how the report names it ("depends on <label>")
AXIS_LABELS = {"tr_reading": "T_r reading", "measurement": "measurement model", "limits": "actuator limits",
               "lag": "SVC lag sign", "convention": "SVC sign convention", "e_dynamics": "E dynamics"}
#: the axes shown in every variant's name; the others only where they differ from the model's default
_ALWAYS = ("tr_reading", "measurement", "limits")


def axis_choices(axis: str) -> tuple:
    """The allowed values of ``axis`` (from the owning registry)."""
    from .. import model
    from ..closedloop import MEASUREMENTS
    from ..parameters import TR_READINGS
    reg = {"tr_reading": tuple(TR_READINGS), "measurement": tuple(MEASUREMENTS), "limits": ("off", "on"),
           "lag": tuple(model.LAG_VARIANTS), "convention": tuple(model.SVC_CONVENTIONS),
           "e_dynamics": tuple(model.E_DYNAMICS)}
    return reg[axis]


def model_defaults() -> dict:
    """``{axis: default value}``: the package's defaults (``T_r`` 0.02 s, ``measured``, no limits, ...)."""
    from ..closedloop import DEFAULT_MEASUREMENT
    from ..kernel import ModelOptions
    from ..parameters import DEFAULT_TR_READING
    mo = ModelOptions()
    return {"tr_reading": DEFAULT_TR_READING, "measurement": DEFAULT_MEASUREMENT, "limits": "off",
            "lag": mo.lag, "convention": mo.convention, "e_dynamics": mo.e_dynamics}


def value_text(axis: str, value: str) -> str:
    """Short human text of one reading (``"T_r = 0.2 s"``, ``"measured"``, ``"no limits"``, ...)."""
    if axis == "tr_reading":
        from ..parameters import TR_READINGS
        return f"T_r = {TR_READINGS[value]:g} s"
    if axis == "limits":
        return "no limits" if value == "off" else "actuator limits"
    if axis in ("lag", "convention", "e_dynamics"):
        return f"{AXIS_LABELS[axis]} '{value}'"
    return str(value)


@dataclass(frozen=True)
class Reading:
    """One variant: a value on every axis (see the module docstring).

    Attributes
    ----------
    tr_reading, measurement, limits, lag, convention, e_dynamics : str
        One value of each axis; ``limits`` is ``"off"`` or ``"on"``.
    """

    tr_reading: str = DEFAULT_TR_READING
    measurement: str = DEFAULT_MEASUREMENT
    limits: str = DEFAULT_LIMITS
    lag: str = DEFAULT_LAG
    convention: str = DEFAULT_CONVENTION
    e_dynamics: str = DEFAULT_E_DYNAMICS

    def get(self, axis: str) -> str:
        """The value on ``axis``."""
        return getattr(self, axis)

    def as_dict(self) -> dict:
        """``{axis: value}`` in :data:`AXIS_ORDER`."""
        return asdict(self)

    def _shown(self):
        d = {f.name: f.default for f in fields(self)}
        return [a for a in AXIS_ORDER if a in _ALWAYS or getattr(self, a) != d[a]]

    @property
    def key(self) -> str:
        """A file-safe name, e.g. ``tr-first_measured_lim-off`` (model options only where not the default)."""
        parts = []
        for a in self._shown():
            v = getattr(self, a)
            parts.append({"tr_reading": f"tr-{v}", "measurement": v, "limits": f"lim-{v}"}.get(a, f"{a}-{v}"))
        return "_".join(parts)

    @property
    def label(self) -> str:
        """Human name, e.g. ``T_r = 0.2 s, measured, no limits``."""
        return ", ".join(value_text(a, getattr(self, a)) for a in self._shown())

    def spec(self, controller, limits="default"):
        """The :class:`~smib_analysis.spec.LoopSpec` of ``controller`` under this variant.

        ``limits`` is the bounds of the ``"on"`` reading (``"default"``, a :class:`Limits` or a table of
        its fields, pu); the ``"off"`` reading has none.
        """
        from ..kernel import ModelOptions
        from ..spec import LoopSpec
        return LoopSpec(controller, tr_reading=self.tr_reading, measurement=self.measurement,
                        limits=DEFAULT_LIMITS if self.limits == DEFAULT_LIMITS else limits,
                        options=ModelOptions(self.lag, self.convention, self.e_dynamics))

    @property
    def short(self) -> str:
        """Compact column header, e.g. ``0.2 s / measured / no lim``."""
        from ..parameters import TR_READINGS
        out = [f"{TR_READINGS[self.tr_reading]:g} s", self.measurement, "no lim" if self.limits == "off" else "lim"]
        out += [f"{a}={getattr(self, a)}" for a in self._shown() if a not in _ALWAYS]
        return " / ".join(out)


def product(values: dict) -> list:
    """Every :class:`Reading` of the product of ``{axis: (value, ...)}`` (missing axes: the default).

    The order is that of :data:`AXIS_ORDER`, the first listed value of each axis first, so
    the first reading is the one made of every axis's first value.
    """
    for a in values:
        if a not in AXIS_ORDER:
            raise ValueError(f"unknown axis {a!r}")
    lists = [tuple(values.get(a, (getattr(Reading, a),))) for a in AXIS_ORDER]
    return [Reading(*combo) for combo in itertools.product(*lists)]
