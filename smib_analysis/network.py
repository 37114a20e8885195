"""Network stages seen by the generator and the SVC: pre-fault, fault, line open, reclosed.

The paper's Figure 2: the generator EMF ``E/delta`` behind ``X_1 = X'_d + X_T``
feeds the SVC bus; from the SVC bus two identical parallel lines go to the
infinite bus ``V_inf/0``.  ``X_L = 0.2`` pu of Section 4 is the two lines
together, so each line is ``X_line = 2 X_L = 0.4`` pu.

In every stage the passive network between the SVC bus and the infinite bus
is replaced by its Thevenin equivalent seen from the SVC bus, a source
``V_th/0`` behind ``j X_th`` (purely reactive network, so ``V_th`` is real and in
phase with ``V_inf``).  The plant is then the same model (1), (2) with
``X_L -> X_th`` and ``V_inf -> V_th``:

* ``P_E = E V_th sin(delta) / (X_1 + X_th - X_1 X_th B_sh)``, ``B_sh = B_L - B_C``
  (the printed SVC convention of :mod:`smib_analysis.model`);
* the paper-form ``dE/dt`` with ``X'_dSigma = X_1 + X_th``, ``X_dSigma = X_d + X_T + X_th``
  and ``V_th`` uses ``I_d = (E - V_th cos delta)/(X_1 + X_th)``, the d-axis current
  of that stage without the SVC (exact for the stage network).

Stages (:data:`STAGES`):

``"prefault"``, ``"reclosed"``
    both lines in service: ``V_th = V_inf``, ``X_th = X_L``.
``"fault"``
    a three-phase fault through ``X_f >= 0`` (pu) at the fraction ``lambda`` of one line
    measured from the SVC bus (the paper: ``lambda = 0.5``, ``X_f = 0``).  ``lambda = 0``
    bolted grounds the SVC bus (``V_th = 0``, ``X_th = 0``, so ``P_E = 0``); a fault at
    ``lambda = 1`` is at the infinite bus, which an ideal source rides through, so the
    stage equals the pre-fault network.
``"line_open"``
    the faulted line's breakers open: ``V_th = V_inf``, ``X_th = X_line = 2 X_L``.

The equivalents are computed by nodal analysis (numpy, :func:`thevenin`), not
typed in.  "Measured" powers of a stage (what a measurement of the actual
network would give; computed by :class:`smib_analysis.closedloop.ClosedLoop` from the
model's expressions at the stage's parameter vector, :func:`stage_parameter_vector`):

* ``P_e`` := the power the generator would deliver with zero net SVC
  susceptance in the actual stage network, ``E V_th sin(delta)/(X_1 + X_th)``;
* ``P_svc`` := ``P_E - P_e``, the part of ``P_E`` due to the SVC.

In the pre-fault stage these are exactly ``x3``, ``x4`` of (2).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .errors import SmibInputError, check_real
from .parameters import PARAMETER_FIELDS, parameter_vector

_I_XL, _I_V, _I_PM = (PARAMETER_FIELDS.index(f) for f in ("X_L", "V_inf", "P_m"))

__all__ = [
    "Stage", "STAGES", "stage", "prefault", "fault", "line_open", "reclosed",
    "thevenin", "line_reactance", "stage_parameter_vector",
]


@dataclass(frozen=True)
class Stage:
    """A network stage reduced to its Thevenin equivalent at the SVC bus.

    Attributes
    ----------
    name : str
        One of :data:`STAGES`.
    V_th : float
        Thevenin (open-circuit) voltage at the SVC bus (pu), real, ``>= 0``.
    X_th : float
        Thevenin reactance seen from the SVC bus toward the infinite bus (pu), ``>= 0``.
    location : float or None
        Fault location ``lambda`` (fraction of the line from the SVC bus) for ``"fault"``.
    reactance : float or None
        Fault reactance ``X_f`` (pu) for ``"fault"``.
    """

    name: str
    V_th: float
    X_th: float
    location: float | None = None
    reactance: float | None = None


def line_reactance(params) -> float:
    """Reactance of ONE of the two identical parallel lines, ``2 X_L`` (pu)."""
    return 2.0 * params.X_L


def thevenin(branches, V_inf: float, port: str = "m") -> tuple[float, float]:
    """Thevenin equivalent of a reactive network seen from ``port`` (nodal analysis).

    Parameters
    ----------
    branches : iterable of (str, str, float)
        ``(bus_a, bus_b, X)`` series reactances (pu) between named buses.  The bus
        ``"inf"`` is the infinite bus (voltage ``V_inf/0``), ``"gnd"`` the reference.
        Branches with ``X = 0`` merge their buses.
    V_inf : float
        Infinite-bus voltage (pu).
    port : str
        The bus seen (default ``"m"``, the SVC bus).

    Returns
    -------
    (V_th, X_th) : tuple of float
        Open-circuit voltage (pu, real) and Thevenin reactance (pu) at ``port``.
    """
    parent: dict[str, str] = {}

    def find(b):
        parent.setdefault(b, b)
        while parent[b] != b:
            b = parent[b]
        return b

    series = []
    for a, b, x in branches:
        ra, rb = find(a), find(b)
        if x == 0.0:
            if {ra, rb} == {find("inf"), find("gnd")}:
                raise ValueError("the infinite bus is short-circuited to ground")
            if ra != rb:  # keep "gnd" / "inf" as representatives
                keep, drop = (ra, rb) if ra in ("gnd", "inf") else (rb, ra)
                parent[drop] = keep
        else:
            series.append((a, b, x))
    root = find(port)
    if root == find("gnd"):
        return 0.0, 0.0
    if root == find("inf"):
        return float(V_inf), 0.0
    known = {find("gnd"): 0.0, find("inf"): complex(V_inf)}
    unknown = sorted({find(b) for a, b2, _ in series for b in (a, b2)} - set(known))
    idx = {b: i for i, b in enumerate(unknown)}
    n = len(unknown)
    Y = np.zeros((n, n), dtype=complex)
    inj = np.zeros(n, dtype=complex)
    for a, b, x in series:
        ra, rb = find(a), find(b)
        if ra == rb:
            continue
        y = 1.0 / (1j * x)
        for r, s in ((ra, rb), (rb, ra)):
            if r in idx:
                Y[idx[r], idx[r]] += y
                if s in idx:
                    Y[idx[r], idx[s]] -= y
                else:
                    inj[idx[r]] += y * known[s]
    Z = np.linalg.inv(Y)
    v_open = Z @ inj
    k = idx[root]
    return float(v_open[k].real), float(Z[k, k].imag)


def _equivalent(name, params, branches, **extra) -> Stage:
    v, x = thevenin(branches, params.V_inf)
    return Stage(name=name, V_th=v, X_th=x, **extra)


@lru_cache(maxsize=4096)
def prefault(params) -> Stage:
    """Both lines in service: ``V_th = V_inf``, ``X_th = X_L`` (pu)."""
    xl = line_reactance(params)
    return _equivalent("prefault", params, [("m", "inf", xl), ("m", "inf", xl)])


@lru_cache(maxsize=4096)
def reclosed(params) -> Stage:
    """The faulted line reclosed without the fault: the pre-fault network."""
    xl = line_reactance(params)
    return _equivalent("reclosed", params, [("m", "inf", xl), ("m", "inf", xl)])


@lru_cache(maxsize=4096)
def line_open(params) -> Stage:
    """The faulted line open: one line left, ``V_th = V_inf``, ``X_th = 2 X_L`` (pu)."""
    return _equivalent("line_open", params, [("m", "inf", line_reactance(params))])


@lru_cache(maxsize=4096)
def fault(params, location: float = 0.5, reactance: float = 0.0) -> Stage:
    """Three-phase fault through ``reactance`` at ``location`` along one line.

    Parameters
    ----------
    params : PlantParameters
    location : float
        ``lambda`` in ``[0, 1]``: fraction of the faulted line from the SVC bus.
    reactance : float
        Fault reactance ``X_f >= 0`` (pu); 0 is a bolted fault.
    """
    lam = check_real("location", location, lo=0.0, hi=1.0, lo_open=False, hi_open=False)
    xf = check_real("reactance", reactance, lo=0.0, lo_open=False)
    xl = line_reactance(params)
    branches = [("m", "inf", xl), ("m", "F", lam * xl), ("F", "inf", (1.0 - lam) * xl)]
    if lam < 1.0:  # a fault at the infinite bus itself does not change it (ideal source)
        branches.append(("F", "gnd", xf))
    return _equivalent("fault", params, branches, location=lam, reactance=xf)


#: stage name -> builder ``fn(params, **options) -> Stage``
STAGES = {"prefault": prefault, "fault": fault, "line_open": line_open, "reclosed": reclosed}


def stage(name: str, params, **options) -> Stage:
    """Build the stage ``name`` of :data:`STAGES` for ``params`` (options: ``location``, ``reactance`` for ``"fault"``)."""
    if name not in STAGES:
        raise SmibInputError("stage", name, "one of " + ", ".join(map(repr, STAGES)))
    return STAGES[name](params, **options)


def stage_parameter_vector(params, st: Stage, P_m: float | None = None) -> tuple[float, ...]:
    """:data:`~smib_analysis.symbols.PARAM_ORDER` values with ``X_L -> X_th``, ``V_inf -> V_th`` (and ``P_m``).

    This bypasses :class:`PlantParameters` validation on purpose: ``X_th`` and
    ``V_th`` may be 0 in a bolted fault at the SVC bus.
    """
    vec = list(parameter_vector(params))
    vec[_I_XL] = st.X_th
    vec[_I_V] = st.V_th
    if P_m is not None:
        vec[_I_PM] = float(P_m)
    return tuple(vec)
