"""The two-area closed loop for the package's engines: the open loop, the decentralised law (16) or the nonlinear
AVR + PSS, one lane protocol.

:class:`TwoAreaLoop` is what :meth:`smib_analysis.spec.LoopSpec.build` makes for ``system="two-area"``
and what the time-domain runs (:mod:`.two_area_tds`, :mod:`.two_area_closed_tds`) hand to the engines:
the same lane protocol as a :class:`~smib_analysis.closedloop.ClosedLoop` (``functions``, ``segments``,
``guards``, ``kernel.numba_function``), so the event-located SciPy lane
(:func:`smib_analysis.engines.events.run_lane`) and the compiled Dormand-Prince lane
(:func:`smib_analysis.engines.compiled.run_lane`) integrate it with their own stop tests -- no second
integrator, no copy of the tests.

* **States** are integrated as deviations ``omega_i - omega_s`` (rad/s), so that the tolerances mean the
  same for every state: ``y = (delta_1..n (rad), omega_1..n - omega_s (rad/s), E_1..n (pu), B_L (pu))``,
  then a controller's own states when it has any (the AVR + PSS of
  :class:`~.two_area_baseline.AvrPssLaw`: ``4 n`` states, zero at ``x_e``; its ``u_fi = u_fie + z_fi``).
* **Segments**: one per network stage of a :class:`~.two_area_tds.TwoAreaScenario`, its parameter vector
  the stage's Kron-reduced network (:meth:`TwoAreaSystem.parameter_vector`), its inputs the equilibrium's
  ``(u_f, P_m, u_r)`` (pu).  Under the law the field voltages and ``u_r`` are the law's, evaluated with
  each stage's network (the law is told of a line trip, as a protection signal would be).
* **Stop tests** (:meth:`TwoAreaLoop.guards`): loss of synchronism, ``|delta_i - delta_COI| >=``
  :data:`SYNC_LIMIT` for some machine (``delta_COI = sum M_j delta_j / sum M_j``).  The compiled kernel
  writes these margins ``SYNC_LIMIT - |delta_i - delta_COI|`` (rad) as its diagnostics
  (:attr:`TwoAreaLoop.margin_diagnostics`), the compiled lane's stop-test kind 1.
* **Kernel**: ``rhs_diag_into(y, pp, pc, k, out)`` generated from the SymPy model
  (:func:`.two_area_model.rhs`, with the law (16) of :func:`.two_area_control.decentralised_law`
  substituted for the inputs it sets) by :func:`smib_analysis.codegen.compiled_module` (``numba``
  flavour, cached on disk); ``k`` holds the law's extra values (:attr:`DecentralisedLaw16.extra`).
  The SciPy lane keeps the generated ``math`` functions of the system and the law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["SYNC_LIMIT", "StageSegment", "TwoAreaLoop", "CONTROLLERS"]

#: loss of synchronism (rad): a machine's angle from the centre of inertia reaches pi
SYNC_LIMIT = math.pi
#: the controllers a two-area loop runs in the time domain: name -> the law's options (None: the open loop)
CONTROLLERS = {"open-loop": None, "decentralised-16": {},
               "decentralised-16-ref1": {"reference": "machine", "ref_machine": 1}}
_CODEGEN_FORMAT = 2  # 2: the law's signals reading (network or local) and its own nominal parameters
_KERNEL_SIGNATURE = "void(float64[::1], float64[::1], float64[::1], float64[::1], float64[::1])"


def _has_states(law) -> bool:
    """Whether ``law`` is a controller with states of its own (the nonlinear AVR + PSS), not a static law."""
    return law is not None and getattr(law, "n_states", 0) > 0


@dataclass(frozen=True)
class StageSegment:
    """One constant-network interval of a two-area scenario: ``t0`` to ``t1`` (s) under ``stage``."""

    t0: float
    t1: float
    stage: object


class _MathFunctions:
    """The SciPy lane's functions: ``rhs(y, pp, pc, k)`` and ``diag(y, pp, pc, k)`` (the synchronism margins)."""

    def __init__(self, loop):
        s = loop.system
        self._rhs = s.kernel.rhs
        self._law = None if loop.law is None or _has_states(loop.law) else loop.law.kernel.law
        self._lanes = loop.kernel.numpy_function() if _has_states(loop.law) else None
        self._nx = loop.n_states
        self._n = s.n
        self._shift = np.zeros(len(s.symbols.states))
        self._shift[s.n:2 * s.n] = s.omega_s
        self._m = np.asarray(s.case.gen["M"], float)

    def rhs(self, y, pp, pc, k):
        if self._lanes is not None:  # a controller with states: its generated kernel on one lane
            out = self._lanes(*(np.asarray(a, float)[:, None] for a in (y, pp, pc, k)))
            return np.array([float(np.ravel(v)[0]) for v in out[:self._nx]])
        x = y + self._shift
        if self._law is None:
            return self._rhs(x, pc, pp)
        u = np.array(pc, float)
        v = self._law(x, pp, k)
        u[:self._n], u[-1] = v[:self._n], v[self._n]
        return self._rhs(x, u, pp)

    def diag(self, y, pp, pc, k):
        d = np.asarray(y[:self._n], float)
        return SYNC_LIMIT - np.abs(d - np.dot(self._m, d) / self._m.sum())


@dataclass(frozen=True)
class _NumpyFunctions:
    rhs_diag: object


class _Kernel:
    """The compiled kernel of a :class:`TwoAreaLoop` (the attributes the compiled lane reads)."""

    n_law_divisors = 0

    def __init__(self, loop):
        self._loop = loop

    def _functions(self):
        import sympy as sp

        from .. import symbols as S
        from . import two_area_model as TM
        loop, s = self._loop, self._loop.system
        n, y = s.n, s.symbols
        f = TM.rhs(n, s.lag, s.convention)
        k_syms, z_states = (), ()
        if _has_states(loop.law):  # the nonlinear AVR + PSS: its states' derivatives follow the plant's
            from .two_area_baseline import avr_pss_dynamics
            z_states, dz, du, k_syms = avr_pss_dynamics(n, s.convention)
            f = sp.Matrix(list(f.xreplace({u: u + d for u, d in zip(y.u_f, du)})) + list(dz))
        elif loop.law is not None:  # the decentralised law (16) or a user's (systems.two_area_user)
            v = loop.law.symbolic_law()
            f = f.xreplace({**dict(zip(y.u_f, v[:n])), S.u_r: v[n]})
            k_syms = loop.law.extra_symbols
        dev = sp.symbols(f"omega_dev1:{n + 1}", real=True)
        f = f.xreplace({w: d + S.omega_s for w, d in zip(y.omega, dev)})
        coi = sp.Add(*[m * d for m, d in zip(y.M, y.delta)]) / sp.Add(*y.M)
        margins = [SYNC_LIMIT - sp.Abs(d - coi) for d in y.delta]
        states = y.delta + dev + y.E + (S.B_L,) + tuple(z_states)
        return list(f) + margins, (states, y.params, y.inputs, k_syms)

    def _module(self, flavour: str):
        from ..codegen import compiled_module
        if flavour not in self.__dict__:
            loop, s = self._loop, self._loop.system
            law = loop.law
            key = {"system": "two-area", "what": "lane", "n": s.n, "lag": s.lag, "convention": s.convention,
                   "law": None if law is None else law.codegen_key() if _has_states(law) else law.lane_key(),
                   "format": _CODEGEN_FORMAT}
            name = "rhs_diag_into" if flavour == "numba" else "rhs_diag"
            self.__dict__[flavour] = compiled_module(key, lambda: ({name: self._functions()}, {}), flavour,
                                                     _KERNEL_SIGNATURE if flavour == "numba" else None)
        return self.__dict__[flavour]

    def numba_function(self):
        """``rhs_diag_into(y, pp, pc, k, out)``: ``out[:3n+1]`` = dy/dt, ``out[3n+1:]`` = the n margins (rad)."""
        return self._module("numba").rhs_diag_into

    def numpy_function(self):
        """``rhs_diag(y, pp, pc, k)`` on lanes (one per column): dy/dt then the margins (the batch engine's)."""
        return self._module("numpy").rhs_diag


class TwoAreaLoop:
    """A closed loop of the two-area system for the engines (see the module docstring).

    Parameters
    ----------
    system : TwoAreaSystem
    law : DecentralisedLaw16, UserNetworkLaw or AvrPssLaw, optional
        The controller (a static law of :mod:`.two_area_control` or :mod:`.two_area_user`, or one with states
        of its own); ``None``: the open loop (constant ``u_f``, ``P_m``, ``u_r`` at the equilibrium's).
    name : str
        The controller's name (a key of :data:`CONTROLLERS`, or the caller's).
    """

    limits = None
    closed = False

    def __init__(self, system, law=None, name: str | None = None):
        self.system = system
        self.law = law
        self.name = name if name is not None else ("open-loop" if law is None else law.name)
        self.kernel = _Kernel(self)
        #: the compiled kernel's diagnostics are this many stop-test margins (one per machine)
        self.margin_diagnostics = system.n

    @property
    def n_states(self) -> int:
        """The integrated states: the plant's ``3 n + 1`` and the controller's own (:attr:`AvrPssLaw.n_states`)."""
        return len(self.system.symbols.states) + (self.law.n_states if _has_states(self.law) else 0)

    @cached_property
    def k(self) -> np.ndarray:
        """The law's extra values (:attr:`DecentralisedLaw16.extra`), empty for the open loop."""
        return np.zeros(0) if self.law is None else np.ascontiguousarray(self.law.extra, dtype=float)

    def describe(self) -> dict:
        s = self.system
        return {"system": "two-area", "controller": self.name, "svc_bus": s.svc_bus, "B_C": s.B_C, "T_r": s.T_r,
                "lag": s.lag, "convention": s.convention}

    def functions(self, flavour: str = "math"):
        """The lanes' functions: ``"math"`` the SciPy lane's (``rhs``, ``diag``: one state at a time),
        ``"numpy"`` the batch engine's (``rhs_diag`` on lanes, generated from the same expressions as the
        compiled kernel)."""
        if flavour == "numpy":
            return _NumpyFunctions(self.kernel.numpy_function())
        if "_f" not in self.__dict__:
            self.__dict__["_f"] = _MathFunctions(self)
        return self.__dict__["_f"]

    def law_scales(self) -> tuple:
        return ()

    def guards(self, delta_low=None) -> list:
        """One synchronism test per machine: margin ``SYNC_LIMIT - |delta_i - delta_COI|`` (rad), the diagnostics."""
        from ..closedloop import Guard
        m = np.asarray(self.system.case.gen["M"], float)
        n = self.system.n

        def describe(i):
            def text(y):
                d = np.asarray(y[:n], float)
                return (f"loss of synchronism: machine {i + 1} at {float(d[i] - np.dot(m, d) / m.sum()):.6g} rad "
                        f"from the centre of inertia (limit +-{SYNC_LIMIT:.6g})")
            return text
        return [Guard("lost_synchronism", (lambda y, d, i=i: d[i]), describe(i)) for i in range(n)]

    def equilibrium(self) -> np.ndarray:
        """The integrated initial state at the equilibrium (``omega`` as deviations, rad/s)."""
        s = self.system
        y0 = np.array(s.equilibrium["x"], float)
        y0[s.n:2 * s.n] -= s.omega_s
        return np.concatenate([y0, np.zeros(self.n_states - y0.size)])  # a controller's states start at 0

    def segments(self, scenario, plant=None) -> list:
        """``[(StageSegment, pp, pc)]``: each stage's parameter vector and the equilibrium's inputs (pu)."""
        out = []
        ends = scenario.times[1:] + (scenario.t_end,)
        u = np.ascontiguousarray(self.system.equilibrium["u"], dtype=float)
        for t0, t1, st in zip(scenario.times, ends, scenario.stages):
            if t1 > t0:
                pp = self.system.parameter_vector(st.out_of_service, {b: 1.0 / z for b, z in st.faults})
                out.append((StageSegment(t0, t1, st), pp, u))
        return out
