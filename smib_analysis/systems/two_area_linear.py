"""Linear analysis of the two-area open loop: python-control state space, modes, participation, mode names.

The open loop: constant field voltages ``u_fi`` and mechanical powers ``P_mi``, the SVC input ``u_r``
constant (``B_L`` at ``B_L0``).  :func:`open_loop_statespace` is the exact linearisation at the
equilibrium of :class:`~smib_analysis.systems.two_area.TwoAreaSystem` (compiled symbolic Jacobians):
states ``delta_i`` (rad), ``omega_i`` (rad/s), ``E_i`` (pu), ``B_L`` (pu); inputs ``u_fi``, ``P_mi``,
``u_r`` (pu); outputs ``delta_i`` (rad) and ``omega_dev_i = omega_i - omega_s`` (rad/s).  Without an SVC
(``svc_bus="none"``) the state ``B_L`` (identically 0) and the input ``u_r`` are left out.

Modes (:func:`two_area_modes`) come from :func:`smib_analysis.modal.modal_analysis` (eigenvalues, damping,
participation factors, magnitude convention) and are named by participation:

* the *kind* is the state group of largest total participation: ``electromechanical`` (``delta``,
  ``omega``), ``field`` (``E``), ``SVC`` (``B_L``);
* an oscillatory electromechanical mode is ``inter-area`` when each area holds at least
  :data:`INTER_AREA_SHARE` of its electromechanical participation, otherwise ``local, area k`` (k the area
  holding the most), with the two machines of largest participation named;
* ``|lambda| <`` :data:`ZERO_TOL` is the ``angle reference`` pair: with no infinite bus and ``D = 0`` a common
  shift of every angle and a common speed change are equilibria' directions (a double zero eigenvalue).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["INTER_AREA_SHARE", "ZERO_TOL", "NamedMode", "open_loop_statespace", "two_area_modes"]

#: smallest share of an oscillatory mode's electromechanical participation in each area for ``inter-area``
#: (measured on this case: a local mode has 0.06 in the other area, the inter-area one 0.40 and 0.60)
INTER_AREA_SHARE = 0.2
#: eigenvalues of magnitude below this (1/s) are the angle-reference pair (they come out ~1e-7 by rounding)
ZERO_TOL = 1e-5


@dataclass(frozen=True)
class NamedMode:
    """One mode of the two-area open loop.

    Attributes
    ----------
    name : str
        ``"inter-area"``, ``"local, area 1"``, ``"local, area 2"``, ``"angle reference"``,
        ``"electromechanical, aperiodic"``, ``"field"``, ``"SVC"``.
    kind : str
        ``electromechanical``, ``field`` or ``SVC``.
    eigenvalue : complex (1/s), ``Im >= 0``
    frequency_hz : float (Hz), damped
    zeta : float (-)
    machines : tuple of int
        Machines (1-based) with the largest participation, most first (two for an electromechanical mode).
    area_share : tuple of float
        Share of the electromechanical participation in area 1 and area 2.
    """

    name: str
    kind: str
    eigenvalue: complex
    frequency_hz: float
    zeta: float
    machines: tuple
    area_share: tuple

    def as_dict(self) -> dict:
        return {"name": self.name, "kind": self.kind, "eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag],
                "frequency_hz": self.frequency_hz, "zeta": self.zeta, "machines": list(self.machines),
                "area_share": list(self.area_share)}


def open_loop_statespace(system=None):
    """The exact linearisation of the open loop at its equilibrium, as ``control.StateSpace``.

    Parameters
    ----------
    system : TwoAreaSystem, optional
        Default ``TwoAreaSystem()`` (SVC at bus 8).
    """
    import control

    from .two_area import TwoAreaSystem
    system = TwoAreaSystem() if system is None else system
    A, B = system.jacobians()
    names, inputs = list(system.symbols.state_names), list(system.symbols.input_names)
    if not system.has_svc:  # B_L is identically 0 and u_r absent: the state and the input are not the plant's
        A, B, names, inputs = A[:-1, :-1], B[:-1, :-1], names[:-1], inputs[:-1]
    n = system.n
    C = np.zeros((2 * n, A.shape[0]))
    C[:, :2 * n] = np.eye(2 * n)
    outputs = [f"delta_{i + 1}" for i in range(n)] + [f"omega_dev_{i + 1}" for i in range(n)]
    return control.ss(A, B, C, np.zeros((2 * n, B.shape[1])), states=names,
                      inputs=inputs, outputs=outputs, name="two-area open loop")


def _kind(name: str) -> str:
    return {"delta": "electromechanical", "omega": "electromechanical", "E": "field"}.get(name.split("_")[0], "SVC")


def two_area_modes(system=None):
    """``(ModalResult, tuple of NamedMode)`` of the open loop (see the module docstring)."""
    from ..modal import modal_analysis
    from .two_area import TwoAreaSystem
    system = TwoAreaSystem() if system is None else system
    sys = open_loop_statespace(system)
    res = modal_analysis(sys, states=sys.state_labels)
    n = system.n
    gen_area = [int(system.case.bus_area[system.case.bus_index(b)]) for b in system.case.gen_bus]
    kinds = [_kind(s) for s in res.states]
    named = []
    for m in res.modes:
        col = res.participation[:, m.indices[0]]
        totals = {}
        for k, p in zip(kinds, col):
            totals[k] = totals.get(k, 0.0) + p
        kind = max(totals, key=totals.get)
        per_machine = col[:n] + col[n:2 * n]
        em = per_machine.sum()
        share = tuple(float(sum(per_machine[i] for i in range(n) if gen_area[i] == a) / em) if em > 0 else 0.0
                      for a in (1, 2))
        order = np.argsort(-(per_machine if kind == "electromechanical" else col[2 * n:3 * n]), kind="stable")
        machines = tuple(int(i) + 1 for i in order[:2])
        if abs(m.eigenvalue) < ZERO_TOL:
            name = "angle reference"
        elif kind == "electromechanical" and m.oscillatory:
            name = ("inter-area" if min(share) >= INTER_AREA_SHARE
                    else f"local, area {1 + int(np.argmax(share))}")
        elif kind == "electromechanical":
            name = "electromechanical, aperiodic"
        else:
            name = kind
        if kind == "SVC":
            machines = ()
        named.append(NamedMode(name, kind, m.eigenvalue, m.frequency_hz, m.zeta, machines, share))
    return res, tuple(named)
