"""SymPy symbols of the paper, created once and named as in the paper.

Physical states: ``delta`` (rad), ``omega`` (rad/s), ``E`` (pu), ``B_L`` (pu).
Paper states: ``x1 = delta - delta_e`` (rad), ``x2 = omega - omega_s`` (rad/s),
``x3 = P_e`` (pu), ``x4 = P_svc`` (pu).  Inputs: ``u_f`` (pu), ``u_r`` (pu).

Parameters are plain symbols; :data:`PARAMETER_SYMBOLS` maps each field of
:class:`smib_analysis.parameters.PlantParameters` (plus the derived ``M``,
``omega_s``) to its symbol, and :func:`parameter_values` gives the numeric
substitution dictionary.  Aggregates of the paper (``X'_dSigma``, ``X_dSigma``,
``X_1``, ``X_2``, ``a``, ``b``) are kept as symbols for transcription, with
their definitions in :data:`DEFINITIONS`.

The symbols are created on the first access to any of them (PEP 562): importing this module
imports no SymPy (a warm ``simulate`` reads its generated code from the cache and needs none).
"""

from __future__ import annotations

from .parameters import PARAMETER_FIELDS, parameter_vector

__all__ = [
    "delta", "omega", "E", "B_L", "x1", "x2", "x3", "x4", "X", "PHYS",
    "u_f", "u_r", "v1", "v2",
    "omega_s", "D", "H", "M", "T0", "T_r", "V", "X_d", "X_dp", "X_T", "X_L",
    "delta_e", "P_m", "B_L0", "B_C",
    "X_dSp", "X_dS", "X1", "X2", "a", "b", "t",
    "PARAMETER_SYMBOLS", "DEFINITIONS", "expand_definitions", "parameter_values",
    "PARAM_ORDER", "PARAM_FIELDS", "parameter_vector",
]

_NAMES = frozenset(__all__) - {"expand_definitions", "parameter_values", "PARAM_FIELDS", "parameter_vector"}
_DEFINED = False


def _define() -> None:
    """Create every symbol of :data:`__all__` in this module's namespace (once; imports SymPy)."""
    global _DEFINED, delta, omega, E, B_L, PHYS, x1, x2, x3, x4, X, u_f, u_r, v1, v2, t
    global omega_s, D, H, M, T0, T_r, V, X_d, X_dp, X_T, X_L, delta_e, P_m, B_L0, B_C
    global X_dSp, X_dS, X1, X2, a, b, PARAMETER_SYMBOLS, DEFINITIONS, PARAM_ORDER
    if _DEFINED:
        return
    import sympy as sp

    _pos = dict(real=True, positive=True)

    # physical states
    delta = sp.Symbol("delta", real=True)
    omega = sp.Symbol("omega", real=True)
    E = sp.Symbol("E", real=True)
    B_L = sp.Symbol("B_L", real=True)
    PHYS = (delta, omega, E, B_L)

    # paper states
    x1, x2, x3, x4 = sp.symbols("x1 x2 x3 x4", real=True)
    X = (x1, x2, x3, x4)

    # inputs; v1 = u_f/T'_0 and v2 = u_r/T_r are the paper's u(x)
    u_f = sp.Symbol("u_f", real=True)
    u_r = sp.Symbol("u_r", real=True)
    v1 = sp.Symbol("v1", real=True)
    v2 = sp.Symbol("v2", real=True)

    t = sp.Symbol("t", real=True)

    # parameters
    omega_s = sp.Symbol("omega_s", **_pos)
    D = sp.Symbol("D", real=True, nonnegative=True)
    H = sp.Symbol("H", **_pos)
    M = sp.Symbol("M", **_pos)
    T0 = sp.Symbol("T'_0", **_pos)
    T_r = sp.Symbol("T_r", **_pos)
    V = sp.Symbol("V_inf", **_pos)
    X_d = sp.Symbol("X_d", **_pos)
    X_dp = sp.Symbol("X'_d", **_pos)
    X_T = sp.Symbol("X_T", real=True, nonnegative=True)
    X_L = sp.Symbol("X_L", **_pos)
    delta_e = sp.Symbol("delta_e", **_pos)
    P_m = sp.Symbol("P_m", **_pos)
    B_L0 = sp.Symbol("B_L0", real=True, nonnegative=True)
    B_C = sp.Symbol("B_C", real=True, nonnegative=True)

    # aggregates used in the paper's printed formulas
    X_dSp = sp.Symbol("X'_dSigma", **_pos)
    X_dS = sp.Symbol("X_dSigma", **_pos)
    X1 = sp.Symbol("X_1", **_pos)
    X2 = sp.Symbol("X_2", **_pos)
    a = sp.Symbol("a", **_pos)
    b = sp.Symbol("b", **_pos)

    #: field name of PlantParameters (or derived property) -> symbol
    PARAMETER_SYMBOLS = {
        "omega_s": omega_s, "D": D, "M": M, "T_d0": T0, "T_r": T_r, "V_inf": V,
        "X_d": X_d, "X_d_prime": X_dp, "X_T": X_T, "X_L": X_L, "delta_e": delta_e,
        "P_m": P_m, "B_L0": B_L0, "B_C": B_C,
    }

    #: aggregate symbol -> its definition in base parameters (paper, Section 2 and (5))
    DEFINITIONS = {
        X_dSp: X_dp + X_T + X_L,
        X_dS: X_d + X_T + X_L,
        X1: X_dp + X_T,
        X2: X_L,
        a: (X_d + X_T + X_L) / ((X_dp + X_T + X_L) * T0),
        b: ((X_d + X_T + X_L) - (X_dp + X_T + X_L)) / ((X_dp + X_T + X_L) * T0) * V,
    }

    #: order of the parameter vector passed to generated numeric functions: the symbols of
    #: :data:`smib_analysis.parameters.PARAMETER_FIELDS`, in that order
    PARAM_ORDER = tuple(PARAMETER_SYMBOLS[f] for f in PARAMETER_FIELDS)
    _DEFINED = True


def __getattr__(name):
    if name in _NAMES:
        _define()
        return globals()[name]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | _NAMES)


def expand_definitions(expr):
    """Replace the aggregates ``X'_dSigma, X_dSigma, X_1, X_2, a, b`` by their definitions."""
    _define()
    return expr.xreplace(DEFINITIONS)


def parameter_values(params) -> dict:
    """Numeric substitution dict ``{symbol: value}`` for a :class:`PlantParameters`.

    Includes the derived ``omega_s`` (rad/s), ``M`` (s^2/rad) and the aggregates.
    """
    _define()
    vals = {PARAMETER_SYMBOLS[k]: float(v) for k, v in params.as_dict().items()
            if k in PARAMETER_SYMBOLS}
    vals[omega_s] = params.omega_s
    vals[M] = params.M
    vals[X_dSp] = params.X_dS_prime
    vals[X_dS] = params.X_dS
    vals[X1] = params.X1
    vals[X2] = params.X2
    vals[a] = params.a
    vals[b] = params.b
    return vals


#: the PlantParameters field (or derived property) of each entry of :data:`PARAM_ORDER`
PARAM_FIELDS = PARAMETER_FIELDS
