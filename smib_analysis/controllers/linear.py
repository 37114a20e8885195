"""Linear comparison designs (not in the paper): state feedback around ``x_e``.

Every design here is a static law ``v = [u_f/T'_0, u_r/T_r]`` (pu/s) of the
paper states ``x`` (the :class:`~smib_analysis.controllers.base.Controller`
protocol has no internal states) and holds the equilibrium ``x_e = (0, 0, P_m, 0)``
with the equilibrium inputs ``v_e`` solved from ``f(x_e) + g(x_e) v_e = 0``.

``linearised_backstepping_like``
    ``v = v16(x_e) + (dv16/dx)(x_e) (x - x_e)``: the Jacobian linearisation of
    law (16), kept symbolic in the plant parameters (exact, no numbers).
``lqr``
    ``v = v_e - K (x - x_e)``, ``K`` from :func:`control.lqr` on the
    x-coordinate linearisation at the nominal (design) parameters, Bryson weights
    ``Q = diag(1/x_max^2)``, ``R = diag((T'_0/u_f,max)^2, (T_r/u_r,max)^2)``.
``conventional``
    static AVR ``u_f = u_f0 + K_A (V_t0 - V_t(x)) + K_S x2`` (an *ideal* speed
    stabiliser: the washout and lead-lag of a real PSS are dynamic and so are
    omitted) and a proportional SVC voltage regulator
    ``u_r = u_r0 + K_V (V_t0 - V_t(x))``; ``V_t(x)`` is the SVC-bus voltage from
    the network solution written in ``x``.

:meth:`lyapunov` of each is the local quadratic ``(x - x_e)^T P (x - x_e)`` with
``A_cl^T P + P A_cl = -I`` for the x-coordinate linearised closed loop at the
design parameters: a certificate of *local* exponential stability only.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache

import numpy as np

from ..choices import DEFAULT_CONVENTION, DEFAULT_LAG
from .. import model
from .. import symbols as S
from .backstepping_like import BacksteppingLike, BacksteppingLikeGains
from ..optional import LazyModule
from .base import Controller, Gains, design_model

sp = LazyModule("sympy")

__all__ = ["LinearisedBacksteppingLike", "LqrGains", "Lqr", "ConventionalGains", "Conventional",
           "equilibrium_input", "terminal_voltage_x", "plant_x_linearisation"]

_PROVENANCE = "linear comparison design (not in the paper)"


def _xe() -> dict:
    """The equilibrium in the paper states: x1 = x2 = x4 = 0, x3 = P_m."""
    return {S.x1: 0, S.x2: 0, S.x3: S.P_m, S.x4: 0}


def _dx():
    return sp.Matrix([S.x1, S.x2, S.x3 - S.P_m, S.x4])


@lru_cache(maxsize=None)
def equilibrium_input(f, g) -> sp.ImmutableMatrix:
    """``v_e = [u_f0/T'_0, u_r0/T_r]`` (pu/s) solving ``f(x_e) + g(x_e) v_e = 0`` (rows 3, 4 of (3))."""
    ve1 = (-f[2] / g[2, 0]).xreplace(_xe())
    ve2 = ((-f[3] - g[3, 0] * ve1) / g[3, 1]).xreplace(_xe())
    return sp.ImmutableMatrix([sp.simplify(ve1), sp.simplify(ve2)])


@lru_cache(maxsize=None)
def terminal_voltage_x() -> sp.Expr:
    """``V_t(x)`` (pu), the SVC-bus voltage in the paper states.

    The same function of ``x`` under either SVC convention: ``x3`` gives ``E``
    and ``x3 + x4 = P_E`` the net SVC susceptance, which is all ``V_t`` depends on.
    """
    inv = model.inverse_map("printed")
    return model.svc_bus_voltage("printed").xreplace(inv)


def plant_x_linearisation(f, g, params):
    """Open-loop linearisation in the paper states ``x`` at ``x_e`` with input ``v = [u_f/T'_0, u_r/T_r]``.

    Parameters
    ----------
    f, g : sympy matrices
        ``f(x)`` (4x1) and ``g(x)`` (4x2) of (3).
    params : PlantParameters
        Numeric parameters.

    Returns
    -------
    A : ndarray (4, 4), B : ndarray (4, 2), v_e : ndarray (2,)
        ``dx/dt ~ A (x - x_e) + B (v - v_e)``; ``v_e`` (pu/s) holds ``x_e``.
    """
    v = sp.Matrix([S.v1, S.v2])
    rhs = sp.Matrix(f) + sp.Matrix(g) * v
    xe = {S.x1: 0, S.x2: 0, S.x3: S.P_m, S.x4: 0}
    ve1 = -f[2] / g[2, 0]
    ve2 = (-f[3] - g[3, 0] * ve1) / g[3, 1]
    vals = S.parameter_values(params)
    ve = [float(e.xreplace(xe).xreplace(S.DEFINITIONS).xreplace(vals)) for e in (ve1, ve2)]
    at = dict(xe)
    at.update({S.v1: ve[0], S.v2: ve[1]})

    def num(m):
        return np.array(m.xreplace(at).xreplace(S.DEFINITIONS).xreplace(vals), dtype=float)

    return num(rhs.jacobian(sp.Matrix(S.X))), num(sp.Matrix(g)), np.array(ve)



class _LinearDesign(Controller):
    """Shared parts: design parameters and the local Lyapunov function."""

    provenance = _PROVENANCE
    numeric_design = True

    def __init__(self, gains: Gains | None = None, design_parameters=None):
        super().__init__(gains)
        if design_parameters is None:
            from ..parameters import PlantParameters

            design_parameters = PlantParameters.paper()
        self.design_parameters = design_parameters

    def __repr__(self):
        return f"{type(self).__name__}({self.gains!r}, design_parameters={self.design_parameters!r})"

    def closed_loop_x_matrix(self, lag: str = DEFAULT_LAG, convention: str = DEFAULT_CONVENTION) -> np.ndarray:
        """``A_cl = A + B dv/dx`` (1/s) of the x-coordinate linearisation at the design parameters."""
        f, g = design_model(lag, convention)
        A, B, _ = plant_x_linearisation(f, g, self.design_parameters)
        law = self.law(lag, convention)
        vals = S.parameter_values(self.design_parameters)
        vals.update(self.gains.substitution())
        K = np.array(law.jacobian(sp.Matrix(S.X)).xreplace(_xe()).xreplace(S.DEFINITIONS).xreplace(vals),
                     dtype=float)
        return A + B @ K

    def lyapunov(self):
        import control

        A = self.closed_loop_x_matrix()
        P = control.lyap(A.T, np.eye(4))
        P = (P + P.T) / 2
        dx = _dx()
        return sp.expand((dx.T * sp.Matrix(P.tolist()) * dx)[0, 0])


class LinearisedBacksteppingLike(_LinearDesign):
    """Jacobian linearisation of law (16) at ``x_e`` as linear state feedback (gains ``c1..c3`` of (16))."""

    name = "linearised_backstepping_like"
    label = "Linearised (16)"
    gains_type = BacksteppingLikeGains

    def law_from(self, f, g):
        v = sp.Matrix(BacksteppingLike(self.gains).law_from(f, g))
        ve = v.xreplace(_xe())
        K = v.jacobian(sp.Matrix(S.X)).xreplace(_xe())
        return sp.ImmutableMatrix(ve + K * _dx())


@dataclasses.dataclass(frozen=True)
class LqrGains(Gains):
    """Bryson's-rule maxima of the LQR weights.

    ``x1_max`` (rad), ``x2_max`` (rad/s), ``x3_max``, ``x4_max`` (pu): acceptable
    deviations of ``x``; ``uf_max``, ``ur_max`` (pu): acceptable deviations of
    ``u_f`` and ``u_r`` (so ``R`` does not change with ``T'_0``, ``T_r``).
    Defaults: 0.2 rad, 1 rad/s, 0.2 pu, 0.2 pu, 2 pu, 0.3 pu.
    """

    x1_max: float = 0.2
    x2_max: float = 1.0
    x3_max: float = 0.2
    x4_max: float = 0.2
    uf_max: float = 2.0
    ur_max: float = 0.3


class Lqr(_LinearDesign):
    """LQR state feedback on the x-coordinate linearisation at the design parameters.

    Why these weights: Bryson's rule normalises each state and input by an
    acceptable excursion, so the mixed units (rad, rad/s, pu) weigh equally;
    ``u_f`` may move 2 pu (a typical exciter ceiling margin), ``u_r`` 0.3 pu
    (the TCR range around ``B_L0 = 0.3``).
    """

    name = "lqr"
    label = "LQR"
    gains_type = LqrGains

    def weights(self):
        """``(Q, R)`` of the design (units 1/x^2 and s^2/pu^2)."""
        k, p = self.gains, self.design_parameters
        Q = np.diag([1 / k.x1_max ** 2, 1 / k.x2_max ** 2, 1 / k.x3_max ** 2, 1 / k.x4_max ** 2])
        R = np.diag([(p.T_d0 / k.uf_max) ** 2, (p.T_r / k.ur_max) ** 2])
        return Q, R

    def feedback_matrix(self, f, g) -> np.ndarray:
        """``K`` (2x4) of ``v = v_e - K (x - x_e)`` from :func:`control.lqr`."""
        import control

        A, B, _ = plant_x_linearisation(f, g, self.design_parameters)
        K, _, _ = control.lqr(A, B, *self.weights())
        return np.asarray(K, dtype=float)

    def law_from(self, f, g):
        K = sp.Matrix([[sp.Float(float(v), 17) for v in row] for row in self.feedback_matrix(f, g)])
        return sp.ImmutableMatrix(sp.Matrix(equilibrium_input(f, g)) - K * _dx())


@dataclasses.dataclass(frozen=True)
class ConventionalGains(Gains):
    """``K_A`` (pu/pu) AVR gain, ``K_S`` (pu field voltage per rad/s) speed stabiliser, ``K_V`` (pu/pu) SVC gain.

    Defaults 50, 5, 5: a typical static-exciter gain and moderate stabiliser and
    SVC gains that keep the nominal closed loop stable (hand-picked from a small
    grid, not optimised).  With the field lag (about ``T'_0 X'_dSigma/X_dSigma``
    = 1.4 s) a pure speed signal adds mostly synchronising torque, which is why a
    real PSS has lead compensation.
    """

    K_A: float = 50.0
    K_S: float = 5.0
    K_V: float = 5.0


class Conventional(_LinearDesign):
    """Static AVR + ideal speed stabiliser on the field, proportional voltage regulator on the SVC.

    The signs hold for the default SVC convention (``B_sh = B_L - B_C``, so more
    ``B_L`` raises ``V_t``); the lead-lag and washout of a real PSS are omitted
    because the controller protocol is static.
    """

    name = "conventional"
    label = "AVR + PSS + SVC (static)"
    gains_type = ConventionalGains

    def law_from(self, f, g):
        KA, KS, KV = self.gain_symbols
        ve = equilibrium_input(f, g)
        vt = terminal_voltage_x()
        dv = vt.xreplace(_xe()) - vt
        v1 = ve[0] + (KA * dv + KS * S.x2) / S.T0
        v2 = ve[1] + KV * dv / S.T_r
        return sp.ImmutableMatrix([v1, v2])
