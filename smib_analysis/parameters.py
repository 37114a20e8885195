"""Plant parameters of the paper (Section 4), derived quantities and the equilibrium.

Everything here is plain numbers (no SymPy), so that every other module can
import it.  Units: reactances, susceptances, voltages and powers in per unit
(pu) on the machine base; angles in rad; speeds in rad/s; times in s;
``M = 2H/omega_s`` in s^2/rad (pu power per rad/s^2); ``D`` in pu power per
rad/s.

The paper prints ``T_r`` twice in its parameter list (0.2 and 0.02).  Both
readings are available through :data:`TR_READINGS`; the default is
:data:`DEFAULT_TR_READING`.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import asdict, dataclass, field, fields, replace
from functools import lru_cache

from . import bounds
from . import choices as _choices
from .errors import SmibInputError, check_choice, check_real

__all__ = [
    "TR_READINGS",
    "DEFAULT_TR_READING",
    "PlantParameters",
    "Equilibrium",
    "PARAMETER_FIELDS",
    "parameter_vector",
]

#: The two values of the SVC time constant ``T_r`` (s) printed in Section 4
#: (:data:`smib_analysis.choices.TR_READINGS`, where the registry is written).
#: ``"first"`` is the value printed on the second line of the list (0.2 s),
#: ``"second"`` the value printed on the fourth line (0.02 s).
TR_READINGS: dict[str, float] = _choices.TR_READINGS

#: Default reading of ``T_r``: 0.02 s, one to two cycles at 60 Hz, the usual
#: order of a thyristor-controlled reactor's firing and measurement lag.
#:
#: What does and does not depend on ``T_r`` (measured with the paper's cases,
#: default integrator, 10 s; ``tests/concerns/test_tr_reading.py`` re-measures it):
#:
#: * independent: the equilibrium ``x_e`` (``B_L = B_C``, ``u_r0 = B_C - B_L0``);
#:   the small-signal poles of every closed loop at ``x_e`` (law (16): -10, -10,
#:   -9.6533, -1.3467 1/s at both readings); the open loop's trajectories in both
#:   cases (its ``u_r0 = 0`` keeps ``B_L = B_C``: difference 0);
#: * independent within the integration tolerance, under the ``nominal`` and
#:   ``oracle`` measurement models, for laws (16), (19) and the I&I
#:   reconstruction in both cases: the laws command ``u_r = T_r v2`` and cancel
#:   the lag ``-(B_L - B_L0)/T_r`` exactly, so max |state(0.2 s) - state(0.02 s)|
#:   <= 2e-7 (rad, rad/s, pu); and under ``measured`` in Case 2 (the pre-fault
#:   network throughout): <= 8e-9;
#: * dependent: under ``measured`` once the network changes (Case 1), the law
#:   rebuilds the lag term from the measured ``P_svc`` with its pre-fault network
#:   formulas, i.e. from a wrong ``B_L``, and the error is scaled by ``1/T_r``:
#:   law (16) completes Case 1 at ``T_r = 0.2`` s (delta_max 0.876 rad) but stops
#:   in network resonance at 1.305 s at 0.02 s (the I&I reconstruction likewise,
#:   at 1.085 s; before the stop omega - omega_s differs by up to 6.3 and 7.6
#:   rad/s); law (19) completes at both, its B_L differing by up to 0.50 pu;
#: * dependent by construction: the open loop's SVC pole ``-1/T_r`` (-5 or -50
#:   1/s) and the SVC input ``u_r = T_r v2`` the laws command.
#:
#: The report judges every claim under both readings (:mod:`smib_analysis.claims.readings`).
DEFAULT_TR_READING = _choices.DEFAULT_TR_READING


@dataclass(frozen=True)
class PlantParameters:
    """Parameters of the SMIB system with a TCR-FC SVC (paper, Section 4).

    Parameters
    ----------
    f : float
        System frequency (Hz); ``omega_s = 2*pi*f`` (rad/s).
    D : float
        Damping constant (pu power per rad/s), ``D >= 0``.
    H : float
        Inertia constant (s), ``H > 0``.
    T_d0 : float
        d-axis transient open-circuit time constant ``T'_0`` (s), ``> 0``.
    T_r : float
        SVC time constant (s), ``> 0``; see :data:`TR_READINGS`.
    V_inf : float
        Infinite-bus voltage magnitude (pu), ``> 0``.
    X_d, X_d_prime : float
        Direct-axis synchronous and transient reactances (pu), ``X_d > X'_d > 0``.
    X_T : float
        Transformer reactance (pu), ``>= 0``.
    X_L : float
        Transmission reactance between the SVC bus and the infinite bus (pu),
        ``> 0``; the paper's 0.2 pu is the two parallel lines together.
    delta_e : float
        Equilibrium power angle (rad), in ``(0, pi/2)``.
    P_m : float
        Mechanical input power (pu), ``> 0``.
    B_L0, B_C : float
        Initial TCR susceptance and fixed-capacitor susceptance (pu), ``>= 0``.

    Every value is at most :data:`~smib_analysis.bounds.MAX_PARAMETER` (1e6) and a value that
    must be positive at least :data:`~smib_analysis.bounds.MIN_POSITIVE_PARAMETER` (1e-6); the
    derived quantities and the equilibrium must be finite (see :meth:`_check_finite`).
    """

    f: float = 60.0
    D: float = 0.2
    H: float = 5.0
    T_d0: float = 4.0
    T_r: float = TR_READINGS[DEFAULT_TR_READING]
    V_inf: float = 1.0
    X_d: float = 1.1
    X_d_prime: float = 0.2
    X_T: float = 0.1
    X_L: float = 0.2
    delta_e: float = 0.4964
    P_m: float = 1.0
    B_L0: float = 0.3
    B_C: float = 0.3

    # (name, lo, hi, lo_open, hi_open) for every field
    _RANGES = {
        "f": (0.0, None, True, True),
        "D": (0.0, None, False, True),
        "H": (0.0, None, True, True),
        "T_d0": (0.0, None, True, True),
        "T_r": (0.0, None, True, True),
        "V_inf": (0.0, None, True, True),
        "X_d": (0.0, None, True, True),
        "X_d_prime": (0.0, None, True, True),
        "X_T": (0.0, None, False, True),
        "X_L": (0.0, None, True, True),
        "delta_e": (0.0, math.pi / 2, True, True),
        "P_m": (0.0, None, True, True),
        "B_L0": (0.0, None, False, True),
        "B_C": (0.0, None, False, True),
    }

    def __post_init__(self):
        for fld in fields(self):
            lo, hi, lo_open, hi_open = self._RANGES[fld.name]
            v = check_real(fld.name, getattr(self, fld.name), lo=lo, hi=hi,
                           lo_open=lo_open, hi_open=hi_open)
            bounds.check_parameter(fld.name, v, positive=lo_open)
            object.__setattr__(self, fld.name, v)
        if not self.X_d > self.X_d_prime:
            raise SmibInputError("X_d", self.X_d, f"X_d > X_d_prime = {self.X_d_prime!r}")
        # the transfer reactance must stay positive at the equilibrium B_L = B_C
        # (it is X'_dSigma there), which the positive reactances guarantee.
        self._check_finite()

    def _check_finite(self) -> None:
        """Refuse parameters whose derived quantities or equilibrium overflow (inf/NaN) or divide by ~0.

        Each field is finite on its own, but e.g. ``f = 1e308`` gives ``omega_s = inf`` and
        ``M = 0``, ``P_m = 1e308`` an infinite ``u_f0``; the error names the quantity and the
        fields it comes from instead of letting a NaN matrix or a ZeroDivisionError appear later.
        """
        def fail(what, value, names):
            given = ", ".join(f"{n} = {getattr(self, n)!r}" for n in names)
            raise SmibInputError(what, value, f"a finite value with a finite reciprocal where it divides (from "
                                              f"{given}): parameters within the floating-point range of the model")
        divisors = (("M = 2 H / omega_s", lambda: self.M, ("H", "f")), ("T_d0", lambda: self.T_d0, ("T_d0",)),
                    ("T_r", lambda: self.T_r, ("T_r",)), ("X_L", lambda: self.X_L, ("X_L",)),
                    ("X_1 = X_d_prime + X_T", lambda: self.X1, ("X_d_prime", "X_T")),
                    ("X'_dSigma = X_d_prime + X_T + X_L", lambda: self.X_dS_prime, ("X_d_prime", "X_T", "X_L")),
                    ("V_inf sin(delta_e)", lambda: self.V_inf * math.sin(self.delta_e), ("V_inf", "delta_e")))
        for what, fn, names in divisors:
            v = fn()
            if not (math.isfinite(v) and v != 0.0 and math.isfinite(1.0 / v)):
                fail(what, v, names)
        derived = (("omega_s = 2 pi f", lambda: self.omega_s, ("f",)),
                   ("X_dSigma = X_d + X_T + X_L", lambda: self.X_dS, ("X_d", "X_T", "X_L")),
                   ("a", lambda: self.a, ("X_d", "X_d_prime", "X_T", "X_L", "T_d0")),
                   ("b", lambda: self.b, ("X_d", "X_d_prime", "X_T", "X_L", "V_inf", "T_d0")))
        for what, fn, names in derived:
            try:
                v = fn()
            except (ZeroDivisionError, OverflowError):
                v = math.nan
            if not math.isfinite(v):
                fail(what, v, names)
        try:
            eq = Equilibrium.of(self)
        except (ZeroDivisionError, OverflowError):
            fail("equilibrium", math.nan, [f.name for f in fields(self)])
        for k in ("E", "u_f", "u_r", "V_t", "P_E"):
            v = getattr(eq, k)
            if not math.isfinite(v) or (k == "E" and not math.isfinite(v * v)):
                fail(f"equilibrium {k}", v, ("P_m", "V_inf", "delta_e", "X_d", "X_d_prime", "X_T", "X_L", "B_C",
                                             "B_L0"))

    # ------------------------------------------------------------------ API
    @classmethod
    def paper(cls, tr_reading: str = DEFAULT_TR_READING, **overrides) -> "PlantParameters":
        """The paper's Section 4 values, with ``T_r`` from ``tr_reading``.

        Parameters
        ----------
        tr_reading : {"first", "second"}
            Which printed ``T_r`` to use: ``"first"`` = 0.2 s, ``"second"`` = 0.02 s.
        **overrides
            Any field of :class:`PlantParameters` to change.
        """
        check_choice("tr_reading", tr_reading, TR_READINGS)
        if "T_r" in overrides:
            raise SmibInputError("T_r", overrides["T_r"],
                                 "not both tr_reading and T_r; use PlantParameters(T_r=...)")
        return cls(T_r=TR_READINGS[tr_reading], **overrides)

    def replace(self, **changes) -> "PlantParameters":
        """A copy with some fields changed (validated again)."""
        unknown = set(changes) - {f.name for f in fields(self)}
        if unknown:
            raise SmibInputError("parameter", sorted(unknown)[0],
                                 "one of " + ", ".join(f.name for f in fields(self)))
        return replace(self, **changes)

    def as_dict(self) -> dict[str, float]:
        """The fields as a plain ``dict`` (units as in the class docstring)."""
        return asdict(self)

    @property
    def tr_reading(self) -> str:
        """``"first"``, ``"second"`` or ``"custom"``: which printed ``T_r`` this is."""
        for k, v in TR_READINGS.items():
            if v == self.T_r:
                return k
        return "custom"

    # ---------------------------------------------------- derived quantities
    @property
    def omega_s(self) -> float:
        """Synchronous speed ``2*pi*f`` (rad/s)."""
        return 2.0 * math.pi * self.f

    @property
    def M(self) -> float:
        """Inertia coefficient ``M = 2H/omega_s`` (s^2/rad)."""
        return 2.0 * self.H / self.omega_s

    @property
    def X1(self) -> float:
        """``X_1 = X'_d + X_T`` (pu): generator EMF to SVC bus."""
        return self.X_d_prime + self.X_T

    @property
    def X2(self) -> float:
        """``X_2 = X_L`` (pu): SVC bus to infinite bus."""
        return self.X_L

    @property
    def X_dS_prime(self) -> float:
        """``X'_dSigma = X'_d + X_T + X_L`` (pu)."""
        return self.X_d_prime + self.X_T + self.X_L

    @property
    def X_dS(self) -> float:
        """``X_dSigma = X_d + X_T + X_L`` (pu)."""
        return self.X_d + self.X_T + self.X_L

    @property
    def a(self) -> float:
        """``a = X_dSigma / (X'_dSigma T'_0)`` (1/s), eq. (5)."""
        return self.X_dS / (self.X_dS_prime * self.T_d0)

    @property
    def b(self) -> float:
        """``b = (X_dSigma - X'_dSigma) V_inf / (X'_dSigma T'_0)`` (pu/s), eq. (5)."""
        return (self.X_dS - self.X_dS_prime) * self.V_inf / (self.X_dS_prime * self.T_d0)

    def equilibrium(self) -> "Equilibrium":
        """The operating point ``x_e`` and the inputs that hold it (see :class:`Equilibrium`).

        Always finite: parameters whose equilibrium would overflow are refused when the
        :class:`PlantParameters` is made (:class:`~smib_analysis.errors.SmibInputError`).
        """
        return Equilibrium.of(self)


# the command line names the fields from the catalogue (without importing this module): they must agree
_choices.check_catalogue("PlantParameters", (f.name for f in fields(PlantParameters)), _choices.PLANT_PARAMETERS)


@dataclass(frozen=True)
class Equilibrium:
    """The operating equilibrium ``x_e = [0, 0, P_m, 0]`` in physical terms.

    Attributes
    ----------
    delta : float
        ``delta_e`` (rad).
    omega : float
        ``omega_s`` (rad/s).
    E : float
        Transient EMF ``E_0`` (pu) that delivers ``P_m`` at ``delta_e``.
    B_L : float
        TCR susceptance ``= B_C`` (pu), so that ``P_svc = 0``.
    u_f : float
        Field voltage ``u_f0`` (pu) that holds ``dE/dt = 0``.
    u_r : float
        SVC input ``u_r0 = B_C - B_L0`` (pu) that holds ``dB_L/dt = 0``.
    P_e, P_svc, P_E : float
        Powers (pu) at the equilibrium.
    V_t : float
        SVC-bus voltage magnitude (pu), from the phasor network solution.
    """

    delta: float
    omega: float
    E: float
    B_L: float
    u_f: float
    u_r: float
    P_e: float
    P_svc: float
    P_E: float
    V_t: float

    @classmethod
    def of(cls, p: PlantParameters) -> "Equilibrium":
        """Compute the equilibrium of ``p`` from the model (1), (2).

        ``x3 = P_e = E V sin(delta)/X'_dSigma = P_m`` with ``B_L = B_C`` gives
        ``E_0``; ``dE/dt = 0`` in (1) gives ``u_f0``; the network phasors give
        ``V_t``.
        """
        s, c = math.sin(p.delta_e), math.cos(p.delta_e)
        E0 = p.P_m * p.X_dS_prime / (p.V_inf * s)
        uf0 = p.X_dS / p.X_dS_prime * E0 - (p.X_d - p.X_d_prime) / p.X_dS_prime * p.V_inf * c
        # SVC-bus phasor with zero net SVC susceptance: series X1 + X2
        vm = (E0 * p.X2 * cmath.exp(1j * p.delta_e) + p.V_inf * p.X1) / (p.X1 + p.X2)
        return cls(delta=p.delta_e, omega=p.omega_s, E=E0, B_L=p.B_C, u_f=uf0,
                   u_r=p.B_C - p.B_L0, P_e=p.P_m, P_svc=0.0, P_E=p.P_m, V_t=abs(vm))

    @property
    def physical(self) -> tuple[float, float, float, float]:
        """``(delta, omega, E, B_L)`` in (rad, rad/s, pu, pu)."""
        return (self.delta, self.omega, self.E, self.B_L)

    @property
    def x(self) -> tuple[float, float, float, float]:
        """``x_e = (0, 0, P_m, 0)`` in (rad, rad/s, pu, pu)."""
        return (0.0, 0.0, self.P_e, self.P_svc)


#: the order of the numeric parameter vector of every generated function: PlantParameters fields
#: and derived properties (``omega_s`` rad/s, ``M`` s^2/rad); :data:`smib_analysis.symbols.PARAM_ORDER`
#: holds their symbols in the same order
PARAMETER_FIELDS: tuple[str, ...] = ("omega_s", "D", "M", "T_d0", "T_r", "V_inf", "X_d", "X_d_prime", "X_T",
                                     "X_L", "delta_e", "P_m", "B_L0", "B_C")


@lru_cache(maxsize=4096)
def parameter_vector(params) -> tuple[float, ...]:
    """Numeric values of :data:`PARAMETER_FIELDS` for a :class:`PlantParameters` (units as there; cached per value)."""
    return tuple(float(getattr(params, f)) for f in PARAMETER_FIELDS)
