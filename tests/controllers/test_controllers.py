"""Every registered controller: symbolic vs numeric law, and V-dot along a simulated closed loop.

Parametrised over :data:`smib_analysis.controllers.REGISTRY`, so a new entry is tested automatically.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from smib_analysis import model
from smib_analysis import symbols as S
from smib_analysis.codegen import compile_expressions
from smib_analysis.controllers import REGISTRY, get_controller
from smib_analysis.parameters import PlantParameters

NAMES = tuple(REGISTRY)
P = PlantParameters()
#: controllers whose printed Lyapunov-rate claim is known to be false (Appendix, after (26))
CLAIM_FALSE = {"backstepping"}


def _points(n=5, seed=7):
    rng = np.random.default_rng(seed)
    de = P.delta_e
    return np.column_stack([rng.uniform(0.1 - de, 1.4 - de, n), rng.uniform(-1, 1, n),
                            rng.uniform(0.5, 1.5, n), rng.uniform(-0.2, 0.2, n)])


@pytest.mark.parametrize("name", NAMES)
def test_registry_entry_is_complete(name):
    c = get_controller(name)
    assert c.name == name and c.label and c.provenance
    assert c.gains == c.gains_type()
    allowed = set(S.X) | set(S.PARAM_ORDER) | set(S.DEFINITIONS) | set(c.gain_symbols)
    assert c.law().free_symbols <= allowed
    assert c.lyapunov().free_symbols <= allowed


@pytest.mark.parametrize("name", NAMES)
def test_numeric_law_equals_symbolic_law(name):
    c = get_controller(name)
    law = S.expand_definitions(c.law())
    vals = {**S.parameter_values(P), **c.gains.substitution()}
    base = law.xreplace({k: sp.Float(v, 30) for k, v in vals.items()})
    u = c.numeric_law(P)
    for x in _points():
        sym = np.array([complex(e.xreplace(dict(zip(S.X, map(sp.Float, x)))).evalf(20)) for e in base])
        assert np.all(np.abs(sym.imag) < 1e-12)
        num = np.array(u(x), dtype=float)
        assert np.allclose(num, sym.real, rtol=1e-9, atol=1e-12), (x, num, sym)


def _closed_loop(c):
    f, g = model.derived_fg()
    fg = compile_expressions([*f, *g], [S.X, S.PARAM_ORDER], "math")
    p = S.parameter_vector(P)
    u = c.numeric_law(P)

    def rhs(_t, x):
        v = fg(x, p)
        w = u(x)
        return [v[i] + v[4 + 2 * i] * w[0] + v[5 + 2 * i] * w[1] for i in range(4)]
    return rhs


def _rates(c, claim=False):
    args = [S.X, S.PARAM_ORDER, c.gain_symbols]
    V = compile_expressions(c.lyapunov(), args, "math")
    rate = c.lyapunov_rate_claim() if claim else c.lyapunov_rate()
    Vd = compile_expressions(rate, args, "math")
    p, k = S.parameter_vector(P), c.gains.values()
    return (lambda x: V(x, p, k)[0]), (lambda x: Vd(x, p, k)[0])


def _fd_and_symbolic(name, claim=False):
    c = get_controller(name)
    rhs = _closed_loop(c)
    x0 = np.array(P.equilibrium().x) + np.array([0.15, 0.4, 0.06, -0.03])
    h, times = 1e-4, (0.05, 0.12, 0.2)
    t_eval = np.array(sorted(t + j * h for t in times for j in (-2, -1, 0, 1, 2)))
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), x0, method="DOP853", t_eval=t_eval, rtol=1e-13, atol=1e-13)
    assert sol.success
    V, Vd = _rates(c, claim)
    vals = np.array([V(x) for x in sol.y.T]).reshape(len(times), 5)
    fd = (vals[:, 0] - 8 * vals[:, 1] + 8 * vals[:, 3] - vals[:, 4]) / (12 * h)
    sym = np.array([Vd(sol.y[:, 5 * i + 2]) for i in range(len(times))])
    return fd, sym


@pytest.mark.parametrize("name", NAMES)
def test_finite_difference_of_v_matches_symbolic_rate(name):
    fd, sym = _fd_and_symbolic(name)
    rel = np.max(np.abs(fd - sym)) / np.max(np.abs(sym))
    assert rel < 1e-6, (fd, sym)


@pytest.mark.parametrize("name", [n for n in NAMES if get_controller(n).lyapunov_rate_claim() is not None])
def test_claimed_rate_along_trajectory(name):
    fd, claim = _fd_and_symbolic(name, claim=True)
    rel = np.max(np.abs(fd - claim)) / np.max(np.abs(fd))
    if name in CLAIM_FALSE:
        assert rel > 1e-3, "the printed claim -sum c_i e_i^2 should be false for (19)"
    else:
        assert rel < 1e-6, (fd, claim)


def _jacobian_at_xe(name):
    rhs = _closed_loop(get_controller(name))
    xe = np.array(P.equilibrium().x)
    J = np.zeros((4, 4))
    for j in range(4):
        h = 1e-6 * max(1.0, abs(xe[j]))
        d = np.zeros(4)
        d[j] = h
        J[:, j] = (np.array(rhs(0, xe + d)) - np.array(rhs(0, xe - d))) / (2 * h)
    return J


def test_ii_default_gains_give_the_small_signal_poles_of_law_16():
    # hand-derived: (16) with c = 10 has char. polynomial (s + 10)^2 (s^2 + 11 s + 13)
    expected = np.polymul(np.polymul([1, 10], [1, 10]), [1, 11, 13])
    for name in ("backstepping_like", "immersion_invariance"):
        coeffs = np.poly(_jacobian_at_xe(name))
        assert np.allclose(coeffs, expected, rtol=1e-5), (name, coeffs)


def test_backstepping_gains_are_the_appendix_values():
    g = get_controller("backstepping").gains
    assert (g.c1, g.c2, g.c3, g.c4) == (20.0, 2.0, 20.0, 20.0)


def test_ii_label_says_reconstruction():
    c = get_controller("immersion_invariance")
    assert "reconstruction" in c.label and "[15]" in c.label


def test_lookup_finds_builtin_and_user_controllers_alike():
    import pathlib

    from smib_analysis.controllers import REGISTRY, Lqr, lookup
    from smib_analysis.errors import SmibInputError
    assert lookup("lqr") is Lqr and lookup(Lqr()) is Lqr and lookup(Lqr) is Lqr
    assert lookup(None) is None and lookup("open_loop") is None
    assert lookup("no_such_law", load=False) is None
    with pytest.raises(SmibInputError, match="no_such_law"):
        lookup("no_such_law")
    spec = str(pathlib.Path(__file__).parents[2] / "examples" / "controllers" / "pss_avr.py") + ":PssAvr"
    cls = lookup(spec)  # imported now, then known by its name without loading
    assert cls.__name__ == "PssAvr" and cls.name not in REGISTRY
    assert lookup(cls.name, load=False) is cls
