"""The symbolic closed loop of a :class:`~smib_analysis.closedloop.ClosedLoop`, composed once and compiled once.

The plant (1) (:func:`smib_analysis.model.physical_rhs`), the measurement (the state
change (2), :func:`smib_analysis.model.state_map`, written with either the plant's
stage parameters or the controller's nominal ones) and the controller's law are
composed *symbolically* (SymPy ``xreplace``) and handed to
:func:`smib_analysis.codegen.compiled_module` (generated source, cse), so sub-expressions
shared by the measurement, the law and the plant (``sin delta``, the transfer
reactance, ...) are computed once per call.  Every function takes ``(y, pp, pc, k)``
(see :mod:`smib_analysis.closedloop`); all are compiled once per process and
backend (``"math"`` for one state, ``"numpy"`` for lanes: one lane per column).

Functions of :class:`Compiled`:

``rhs``
    ``dy/dt``: ``d delta/dt`` (rad/s), ``d(omega - omega_s)/dt`` (rad/s^2), ``dE/dt``, ``dB_L/dt`` (pu/s)
``diag``
    the stop-test diagnostics: the controller's ``x3``, ``x3 + x4`` (pu), the plant's transfer
    reactance relative to its value without the SVC, ``X_eq / (X_1 + X_th)`` (-), and the
    law's declared divisors (:meth:`Controller.singular_denominators`)
``rhs_diag``
    both at once (shared sub-expressions)
``control``
    ``(u_f,cmd, u_r)`` (pu) before any limit
``plant``
    ``plant(y, u, pp)``: model (1) for given inputs (the limited modes)
``outputs``
    :data:`OUTPUT_NAMES`
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from .choices import DEFAULT_CONVENTION, DEFAULT_E_DYNAMICS, DEFAULT_LAG
from . import model
from . import symbols as S
from .codegen import compiled_module
from .errors import check_choice
from .optional import LazyModule
from .parameters import PARAMETER_FIELDS

sp = LazyModule("sympy")  # the symbolic closed loop is built only when its code is not cached

__all__ = ["ModelOptions", "Kernel", "Compiled", "kernel_for", "controller_key", "OUTPUT_NAMES", "Y", "PC",
           "BACKENDS", "KERNEL_SIGNATURE"]

#: the outputs function returns these, in order (x1 rad, x2 rad/s, the rest pu)
OUTPUT_NAMES = ("x1", "x2", "x3", "x4", "u_f_cmd", "u_r", "P_E", "P_e", "P_svc", "V_t")
#: compiled backends
BACKENDS = ("math", "numpy")
#: the numba signature the kernel's ``rhs_diag_into(y, pp, pc, k, out)`` is compiled with: contiguous
#: float64 arrays in, ``out[:4]`` = dy/dt and ``out[4:]`` = the diagnostics (the compiled lane calls it;
#: defined here, not there, so that making the kernel never imports the compiled lane)
KERNEL_SIGNATURE = "void(float64[::1], float64[::1], float64[::1], float64[::1], float64[::1])"

_I_T0, _I_TR = PARAMETER_FIELDS.index("T_d0"), PARAMETER_FIELDS.index("T_r")


@dataclass(frozen=True)
class _Symbols:
    """The kernel's own symbols (created on first use, with SymPy)."""

    DW: object     # omega - omega_s
    Y: tuple       # the integrated states: delta, omega - omega_s, E, B_L
    PC: tuple      # the controller's copy of every parameter symbol
    TO_PC: dict
    K_OPEN: tuple  # the open loop's constant inputs u_f0, u_r0
    U: tuple       # the plant's inputs u_f, u_r


@lru_cache(maxsize=None)
def _sym() -> _Symbols:
    dw = sp.Symbol("omega_dev", real=True)
    pc = tuple(sp.Symbol("ctrl_" + "".join(ch if ch.isalnum() else "_" for ch in s.name), real=True)
               for s in S.PARAM_ORDER)
    return _Symbols(DW=dw, Y=(S.delta, dw, S.E, S.B_L), PC=pc, TO_PC=dict(zip(S.PARAM_ORDER, pc)),
                    K_OPEN=(sp.Symbol("u_f0", real=True), sp.Symbol("u_r0", real=True)), U=(S.u_f, S.u_r))


def __getattr__(name):
    """``Y`` (the integrated state symbols: delta, omega - omega_s, E, B_L) and ``PC`` (the controller's
    copy of every parameter symbol: its nominal values, or the stage under oracle), made on first use."""
    if name in ("Y", "PC"):
        return getattr(_sym(), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass(frozen=True)
class ModelOptions:
    """Model options of :mod:`smib_analysis.model`: ``lag``, ``convention``, ``e_dynamics`` (validated)."""

    lag: str = DEFAULT_LAG
    convention: str = DEFAULT_CONVENTION
    e_dynamics: str = DEFAULT_E_DYNAMICS

    def __post_init__(self):
        check_choice("lag", self.lag, model.LAG_VARIANTS)
        check_choice("convention", self.convention, model.SVC_CONVENTIONS)
        check_choice("e_dynamics", self.e_dynamics, model.E_DYNAMICS)


def controller_key(ctrl) -> tuple:
    """A hashable key naming ``ctrl``'s law; open loop for ``None``.

    The class and, for a controller that defines ``law_identity()`` (a user's declaration: the digest of its
    law's SymPy trees, in which the gains are symbols), that identity, so that a gain changed by the user
    reuses the generated code (the gains are arguments of it, never constants); else the repr (gains and
    design parameters: a built-in law may fold them into its expressions).
    """
    if ctrl is None:
        return ("open_loop",)
    ident = getattr(ctrl, "law_identity", None)
    return (type(ctrl).__module__, type(ctrl).__qualname__, ident() if callable(ident) else repr(ctrl))


@dataclass(frozen=True)
class Compiled:
    """The compiled functions of one kernel and backend (see the module docstring)."""

    rhs: object
    diag: object
    rhs_diag: object
    control: object
    plant: object
    outputs: object


class Kernel:
    """Symbolic expressions and compiled functions of one closed loop (see the module docstring)."""

    def __init__(self, ctrl, x_from: str, options: ModelOptions):
        self.ctrl, self.x_from, self.options = ctrl, x_from, options

    # ------------------------------------------------------------ symbolic pieces
    @cached_property
    def _x(self):
        """The controller's ``x`` (2) as functions of ``y``, ``pp`` (plant) or ``pc`` (controller)."""
        xm = S.expand_definitions(model.state_map(self.options.convention))
        src = dict(zip(S.PARAM_ORDER, S.PARAM_ORDER)) if self.x_from == "plant" else dict(_sym().TO_PC)
        src[S.delta_e], src[S.omega_s] = _sym().TO_PC[S.delta_e], _sym().TO_PC[S.omega_s]
        xm = xm.xreplace(src).xreplace({S.omega: _sym().DW + S.omega_s})
        return tuple(xm)

    @cached_property
    def ksyms(self) -> tuple:
        """Symbols of ``k``: the gains, or ``(u_f0, u_r0)`` for the open loop."""
        return _sym().K_OPEN if self.ctrl is None else tuple(self.ctrl.gain_symbols)

    @cached_property
    def _law(self):
        """``v = [u_f/T'_0, u_r/T_r]`` in ``X``, ``PC`` and gains (``None`` for the open loop)."""
        if self.ctrl is None:
            return None
        law = sp.ImmutableMatrix(self.ctrl.law(self.options.lag, self.options.convention))
        return S.expand_definitions(law).xreplace(_sym().TO_PC)

    @cached_property
    def _control(self):
        if self.ctrl is None:
            return _sym().K_OPEN
        law = self._law.xreplace(dict(zip(S.X, self._x)))
        return (_sym().TO_PC[S.T0] * law[0], _sym().TO_PC[S.T_r] * law[1])

    @cached_property
    def _plant(self):
        """Model (1) in ``Y``, the inputs ``u_f, u_r`` and ``pp``."""
        o = self.options
        rhs = S.expand_definitions(model.physical_rhs(o.lag, o.convention, o.e_dynamics))
        return sp.ImmutableMatrix(rhs.xreplace({S.omega: _sym().DW + S.omega_s}))

    @cached_property
    def _divisors(self):
        if self.ctrl is None:
            return ()
        out = []
        for name, expr in self.ctrl.singular_denominators():
            e = S.expand_definitions(expr).xreplace(_sym().TO_PC).xreplace(dict(zip(S.X, self._x)))
            out.append((name, e))
        return tuple(out)

    @property
    def law_divisor_names(self) -> tuple:
        """Descriptions of the law's declared divisors (:meth:`Controller.singular_denominators`)."""
        return tuple(self._module("math").LAW_DIVISOR_NAMES)

    @property
    def n_law_divisors(self) -> int:
        """How many divisors the law declares."""
        return len(self.law_divisor_names)

    @cached_property
    def _diag(self):
        xs = self._x
        conv = self.options.convention
        x1c = S.X_dp + S.X_T
        den = model.transfer_reactance(conv)
        return [xs[2], xs[2] + xs[3], den / (x1c + S.X_L)] + [e for _, e in self._divisors]

    @cached_property
    def _outputs(self):
        conv = self.options.convention
        x1c = S.X_dp + S.X_T
        p_e = S.E * S.V * sp.sin(S.delta) / (x1c + S.X_L)
        p_E = S.expand_definitions(model.electrical_power(conv))
        v_t = S.expand_definitions(model.svc_bus_voltage(conv))
        return list(self._x) + list(self._control) + [p_E, p_e, p_E - p_e, v_t]

    def _closed_rhs(self):
        return list(self._plant.xreplace(dict(zip(_sym().U, self._control))))

    # ------------------------------------------------------------------ compiled
    def _args(self):
        return [_sym().Y, S.PARAM_ORDER, _sym().PC, self.ksyms]

    def key(self) -> dict:
        """What identifies the generated code: the law (class and repr), the measurement source, the options."""
        return {"controller": list(controller_key(self.ctrl)), "x_from": self.x_from,
                "options": [self.options.lag, self.options.convention, self.options.e_dynamics]}

    def _functions(self):
        """``({name: (exprs, argument groups)}, constants)`` of the closed loop (the SymPy work)."""
        args = self._args()
        rhs = self._closed_rhs()
        fns = {"rhs": (rhs, args), "diag": (self._diag, args), "rhs_diag": (rhs + self._diag, args),
               "control": (list(self._control), args),
               "plant": (list(self._plant), [_sym().Y, _sym().U, S.PARAM_ORDER]),
               "outputs": (self._outputs, args)}
        return fns, {"LAW_DIVISOR_NAMES": self.law_divisor_names_symbolic}

    @property
    def law_divisor_names_symbolic(self) -> tuple:
        """The divisors' descriptions, read off the controller (SymPy work for some laws)."""
        return tuple(n for n, _ in self._divisors)

    @lru_cache(maxsize=None)
    def _module(self, backend: str):
        check_choice("backend", backend, BACKENDS)
        return compiled_module(self.key(), self._functions, backend)

    @lru_cache(maxsize=None)
    def compiled(self, backend: str = "math") -> Compiled:
        """The compiled functions for ``backend`` (:data:`BACKENDS`): generated once per user (persistent cache)."""
        m = self._module(backend)
        return Compiled(rhs=m.rhs, diag=m.diag, rhs_diag=m.rhs_diag, control=m.control, plant=m.plant,
                        outputs=m.outputs)

    def _numba_functions(self):
        return {"rhs_diag_into": (self._closed_rhs() + self._diag, self._args())}, {}

    @lru_cache(maxsize=None)
    def numba_function(self):
        """``rhs_diag_into(y, pp, pc, k, out)`` compiled by numba (``out`` = derivatives then diagnostics)."""
        key = dict(self.key(), what="numba")
        return compiled_module(key, self._numba_functions, "numba", KERNEL_SIGNATURE).rhs_diag_into

    def _jacobian_functions(self):
        ydot = sp.Matrix(self._plant)
        yv, uv = sp.Matrix(_sym().Y), sp.Matrix(_sym().U)
        pu = [_sym().Y, _sym().U, S.PARAM_ORDER]
        fns = {"F_y": (ydot.jacobian(yv), pu), "F_u": (ydot.jacobian(uv), pu),
               "F_pm": (ydot.jacobian(sp.Matrix([S.P_m])), pu)}
        if self.ctrl is not None:
            law = sp.Matrix(self._law)
            lx = [S.X, _sym().PC, self.ksyms]
            fns.update(x=(list(self._x), [_sym().Y, S.PARAM_ORDER, _sym().PC]),
                       x_y=(sp.Matrix(self._x).jacobian(yv), [_sym().Y, S.PARAM_ORDER, _sym().PC]),
                       v_x=(law.jacobian(sp.Matrix(S.X)), lx),
                       v_pm=(law.jacobian(sp.Matrix([_sym().TO_PC[S.P_m]])), lx))
        return fns, {}

    @cached_property
    def _jac_pieces(self):
        """Compiled derivatives for the chain rule (exact, symbolic, no finite differences)."""
        key = dict(self.key(), what="jacobian")
        m = compiled_module(key, self._jacobian_functions, "math")
        names = ("F_y", "F_u", "F_pm") + (("x", "x_y", "v_x", "v_pm") if self.ctrl is not None else ())
        return {n: getattr(m, n) for n in names}

    def _u_and_scale(self, y, pp, pc, k):
        u = self.compiled("math").control(y, pp, pc, k)
        return u, np.diag([pc[_I_T0], pc[_I_TR]])

    def jacobian(self, y, pp, pc, k) -> np.ndarray:
        """``d(dy/dt)/dy`` (4x4) at ``y``: ``F_y + F_u diag(T'_0, T_r) v_x x_y``."""
        J = self._jac_pieces
        u, T = self._u_and_scale(y, pp, pc, k)
        A = _mat(J["F_y"](y, u, pp), 4, 4)
        if self.ctrl is not None:
            x = J["x"](y, pp, pc)
            A = A + _mat(J["F_u"](y, u, pp), 4, 2) @ T @ _mat(J["v_x"](x, pc, k), 2, 4) @ _mat(J["x_y"](y, pp, pc), 4, 4)
        return A

    def pm_derivative(self, y, pp, pc, k, law_sees: bool) -> np.ndarray:
        """``d(dy/dt)/dP_m`` (4,): the plant's, plus the law's when it sees the actual ``P_m``."""
        J = self._jac_pieces
        u, T = self._u_and_scale(y, pp, pc, k)
        b = _mat(J["F_pm"](y, u, pp), 4, 1)
        if self.ctrl is not None and law_sees:
            x = J["x"](y, pp, pc)
            b = b + _mat(J["F_u"](y, u, pp), 4, 2) @ T @ _mat(J["v_pm"](x, pc, k), 2, 1)
        return b[:, 0]


def _mat(values, rows, cols):
    return np.array(values, dtype=float).reshape(rows, cols)


_KERNELS: dict = {}


def kernel_for(ctrl, x_from: str, options: ModelOptions) -> Kernel:
    """The (process-wide, shared) :class:`Kernel` of a controller, measurement source and model options."""
    check_choice("x_from", x_from, ("plant", "controller"))
    key = (controller_key(ctrl), x_from, options)
    k = _KERNELS.get(key)
    if k is None:
        k = _KERNELS[key] = Kernel(ctrl, x_from, options)
    return k
