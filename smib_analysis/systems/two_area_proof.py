"""The Lyapunov argument of (11)-(17) attempted on the two-area system under the decentralised law (16).

Candidate: ``V = sum_i V3_i``, each machine's (11) in its local variables (:mod:`.two_area_control`):
``V3_i = |z_i|^2/2``, ``z_i = (x1_i, c1 x1_i + x2_i, P_i, Q_i)`` with ``P_i, Q_i`` of (12) (rad/s^2).

**Symbolic separation** (:func:`rate_decomposition`): on a machine whose plant is (6) plus interconnection
terms, ``dx1/dt = x2 + D1``, ``dx3/dt = f3 + g31 v1 + D3``, ``dx4/dt = f4 + g41 v1 + g42 U + D4``
(``D1``: the reference's motion, rad/s; ``D3``, ``D4``: what the other machines' angles and EMFs add to
the rates of ``P_e,i``, ``P_svc,i``, pu/s), with ``v1`` the first row of (16) and ``U`` the SVC input the
machine actually gets (``u_r/T_r``), SymPy finds exactly

``dV3_i/dt = (17)_i + D1 (x1 + c1 (c1 x1 + x2) + (c1 + 1)(P + Q)/2) - (P D3 + Q D4)/M
+ Q g42 (v2 - U)/M``,

``v2`` the second row of (16): the last term vanishes only for the SVC's machine (``U = v2``); for every
other machine it is the **unmatched SVC term** (one SVC cannot cancel four machines' ``Q``).

**On the case** (:func:`local_quadratic`): near ``x_e``, ``V ~ dx' Z'Z dx/2`` and
``dV/dt ~ dx' S dx`` with ``S = sym(Z'Z A)`` (``Z = dz/dx``, ``A`` the closed-loop Jacobian), and the
(17) part is ``-dx' Z' L Z dx`` (``L = diag(c1, 1, c2, c3)`` per machine); ``C = S + Z' L Z`` is the
coupling (interconnection and unmatched SVC terms).  On the complement of the angle-reference direction
(the kernel of ``Z``): ``dV/dt`` is negative definite iff ``lambda_max(S) < 0``; a **sufficient
condition** is ``||C||_2 < lambda_min(Z' L Z)`` (the coupling smaller than the decay (17) guarantees).
:func:`sampled_rate` evaluates ``dV/dt`` on a documented sample around ``x_e`` and shows the worst point.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
import sympy as sp

from .. import symbols as S
from ..checks.record import CONSISTENT, INCONSISTENT, CheckRecord
from ..controllers.backstepping_like import BacksteppingLike, BacksteppingLikeGains, pq
from ..controllers.base import generic_model
from . import two_area_control as TC
from . import two_area_model as TM

__all__ = ["rate_decomposition", "LyapunovStudy", "proof_records", "SAMPLE"]

#: the sample of :func:`LyapunovStudy.sampled_rate`: points, seed, half-widths of the uniform box around
#: x_e (delta rad, omega rad/s, E pu, B_L pu); the common angle is removed from every point
SAMPLE = {"points": 400, "seed": 1, "delta": 0.1, "omega": 0.5, "E": 0.05, "B_L": 0.05}
_CODEGEN_FORMAT = 2
CONTROLLER = "decentralised_16"


def rate_decomposition() -> dict:
    """The exact decomposition of ``dV3_i/dt`` (module docstring), checked by SymPy.

    Returns
    -------
    dict
        ``"terms"``: ``{"(17)", "reference motion", "interconnection", "unmatched SVC"}`` -> expression;
        ``"residual"``: ``dV3/dt`` minus their sum (SymPy's exact zero: ``0``).
    """
    D1, D3, D4, U = sp.symbols("D1 D3 D4 U", real=True)
    ctl = BacksteppingLike()
    c1, c2, c3 = BacksteppingLikeGains.symbols()
    f, g = generic_model()
    v = ctl.law_from(f, g)
    V = ctl.lyapunov()
    P, Q = pq()
    fd = sp.Matrix(f) + sp.Matrix([D1, 0, D3, D4])
    xdot = fd + sp.Matrix(g) * sp.Matrix([v[0], U])
    rate = sum(sp.diff(V, xi) * xdot[k] for k, xi in enumerate(S.X))
    terms = {"(17)": ctl.lyapunov_rate_claim(),
             "reference motion": D1 * (S.x1 + c1 * (c1 * S.x1 + S.x2) + (c1 + 1) * (P + Q) / 2),
             "interconnection": -(P * D3 + Q * D4) / S.M,
             "unmatched SVC": Q * g[3, 1] * (v[1] - U) / S.M}
    residual = sp.simplify(sp.expand(rate - sum(terms.values())))
    return {"terms": terms, "residual": residual}


def _z(n: int, law: TC.DecentralisedLaw16):
    """``z = (z_1, ..., z_n)`` (4 n expressions) in the states, params, extra of the law."""
    from .. import symbols as S_
    y, ls = TM.symbols_for(n), TC.law_symbols(n)
    net = TM.network_equations(n, law.system.convention)
    thetas = TC.reference_angles(n, law.reference, law.ref_machine - 1)
    speeds = TC.local_speeds(n, law.reference, law.ref_machine - 1, law.speed)
    c_sym = BacksteppingLikeGains.symbols()
    P, Q = pq()
    out = []
    for i in range(n):
        lm = TC.local_model(n, i, law.system.convention)
        x3 = lm["P3"].xreplace({lm["theta"]: thetas[i]})
        P_E = net["P_E"][i] if law.signals == TC.NETWORK else lm["P"].xreplace({lm["theta"]: thetas[i]})
        sub = {S_.x1: thetas[i] - ls.theta_e[i], S_.x2: speeds[i], S_.x3: x3, S_.x4: P_E - x3,
               S_.M: y.M[i], S_.D: y.D[i], S_.P_m: y.P_m[i], **dict(zip(c_sym, ls.gains[3 * i:3 * i + 3]))}
        c1 = ls.gains[3 * i]
        out += [sub[S_.x1], c1 * sub[S_.x1] + sub[S_.x2], P.xreplace(sub), Q.xreplace(sub)]
    return sp.ImmutableMatrix(out)


class LyapunovStudy:
    """``V = sum V3_i`` on the case under a :class:`.two_area_control.DecentralisedLaw16` (numeric)."""

    def __init__(self, law: TC.DecentralisedLaw16):
        self.law = law
        self.system = law.system

    @cached_property
    def kernel(self):
        from ..codegen import compiled_module
        s, law = self.system, self.law
        n, y, ls = s.n, s.symbols, TC.law_symbols(s.n)
        key = {"system": "two-area", "what": "V3 z", "n": n, "reference": law.reference, "ref": law.ref_machine,
               "measurement": law.measurement, "signals": law.signals, "speed": law.speed, "convention": s.convention,
               "format": _CODEGEN_FORMAT}

        def build():
            z = _z(n, law)
            groups = (y.states, y.params, ls.extra)
            return {"z": (z, groups), "z_jac": (z.jacobian(sp.Matrix(y.states)), groups)}, {}
        return compiled_module(key, build, "math")

    def z(self, x) -> np.ndarray:
        return np.asarray(self.kernel.z(x, self.law.params, self.law.extra), float)

    def z_jac(self, x) -> np.ndarray:
        n = len(x)
        return np.asarray(self.kernel.z_jac(x, self.law.params, self.law.extra), float).reshape(-1, n)

    def _decay(self) -> np.ndarray:
        return np.concatenate([[g.c1, 1.0, g.c2, g.c3] for g in self.law.gains])

    def rate(self, x) -> tuple:
        """``(V, dV/dt, (17) part)`` at ``x`` (V in rad^2/s^4-like units of (11); rates per s)."""
        z = self.z(x)
        zdot = self.z_jac(x) @ self.law.rhs(x)
        return 0.5 * z @ z, float(z @ zdot), float(-(self._decay() * z ** 2).sum())

    def local_quadratic(self) -> dict:
        """The quadratic forms at ``x_e`` on the complement of ``ker Z`` (module docstring).

        Returns
        -------
        dict
            ``"lambda_max_rate"`` (largest eigenvalue of ``S``), ``"lambda_min_decay"`` (of ``Z'LZ``),
            ``"coupling_norm"`` (``||C||_2``), ``"V_min_eig"`` (of ``Z'Z``), ``"kernel_dim"``,
            ``"worst_direction"`` (the unit state direction of ``lambda_max(S)``).
        """
        x = self.system.equilibrium["x"]
        Z = self.z_jac(x)
        A = self.law.jacobian(x)
        _, sv, vt = np.linalg.svd(Z)
        rank = int((sv > 1e-9 * sv[0]).sum())
        T = vt[:rank].T  # orthonormal basis of the complement of ker Z
        ZZ = Z.T @ Z
        Sm = 0.5 * (ZZ @ A + A.T @ ZZ)
        Lm = Z.T @ (self._decay()[:, None] * Z)
        Cm = Sm + Lm
        red = lambda M: T.T @ M @ T  # noqa: E731
        w, vec = np.linalg.eigh(red(Sm))
        return {"lambda_max_rate": float(w[-1]), "lambda_min_decay": float(np.linalg.eigvalsh(red(Lm))[0]),
                "coupling_norm": float(np.linalg.norm(red(Cm), 2)),
                "V_min_eig": float(np.linalg.eigvalsh(red(ZZ))[0]), "kernel_dim": len(x) - rank,
                "worst_direction": (T @ vec[:, -1]).tolist()}

    def sampled_rate(self, sample=None) -> dict:
        """``dV/dt`` on :data:`SAMPLE` around ``x_e``: the largest ``(dV/dt)/V`` (1/s) and its point."""
        sm = dict(SAMPLE, **(sample or {}))
        s, n = self.system, self.system.n
        x0 = np.asarray(s.equilibrium["x"], float)
        rng = np.random.default_rng(sm["seed"])
        half = np.concatenate([[sm["delta"]] * n, [sm["omega"]] * n, [sm["E"]] * n, [sm["B_L"]]])
        worst, pos = None, 0
        for _ in range(int(sm["points"])):
            dx = rng.uniform(-1, 1, len(x0)) * half
            dx[:n] -= dx[:n].mean()
            V, rate, r17 = self.rate(x0 + dx)
            pos += rate > 0
            if worst is None or rate / V > worst[0]:
                worst = (rate / V, dx, rate, r17)
        return {"points": int(sm["points"]), "positive": int(pos), "worst_ratio": float(worst[0]),
                "worst_dx": worst[1].tolist(), "worst_rate": worst[2], "worst_rate_17": worst[3], "sample": sm}


def proof_records(law: TC.DecentralisedLaw16, sample=None) -> list:
    """Check records of the composite argument (:class:`smib_analysis.checks.record.CheckRecord`)."""
    dec = rate_decomposition()
    out = [CheckRecord("(17)", "dV3_i/dt = (17)_i + reference-motion + interconnection + unmatched-SVC terms "
                               "(machine i on (6) plus interconnection rates D1, D3, D4; SVC input U)",
                       sum(dec["terms"].values()), dec["residual"],
                       CONSISTENT if dec["residual"] == 0 else INCONSISTENT,
                       note="; ".join(f"{k}: {v}" for k, v in dec["terms"].items() if k != "(17)"),
                       controller=CONTROLLER)]
    st = LyapunovStudy(law)
    q = st.local_quadratic()
    neg = q["lambda_max_rate"] < 0
    label = f"{law.reference}" + (f" {law.ref_machine}" if law.reference == "machine" else "")
    out.append(CheckRecord("(17)", f"composite V = sum V3_i: dV/dt negative definite near x_e (reference {label})",
                           "dV/dt < 0", f"lambda_max(sym(Z'Z A)) = {q['lambda_max_rate']:.4g}",
                           CONSISTENT if neg else INCONSISTENT,
                           note=(f"V > 0 off the angle reference (lambda_min(Z'Z) = {q['V_min_eig']:.3g}, kernel "
                                 f"dim {q['kernel_dim']}); sufficient condition ||C|| < lambda_min(Z'LZ): "
                                 f"{q['coupling_norm']:.4g} vs {q['lambda_min_decay']:.4g} -> "
                                 f"{'met' if q['coupling_norm'] < q['lambda_min_decay'] else 'not met'}"),
                           details=q, controller=CONTROLLER))
    smp = st.sampled_rate(sample)
    out.append(CheckRecord("(17)", f"composite dV/dt < 0 on the sample around x_e (reference {label})",
                           "dV/dt < 0 at every point", f"{smp['positive']} of {smp['points']} points dV/dt > 0",
                           CONSISTENT if smp["positive"] == 0 else INCONSISTENT,
                           note=(f"worst (dV/dt)/V = {smp['worst_ratio']:.4g} 1/s, dV/dt = {smp['worst_rate']:.4g} "
                                 f"where (17) gives {smp['worst_rate_17']:.4g}"),
                           details=smp, controller=CONTROLLER))
    return out
