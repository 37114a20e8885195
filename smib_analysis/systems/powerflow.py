"""Bus admittance matrix and Newton power flow of a :class:`~smib_analysis.systems.kundur_data.CaseData`.

Branches follow ANDES's ``Line`` model exactly: series admittance ``y = u/((r + 1e-8) + j(x + 1e-8))``
(ANDES adds :data:`ANDES_LINE_EPS` to ``r`` and ``x``), shunts ``g_h + j b_h = (g1 + g/2) + j(b1 + b/2)`` and
``g_k + j b_k = (g2 + g/2) + j(b2 + b/2)`` at the two ends, off-nominal tap ``t`` and phase ``phi`` on the
``bus1`` side: ``Y11 = (y + y_h)/t^2``, ``Y12 = -y e^{j phi}/t``, ``Y21 = -y e^{-j phi}/t``, ``Y22 = y + y_k``.

The power flow is the full Newton-Raphson method in polar coordinates (MATPOWER's complex
derivatives ``dS/dtheta``, ``dS/d|V|``): the slack bus holds ``|V|`` and ``theta`` (the case's
``a0 = 0.5703`` rad, so every angle is referenced as the case references it), PV buses hold ``P``
and ``|V|``, PQ buses (every bus without a generator) ``P`` and ``Q`` of the loads, constant power.
No reactive limits are enforced (ANDES's default, ``PV.config.pv2pq = 0``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SmibInputError

__all__ = ["ANDES_LINE_EPS", "PowerFlowResult", "branch_admittances", "bus_admittance", "newton_power_flow"]

#: ANDES ``Line.yhk = u/((r + 1e-8) + 1j*(x + 1e-8))``: the same regularisation here (pu)
ANDES_LINE_EPS = 1e-8


def branch_admittances(line: dict) -> tuple:
    """``(Y11, Y12, Y21, Y22)`` (pu) of one ANDES ``Line`` row (see the module docstring); zeros if ``u = 0``."""
    u = float(line.get("u", 1.0))
    y = u / ((line["r"] + ANDES_LINE_EPS) + 1j * (line["x"] + ANDES_LINE_EPS))
    yh = u * ((line["g1"] + 0.5 * line["g"]) + 1j * (line["b1"] + 0.5 * line["b"]))
    yk = u * ((line["g2"] + 0.5 * line["g"]) + 1j * (line["b2"] + 0.5 * line["b"]))
    t, phi = line["tap"], line["phi"]
    return (y + yh) / t ** 2, -y * np.exp(1j * phi) / t, -y * np.exp(-1j * phi) / t, y + yk


def bus_admittance(case, out_of_service=()) -> np.ndarray:
    """The bus admittance matrix (pu, 100 MVA), bus order ``case.bus_ids``.

    Parameters
    ----------
    case : CaseData
    out_of_service : iterable of str
        Line ``idx`` names to leave out (a tripped circuit).
    """
    n = len(case.bus_ids)
    Y = np.zeros((n, n), complex)
    names = {ln["idx"] for ln in case.lines}
    for name in out_of_service:
        if name not in names:
            raise SmibInputError("line", name, "a line of the case: one of " + ", ".join(sorted(names)))
    for ln in case.lines:
        if ln["idx"] in out_of_service:
            continue
        i, k = case.bus_index(ln["bus1"]), case.bus_index(ln["bus2"])
        y11, y12, y21, y22 = branch_admittances(ln)
        Y[i, i] += y11
        Y[i, k] += y12
        Y[k, i] += y21
        Y[k, k] += y22
    return Y


@dataclass(frozen=True)
class PowerFlowResult:
    """A converged power flow.

    Attributes
    ----------
    bus_ids : tuple of int
    v : ndarray (n_bus,) voltage magnitude (pu)
    theta : ndarray (n_bus,) voltage angle (rad, the case's reference: slack at its ``a0``)
    p, q : ndarray (n_bus,) net injections (pu on 100 MVA; generation minus load)
    p_gen, q_gen : ndarray (n_gen,) each machine's output (pu on 100 MVA), machine order of ``case.gen_bus``
    iterations : int
    mismatch : float
        Largest absolute power mismatch at the solution (pu).
    """

    bus_ids: tuple
    v: np.ndarray
    theta: np.ndarray
    p: np.ndarray
    q: np.ndarray
    p_gen: np.ndarray
    q_gen: np.ndarray
    iterations: int
    mismatch: float

    @property
    def phasors(self) -> np.ndarray:
        """Complex bus voltages ``v e^{j theta}`` (pu)."""
        return self.v * np.exp(1j * self.theta)

    def as_dict(self) -> dict:
        """JSON-friendly: ``{"buses": {idx: {"v": pu, "theta": rad}}, "iterations", "mismatch"}``."""
        return {"buses": {str(b): {"v": float(v), "theta": float(a)} for b, v, a in zip(self.bus_ids, self.v,
                                                                                      self.theta)},
                "iterations": self.iterations, "mismatch": self.mismatch}


def newton_power_flow(case, tol: float = 1e-12, max_iter: int = 20, out_of_service=()) -> PowerFlowResult:
    """Solve the case's power flow by Newton-Raphson.

    Parameters
    ----------
    case : CaseData
    tol : float
        Stop when the largest mismatch (pu) is below ``tol``.
    max_iter : int
    out_of_service : iterable of str
        Lines left out.

    Returns
    -------
    PowerFlowResult

    Raises
    ------
    RuntimeError
        No convergence within ``max_iter`` iterations (a bug or an infeasible case, not a user input).
    """
    Y = bus_admittance(case, out_of_service)
    n = len(case.bus_ids)
    slack = case.bus_index(case.slack_bus)
    pv = [case.bus_index(b) for b in case.pv_bus]
    pq = [i for i in range(n) if i != slack and i not in pv]
    p_spec = np.zeros(n)
    q_spec = np.zeros(n)
    for b, p in zip(case.pv_bus, case.pv_p):
        p_spec[case.bus_index(b)] += p
    for b, p, q in zip(case.load_bus, case.load_p, case.load_q):
        p_spec[case.bus_index(b)] -= p
        q_spec[case.bus_index(b)] -= q
    v = np.array(case.v_set, float)
    a = np.array(case.a_set, float)
    v[slack], a[slack] = case.slack_v, case.slack_a
    for b, vs in zip(case.pv_bus, case.pv_v):
        v[case.bus_index(b)] = vs
    pvpq = pv + pq
    for it in range(max_iter + 1):
        V = v * np.exp(1j * a)
        S = V * np.conj(Y @ V)
        mis = np.concatenate([S.real[pvpq] - p_spec[pvpq], S.imag[pq] - q_spec[pq]])
        err = float(np.max(np.abs(mis)))
        if err < tol:
            break
        if it == max_iter:
            raise RuntimeError(f"power flow did not converge in {max_iter} iterations (mismatch {err:.3g} pu)")
        Ibus = Y @ V
        dS_da = 1j * np.diag(V) @ np.conj(np.diag(Ibus) - Y @ np.diag(V))
        dS_dv = np.diag(V) @ np.conj(Y @ np.diag(V / v)) + np.diag(np.conj(Ibus) * V / v)
        J = np.block([[dS_da.real[np.ix_(pvpq, pvpq)], dS_dv.real[np.ix_(pvpq, pq)]],
                      [dS_da.imag[np.ix_(pq, pvpq)], dS_dv.imag[np.ix_(pq, pq)]]])
        dx = np.linalg.solve(J, -mis)
        a[pvpq] += dx[:len(pvpq)]
        v[pq] += dx[len(pvpq):]
    load_p = np.zeros(n)
    load_q = np.zeros(n)
    for b, p, q in zip(case.load_bus, case.load_p, case.load_q):
        load_p[case.bus_index(b)] += p
        load_q[case.bus_index(b)] += q
    gi = [case.bus_index(b) for b in case.gen_bus]
    return PowerFlowResult(case.bus_ids, v, a, S.real.copy(), S.imag.copy(), S.real[gi] + load_p[gi],
                           S.imag[gi] + load_q[gi], it, err)
