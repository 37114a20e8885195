"""The controller protocol shared by every design in the registry.

A controller is written once, symbolically: :meth:`Controller.law` returns
``u(x) = [u_f/T'_0, u_r/T_r]`` (pu/s) as SymPy expressions of the paper states
``x`` (:data:`smib_analysis.symbols.X`), the plant parameters and the gain
symbols; :meth:`Controller.lyapunov` returns its Lyapunov function ``V(x)``.
Numeric callables come from :mod:`smib_analysis.codegen` only.
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from functools import cached_property

from ..choices import DEFAULT_CONVENTION, DEFAULT_LAG
from .. import model
from .. import symbols as S
from ..codegen import compile_expressions
from ..errors import SmibInputError, check_real
from ..optional import LazyModule

sp = LazyModule("sympy")  # a law is derived on first use; a cached closed loop needs no SymPy

__all__ = ["Gains", "Controller", "design_model", "generic_model", "GENERIC_SYMBOLS", "closed_loop_rate",
           "x2_dot"]


@dataclasses.dataclass(frozen=True)
class Gains:
    """Base class of gain sets: every field is a positive, finite float (1/s unless stated)."""

    def __post_init__(self):
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, check_real(f"{type(self).__name__}.{f.name}",
                                                        getattr(self, f.name), lo=0.0))

    @classmethod
    def symbols(cls) -> tuple[sp.Symbol, ...]:
        """One positive SymPy symbol per field, named like the field."""
        return tuple(sp.Symbol(f.name, real=True, positive=True) for f in dataclasses.fields(cls))

    def values(self) -> tuple[float, ...]:
        """The numeric gains, in field order."""
        return tuple(getattr(self, f.name) for f in dataclasses.fields(self))

    def substitution(self) -> dict[sp.Symbol, float]:
        """``{symbol: value}`` for every gain."""
        return dict(zip(self.symbols(), self.values()))


def design_model(lag: str = DEFAULT_LAG, convention: str = DEFAULT_CONVENTION):
    """``(f, g)`` of (3) that a controller is designed on (derived, see :func:`smib_analysis.model.derived_fg`)."""
    return model.derived_fg(lag, convention)


def _generic_symbols() -> tuple:
    return sp.symbols("F3 F4 G31 G41 G42", real=True)


def __getattr__(name):
    """``GENERIC_SYMBOLS``: the opaque symbols ``F3, F4, G31, G41, G42`` of :func:`generic_model` (made on use)."""
    if name == "GENERIC_SYMBOLS":
        return _generic_symbols()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def x2_dot() -> sp.Expr:
    """``dx2/dt = (P_m - D x2 - x3 - x4)/M`` (rad/s^2), row 2 of (6), shared by every design."""
    return (S.P_m - S.D * S.x2 - S.x3 - S.x4) / S.M


def generic_model():
    """``(f, g)`` with the structure of (6) but opaque ``f3, f4, g31, g41, g42``.

    ``f = [x2, (P_m - D x2 - x3 - x4)/M, F3, F4]``, ``g = [[0, 0], [0, 0], [G31, 0], [G41, G42]]``.
    An identity that holds on this model holds for every plant of the form (6)
    (in particular for the derived and the printed ``f, g``), wherever
    ``G31 != 0`` and ``G42 != 0``.  Exact zero tests on it are fast because the
    large derived ``f4`` never has to be simplified.
    """
    F3, F4, G31, G41, G42 = _generic_symbols()
    f = sp.ImmutableMatrix([S.x2, x2_dot(), F3, F4])
    g = sp.ImmutableMatrix([[0, 0], [0, 0], [G31, 0], [G41, G42]])
    return f, g


def closed_loop_rate(expr, f, g, u) -> sp.Expr:
    """``d expr/dt = grad(expr) . (f + g u)`` along ``dx/dt = f(x) + g(x) u`` (units of expr per s)."""
    xdot = sp.Matrix(f) + sp.Matrix(g) * sp.Matrix(u)
    return sum(sp.diff(expr, xi) * xdot[i] for i, xi in enumerate(S.X))


class Controller(ABC):
    """A state-feedback law ``u(x) = [u_f/T'_0, u_r/T_r]`` with a Lyapunov function.

    Subclasses set :attr:`name`, :attr:`label`, :attr:`provenance`,
    :attr:`gains_type` and implement :meth:`law_from` and :meth:`lyapunov`.

    Parameters
    ----------
    gains : Gains, optional
        The controller's gains; default: the paper's values.
    """

    #: registry key
    name: str = ""
    #: human-readable name for plots and tables
    label: str = ""
    #: where the law comes from (paper equation numbers, or "reconstruction")
    provenance: str = ""
    #: the gains dataclass
    gains_type: type = Gains
    #: ``True`` for a design computed numerically at fixed ``design_parameters`` (its law holds numbers
    #: from that plant); ``False`` for a symbolic law, evaluated with whatever parameters it is given
    numeric_design: bool = False

    def __init__(self, gains: Gains | None = None):
        if gains is None:
            gains = self.gains_type()
        if not isinstance(gains, self.gains_type):
            raise SmibInputError("gains", gains, f"a {self.gains_type.__name__} for controller {self.name!r}")
        self.gains = gains

    def __repr__(self):
        return f"{type(self).__name__}({self.gains!r})"

    # ------------------------------------------------------------ symbolic
    @property
    def gain_symbols(self) -> tuple[sp.Symbol, ...]:
        """Gain symbols, in the order of :meth:`Gains.values`."""
        return self.gains_type.symbols()

    @abstractmethod
    def law_from(self, f, g) -> sp.ImmutableMatrix:
        """The law ``[u_f/T'_0, u_r/T_r]`` (pu/s) written on the model functions ``f, g``."""

    def law(self, lag: str = DEFAULT_LAG, convention: str = DEFAULT_CONVENTION) -> sp.ImmutableMatrix:
        """The law on the derived (corrected by default) model: ``[u_f/T'_0, u_r/T_r]`` (pu/s)."""
        f, g = design_model(lag, convention)
        return sp.ImmutableMatrix(self.law_from(f, g))

    @abstractmethod
    def lyapunov(self) -> sp.Expr:
        """The Lyapunov function ``V(x)`` (symbolic, in x, parameters and gains)."""

    def singular_denominators(self) -> tuple[tuple[str, sp.Expr], ...]:
        """Divisors of the law, beyond ``g31`` and ``g42``, that must stay away from zero.

        Returns ``(description, expression in x, parameters, gains)`` pairs; the
        simulation stops with status ``"singular"`` when one of them falls below
        a fraction of its value at ``x_e`` (:data:`smib_analysis.simulate.LAW_SINGULAR_RATIO`).
        Default: none (``g31`` and ``g42`` are guarded for every law through ``|x3|``, ``|x3 + x4|``).
        """
        return ()

    @cached_property
    def _numeric_denominators(self):
        dens = [e for _, e in self.singular_denominators()]
        if not dens:
            return None
        return compile_expressions(dens, [S.X, S.PARAM_ORDER, self.gain_symbols], "math")

    def denominator_function(self):
        """Compiled ``fn(x, p, k) -> list`` of :meth:`singular_denominators`, or ``None`` when there are none."""
        return self._numeric_denominators

    def lyapunov_rate_claim(self) -> sp.Expr | None:
        """The closed-loop ``dV/dt`` the design claims (``None`` if it claims none)."""
        return None

    def lyapunov_rate(self, lag: str = DEFAULT_LAG, convention: str = DEFAULT_CONVENTION) -> sp.Expr:
        """The actual closed-loop ``dV/dt = grad V . (f + g u)`` on the derived model (unsimplified)."""
        f, g = design_model(lag, convention)
        return closed_loop_rate(self.lyapunov(), f, g, self.law(lag, convention))

    # ------------------------------------------------------------- numeric
    @cached_property
    def _numeric_law(self):
        return compile_expressions(self.law(), [S.X, S.PARAM_ORDER, self.gain_symbols], "math")

    def law_function(self):
        """Compiled ``fn(x, p, k) -> [v1, v2]`` with ``p`` = :data:`~smib_analysis.symbols.PARAM_ORDER` values and ``k`` the gains."""
        return self._numeric_law

    def numeric_law(self, params):
        """A function ``u(x) -> (u_f/T'_0, u_r/T_r)`` (pu/s) for plant parameters ``params``.

        Parameters
        ----------
        params : PlantParameters
            The parameters the controller's formulas use (nominal values).
        """
        fn = self._numeric_law
        p = S.parameter_vector(params)
        k = self.gains.values()
        return lambda x: fn(x, p, k)
