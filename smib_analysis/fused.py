"""Fused closed-loop right-hand sides: plant (1) and a controller's law composed symbolically, compiled once.

:mod:`smib_analysis.simulate` evaluates, at every right-hand-side call, a Python
measurement function, the compiled law ``v(x)`` and the compiled plant, with
Python glue between them.  Here the three are composed *symbolically* (SymPy
``xreplace``) into one expression list and handed to
:func:`smib_analysis.codegen.compile_expressions` (``cse=True``), so common
sub-expressions shared by the measurement, the law and the plant (``sin delta``,
``E V sin delta``, the transfer reactance, ...) are computed once, in one call.

Arguments of every generated function (:func:`closed_loop_function`):

``y``
    ``(delta (rad), omega - omega_s (rad/s), E (pu), B_L (pu))`` -- the speed is
    integrated as a deviation, as in :mod:`smib_analysis.simulate`;
``pp``
    the plant's stage parameter vector (:data:`~smib_analysis.symbols.PARAM_ORDER`
    values with ``X_L -> X_th``, ``V_inf -> V_th`` and the segment's ``P_m``,
    :func:`smib_analysis.network.stage_parameter_vector`);
``pc``
    the controller's parameter vector (its nominal values; what
    :data:`smib_analysis.simulate.MEASUREMENTS` passes to the law);
``k``
    the gains (closed loop) or ``(u_f0, u_r0)`` (pu) for the open loop.

The measurement models are those of :data:`smib_analysis.simulate.MEASUREMENTS`:
``measured`` and ``oracle`` build ``x3, x4`` from ``pp`` (the actual stage), ``nominal``
from ``pc`` (the controller's pre-fault network); ``x1 = delta - delta_e`` and
``x2 = omega - omega_s`` use the controller's ``delta_e``, ``omega_s``.  The inputs
applied are ``u_f = T'_0 v1``, ``u_r = T_r v2`` with the controller's ``T'_0``, ``T_r``.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from . import symbols as S

__all__ = ["closed_loop_function", "outputs_function", "MEASUREMENT_SOURCES", "controller_key",
           "OUTPUT_NAMES"]

#: measurement model -> which parameter vector the x3, x4 formulas use ("pp": plant stage, "pc": controller)
MEASUREMENT_SOURCES = {"measured": "pp", "oracle": "pp", "nominal": "pc"}

#: the generated outputs function returns these, in order (pu unless stated; x1 in rad, x2 in rad/s)
OUTPUT_NAMES = ("x1", "x2", "x3", "x4", "u_f", "u_r", "P_E")

_DW = sp.Symbol("omega_dev", real=True)
_Y = (S.delta, _DW, S.E, S.B_L)
_PC = tuple(sp.Symbol("ctrl_" + "".join(ch if ch.isalnum() else "_" for ch in s.name), real=True)
            for s in S.PARAM_ORDER)
_TO_PC = dict(zip(S.PARAM_ORDER, _PC))
_K_OPEN = (sp.Symbol("u_f0", real=True), sp.Symbol("u_r0", real=True))


def controller_key(ctrl) -> tuple:
    """A hashable key naming ``ctrl``'s law (class and repr: gains and design parameters); ``None`` = open loop."""
    return ("open_loop",) if ctrl is None else (type(ctrl).__module__, type(ctrl).__qualname__, repr(ctrl))


_CONTROLLERS: dict = {}


def _remember(ctrl):
    key = controller_key(ctrl)
    _CONTROLLERS.setdefault(key, ctrl)
    return key


def _x_exprs(source: str):
    """The controller's ``x`` (2) as functions of ``y``, ``pp``, ``pc`` (see the module docstring)."""
    src = dict(zip(S.PARAM_ORDER, S.PARAM_ORDER)) if source == "pp" else _TO_PC
    x1c = src[S.X_dp] + src[S.X_T]
    xth, vth, bc = src[S.X_L], src[S.V], src[S.B_C]
    s = S.E * vth * sp.sin(S.delta)
    x3 = s / (x1c + xth)
    x4 = s / (x1c + xth - x1c * xth * (S.B_L - bc)) - x3
    return (S.delta - _TO_PC[S.delta_e], _DW + S.omega_s - _TO_PC[S.omega_s], x3, x4)


@lru_cache(maxsize=None)
def _pieces(key: tuple, measurement: str):
    """``(rhs exprs, output exprs, k symbols)`` for the controller named by ``key``."""
    from . import model
    plant = S.expand_definitions(model.physical_rhs())
    xs = _x_exprs(MEASUREMENT_SOURCES[measurement])
    ctrl = _CONTROLLERS[key]
    if ctrl is None:
        uf, ur = _K_OPEN
        ksyms = _K_OPEN
    else:
        law = S.expand_definitions(sp.ImmutableMatrix(ctrl.law())).xreplace(_TO_PC)
        law = law.xreplace(dict(zip(S.X, xs)))
        uf, ur = _TO_PC[S.T0] * law[0], _TO_PC[S.T_r] * law[1]
        ksyms = tuple(ctrl.gain_symbols)
    sub = {S.u_f: uf, S.u_r: ur, S.omega: _DW + S.omega_s}
    rhs = [sp.simplify(plant[0].xreplace(sub))] + [plant[i].xreplace(sub) for i in range(1, 4)]
    x1c, xth = S.X_dp + S.X_T, S.X_L
    den = x1c + xth - x1c * xth * (S.B_L - S.B_C)
    p_e = S.E * S.V * sp.sin(S.delta) / den
    outs = list(xs) + [uf, ur, p_e]
    # diagnostics for the stop tests: the controller's x3 and x3 + x4 (pu), and the resonance margin
    # (transfer reactance over XEQ_RATIO (X_1 + X_th), minus 1)
    from .simulate import XEQ_RATIO
    diag = [xs[2], xs[2] + xs[3], den / (XEQ_RATIO * (x1c + xth)) - 1]
    return sp.ImmutableMatrix(rhs + diag), sp.ImmutableMatrix(outs), ksyms


def closed_loop_function(ctrl, measurement: str = "measured", modules: str = "math"):
    """The fused right-hand side ``fn(y, pp, pc, k) -> [d delta/dt, d(omega - omega_s)/dt, dE/dt, dB_L/dt, x3, x3 + x4, r]``.

    The last three entries are diagnostics computed with the derivatives (shared
    sub-expressions): the controller's ``x3`` and ``x3 + x4`` (pu; the singular set is
    where either is ~0) and ``r = X_eq / (XEQ_RATIO (X_1 + X_th)) - 1`` with ``X_eq`` the
    plant's transfer reactance (resonance when ``r <= 0``).

    Parameters
    ----------
    ctrl : Controller or None
        A registry controller instance; ``None`` for the open loop (``k = (u_f0, u_r0)``, pu).
    measurement : {"measured", "nominal", "oracle"}
        See :data:`MEASUREMENT_SOURCES`.
    modules : {"math", "numpy"}
        ``"math"`` for one scalar state, ``"numpy"`` for arrays (one lane per column).

    Returns
    -------
    callable
        Units: rad/s, rad/s^2, pu/s, pu/s, then pu, pu, 1.  Compiled once per process and controller.
    """
    from .codegen import compile_expressions
    key = _remember(ctrl)
    rhs, _, ks = _pieces(key, measurement)
    return compile_expressions(rhs, [_Y, S.PARAM_ORDER, _PC, ks], modules)


def outputs_function(ctrl, measurement: str = "measured", modules: str = "math"):
    """``fn(y, pp, pc, k) -> [x1..x4, u_f, u_r, P_E]`` (:data:`OUTPUT_NAMES`) on the same arguments."""
    from .codegen import compile_expressions
    key = _remember(ctrl)
    _, outs, ks = _pieces(key, measurement)
    return compile_expressions(outs, [_Y, S.PARAM_ORDER, _PC, ks], modules)
