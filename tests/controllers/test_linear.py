"""Linear comparison designs (smib_analysis.controllers.linear)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from smib_analysis import linear as L
from smib_analysis import model
from smib_analysis import symbols as S
from smib_analysis.controllers import get_controller
from smib_analysis.controllers.linear import plant_x_linearisation
from smib_analysis.parameters import PlantParameters

NOMINAL = PlantParameters.paper()
LINEAR = ("linearised_backstepping_like", "lqr", "conventional")


@pytest.mark.parametrize("name", LINEAR)
def test_law_uses_only_states_parameters_and_gains(name):
    c = get_controller(name)
    assert c.provenance == "linear comparison design (not in the paper)"
    allowed = set(S.X) | set(S.PARAM_ORDER) | set(c.gain_symbols)
    assert c.law().free_symbols <= allowed


@pytest.mark.parametrize("name", LINEAR)
def test_x_and_physical_linearisations_have_the_same_eigenvalues(name):
    c = get_controller(name)
    phys = np.sort_complex(np.linalg.eigvals(L.closed_loop_statespace(c, NOMINAL).A))
    xco = np.sort_complex(np.linalg.eigvals(c.closed_loop_x_matrix()))
    assert np.max(np.abs(phys - xco)) < 1e-8 * np.max(np.abs(xco))
    assert np.max(phys.real) < 0


@pytest.mark.parametrize("name", ["lqr", "conventional"])
def test_local_lyapunov_rate_is_minus_squared_norm(name):
    c = get_controller(name)
    V = c.lyapunov()
    f, g = model.derived_fg()
    xdot = sp.Matrix(f) + sp.Matrix(g) * sp.Matrix(c.law())
    vdot = (sp.Matrix([V]).jacobian(sp.Matrix(S.X)) * xdot)[0, 0]
    vals = S.parameter_values(NOMINAL)
    vals.update(c.gains.substitution())
    vdot = vdot.xreplace(S.DEFINITIONS).xreplace(vals)
    hess = np.array(sp.hessian(V, S.X).xreplace(vals), dtype=float)
    assert np.all(np.linalg.eigvalsh(hess) > 0)
    rng = np.random.default_rng(1)
    for _ in range(3):
        d = rng.normal(size=4)
        eps = 1e-5
        x = {S.x1: eps * d[0], S.x2: eps * d[1], S.x3: NOMINAL.P_m + eps * d[2], S.x4: eps * d[3]}
        assert float(vdot.xreplace(x)) / (-eps ** 2 * d @ d) == pytest.approx(1.0, rel=1e-3)


def test_lqr_gain_solves_the_riccati_equation():
    import scipy.linalg

    c = get_controller("lqr")
    f, g = model.derived_fg()
    A, B, _ = plant_x_linearisation(f, g, NOMINAL)
    Q, R = c.weights()
    P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    assert np.allclose(c.feedback_matrix(f, g), np.linalg.solve(R, B.T @ P), rtol=1e-8, atol=1e-10)


def test_conventional_regulates_voltage_in_the_right_direction():
    # a voltage below V_t0 must raise both u_f and u_r (more field, more capacitive SVC)
    c = get_controller("conventional")
    law = c.numeric_law(NOMINAL)
    eq = NOMINAL.equilibrium()
    base = np.array(law(eq.x))
    low = np.array(law((0.0, 0.0, 0.95 * NOMINAL.P_m, 0.0)))  # less E at the same angle: lower V_t
    assert low[0] > base[0] and low[1] > base[1]
