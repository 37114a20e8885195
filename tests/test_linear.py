"""Exact linearisation (smib_analysis.linear), modal analysis and the law (16) z-result."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest
import sympy as sp

from smib_analysis import linear as L
from smib_analysis import zdynamics as Z
from smib_analysis.controllers import REGISTRY, get_controller
from smib_analysis.controllers.backstepping_like import BacksteppingLikeGains
from smib_analysis.errors import SmibInputError
from smib_analysis.modal import modal_analysis
from smib_analysis.parameters import PlantParameters

NOMINAL = PlantParameters.paper()
SYSTEMS = ("open_loop",) + tuple(REGISTRY)


def _system(name, params=NOMINAL, **kw):
    if name == "open_loop":
        return L.open_loop_statespace(params, **kw), L.open_loop_system(params, **kw)
    c = get_controller(name)
    return L.closed_loop_statespace(c, params, **kw), L.closed_loop_system(c, params, **kw)


def _central(sys, x, h):
    """Central differences from two one-sided control.linearize calls (eps = +h and -h)."""
    fwd = control.linearize(sys, x, [0.0], eps=h)
    bwd = control.linearize(sys, x, [0.0], eps=-h)
    return [(getattr(fwd, m) + getattr(bwd, m)) / 2 for m in "ABCD"]


def _rel(a, b):
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


@pytest.mark.parametrize("name", SYSTEMS)
def test_exact_jacobian_agrees_with_central_differences(name):
    ss, nl = _system(name)
    x = np.array(NOMINAL.equilibrium().physical)
    num = _central(nl, x, 1e-5)
    for m, ref in zip("ABC", num):
        assert _rel(np.asarray(getattr(ss, m)), ref) < 1e-6, m
    assert np.allclose(ss.D, 0.0) and np.allclose(num[3], 0.0, atol=1e-9)
    assert ss.state_labels == list(L.STATE_NAMES) and ss.output_labels == list(L.OUTPUT_NAMES)


def test_exact_jacobian_agrees_off_design_at_the_moved_equilibrium():
    c = get_controller("backstepping_like")
    plant = NOMINAL.replace(X_L=0.3, P_m=1.1)
    x = L.closed_loop_equilibrium(c, plant, design_params=NOMINAL)
    ss = L.closed_loop_statespace(c, plant, design_params=NOMINAL, at=x)
    nl = L.closed_loop_system(c, plant, design_params=NOMINAL)
    assert np.max(np.abs(nl._rhs(0, x, [0.0]))) < 1e-9
    assert _rel(ss.A, _central(nl, x, 1e-5)[0]) < 1e-6
    # the equilibrium really moved
    assert abs(x[0] - NOMINAL.delta_e) > 1e-3


@pytest.mark.parametrize("name", SYSTEMS)
def test_equilibrium_is_held_at_the_design_point(name):
    _, nl = _system(name)
    x = np.array(NOMINAL.equilibrium().physical)
    assert np.max(np.abs(nl._rhs(0, x, [0.0]))) < 1e-9


def test_input_matrix_is_one_over_m_on_omega():
    ss, _ = _system("open_loop")
    assert np.allclose(ss.B.ravel(), [0.0, 1.0 / NOMINAL.M, 0.0, 0.0], rtol=1e-14)


def test_open_loop_svc_pole_is_minus_one_over_tr_for_each_reading():
    for reading, ss in L.open_loop_by_tr_reading().items():
        lam = np.linalg.eigvals(ss.A)
        tr = PlantParameters.paper(reading).T_r
        assert np.min(np.abs(lam + 1.0 / tr)) < 1e-9


def test_printed_lag_gives_an_unstable_open_loop():
    ss = L.open_loop_statespace(NOMINAL, lag="printed")
    assert np.max(np.linalg.eigvals(ss.A).real) == pytest.approx(1.0 / NOMINAL.T_r, rel=1e-9)


# ------------------------------------------------------------------ modal
@pytest.mark.parametrize("name", SYSTEMS)
def test_participation_factors_of_each_mode_sum_to_one(name):
    r = modal_analysis(_system(name)[0])
    assert np.allclose(r.participation.sum(axis=0), 1.0, atol=1e-12)
    assert np.allclose(r.participation_complex.sum(axis=0), 1.0, atol=1e-9)
    assert np.allclose(r.left @ r.right, np.eye(4), atol=1e-9)


@pytest.mark.parametrize("name", ["open_loop", "lqr", "conventional"])
def test_electromechanical_mode_is_dominated_by_delta_or_omega(name):
    r = modal_analysis(_system(name)[0])
    pairs = [m for m in r.modes if m.oscillatory]
    assert len(pairs) == 1
    em = pairs[0]
    assert em.label == "electromechanical"
    assert r.states[int(np.argmax(r.participation[:, em.indices[0]]))] in ("delta", "omega")


def test_participation_factors_of_hand_examples():
    # triangular: each mode belongs to one state (hand-derived left/right eigenvectors)
    r = modal_analysis([[-1.0, 5.0], [0.0, -3.0]], states=["a", "b"])
    assert np.allclose(r.participation, np.eye(2), atol=1e-12)
    # companion form x'' + c x' + k x = 0: |lambda + c| = |lambda| -> both states 1/2
    r = modal_analysis([[0.0, 1.0], [-9.0, -2.0]], states=["delta", "omega"])
    assert np.allclose(r.participation, 0.5, atol=1e-12)
    assert len(r.modes) == 1 and r.modes[0].eigenvalue.imag > 0


@pytest.mark.parametrize("name", ["open_loop", "conventional"])
def test_damping_and_wn_agree_with_control_damp(name):
    ss = _system(name)[0]
    r = modal_analysis(ss)
    wn, zeta, poles = control.damp(ss, doprint=False)
    for lam, w, z in zip(r.eigenvalues, r.wn, r.zeta):
        k = int(np.argmin(np.abs(poles - lam)))
        assert w == pytest.approx(wn[k], rel=1e-12) and z == pytest.approx(zeta[k], rel=1e-10, abs=1e-12)


# --------------------------------------------------------- law (16) is linear in z
def test_law16_closed_loop_is_exactly_linear_in_z():
    assert all(sp.simplify(e) == 0 for e in Z.z_residual())
    assert sp.simplify(Z.z_matrix_derived() - Z.z_matrix()) == sp.zeros(4, 4)


def test_characteristic_polynomial_has_only_gain_symbols():
    p = Z.characteristic_polynomial()
    assert p.free_symbols == {Z.s, *BacksteppingLikeGains.symbols()}
    c1, c2, c3 = BacksteppingLikeGains.symbols()
    # hand-expanded det(sI - A_z) at c1 = c2 = c3 = 1: (s+1)^2 (s^2 + 2s + 3) + ... checked via roots below
    assert sp.Poly(p, Z.s).LC() == 1 and sp.Poly(p, Z.s).degree() == 4
    assert sp.expand(p.subs({c1: 0, c2: 0, c3: 0})) == Z.s ** 4 + Z.s ** 3 + 3 * Z.s ** 2


def _poly_roots(gains):
    """Roots of det(sI - A_z), exact rational coefficients, exact root isolation (CRootOf, repeated roots are fine)."""
    c = {k: sp.Rational(str(v)) for k, v in zip(BacksteppingLikeGains.symbols(), gains)}
    roots = [r.evalf(30) for r in sp.Poly(Z.characteristic_polynomial().subs(c), Z.s).all_roots()]
    return np.sort_complex(np.array([complex(r) for r in roots]))


@pytest.mark.parametrize("gains", [(10.0, 10.0, 10.0), (4.0, 7.0, 13.0)])
def test_law16_eigenvalues_are_the_same_at_three_operating_points(gains):
    ctrl = get_controller("backstepping_like", BacksteppingLikeGains(*gains))
    points = [NOMINAL, NOMINAL.replace(P_m=0.6, delta_e=0.3, H=3.0),
              NOMINAL.replace(P_m=1.3, delta_e=0.9, X_L=0.35, D=0.0)]
    eigs = [np.sort_complex(np.linalg.eigvals(L.closed_loop_statespace(ctrl, p).A)) for p in points]
    ref = _poly_roots(gains)
    for e in eigs:
        assert np.max(np.abs(e - eigs[0])) < 1e-9
        assert np.max(np.abs(e - ref)) < 1e-9 * max(1.0, np.max(np.abs(ref)))


def test_law16_eigenvalues_unchanged_by_an_unknown_pm_step():
    ctrl = get_controller("backstepping_like")
    plant = NOMINAL.replace(P_m=1.1)
    x = L.closed_loop_equilibrium(ctrl, plant, design_params=NOMINAL)
    e = np.sort_complex(np.linalg.eigvals(L.closed_loop_statespace(ctrl, plant, design_params=NOMINAL, at=x).A))
    assert np.max(np.abs(e - _poly_roots((10.0, 10.0, 10.0)))) < 1e-8
    # dz/dt = A_z z + w: the true dx2/dt exceeds the law's estimate by d = dP_m/M, which enters
    # dz2/dt directly and dz3/dt, dz4/dt through the (c1 + 1 - D/M) dx2/dt / 2 term of (12):
    # w = d (0, 1, k, k), k = (c1 + 1 - D/M)/2 (hand-derived); equilibrium z = -A_z^-1 w
    A = np.array(Z.z_matrix().subs(dict.fromkeys(BacksteppingLikeGains.symbols(), 10)), dtype=float)
    d, k = 0.1 / NOMINAL.M, (10.0 + 1.0 - NOMINAL.D / NOMINAL.M) / 2
    z = np.linalg.solve(A, -d * np.array([0.0, 1.0, k, k]))
    assert x[0] - NOMINAL.delta_e == pytest.approx(z[0], rel=1e-8)


def test_linearised_law16_has_the_same_jacobian_as_law16():
    a = L.closed_loop_statespace(get_controller("backstepping_like"), NOMINAL).A
    b = L.closed_loop_statespace(get_controller("linearised_backstepping_like"), NOMINAL).A
    assert _rel(b, a) < 1e-12


def test_bad_options_raise_input_errors():
    with pytest.raises(SmibInputError):
        L.open_loop_statespace(NOMINAL, lag="nope")
    with pytest.raises(SmibInputError):
        L.closed_loop_statespace(get_controller("lqr"), NOMINAL, measurement="psychic")


@pytest.mark.parametrize("measurement", ["measured", "nominal", "oracle"])
@pytest.mark.parametrize("name", ["backstepping_like", "immersion_invariance", "lqr"])
def test_every_measurement_model_linearises_exactly_off_design(name, measurement):
    """A, B, C of each measurement model agree with central differences of the NonlinearIOSystem."""
    plant = NOMINAL.replace(X_L=0.25, P_m=1.05)
    kw = dict(design_params=NOMINAL, measurement=measurement)
    c = get_controller(name)
    x = L.closed_loop_equilibrium(c, plant, **kw)
    ss = L.closed_loop_statespace(c, plant, at=x, **kw)
    num = _central(L.closed_loop_system(c, plant, **kw), x, 1e-5)
    for m, ref in zip("ABC", num):
        assert _rel(np.asarray(getattr(ss, m)), ref) < 1e-6, m


def test_oracle_law_sees_the_pm_step_and_measured_does_not():
    """Only under oracle does dP_m enter the law: B differs beyond the plant's 1/M on omega."""
    c = get_controller("backstepping_like")
    b_meas = np.asarray(L.closed_loop_statespace(c, NOMINAL).B).ravel()
    b_orc = np.asarray(L.closed_loop_statespace(c, NOMINAL, measurement="oracle").B).ravel()
    assert np.allclose(b_meas, [0, 1 / NOMINAL.M, 0, 0], rtol=1e-12, atol=0)
    assert np.max(np.abs(b_orc - b_meas)) > 1e-3


def test_cli_linear_json(capsys):
    from smib_analysis.cli import main

    assert main(["linear", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) == set(SYSTEMS)
    for d in data.values():
        assert len(d["eigenvalues"]) == 4 and len(d["participation"]) == 4
        assert all(re < 0 for re, _ in d["eigenvalues"])
        assert {"eigenvalues", "damping", "wn", "participation", "modes"} <= set(d)
    assert main(["linear", "--tr-reading", "third"]) == 2


def test_statespace_data_is_made_without_python_control_and_is_the_systems_definition():
    """The pipeline and the sweeps keep the matrices only: made in a process that never imports python-control,
    they are the matrices and labels of the python-control systems built here."""
    import subprocess
    import sys
    code = ("import json, sys\nfrom smib_analysis import linear as L\nfrom smib_analysis.controllers import get_controller\n"
            "from smib_analysis.parameters import PlantParameters\np = PlantParameters.paper()\n"
            "out = {'open_loop': L.open_loop_statespace_data(p),\n"
            "       'backstepping_like': L.closed_loop_statespace_data(get_controller('backstepping_like'), p,"
            " measurement='nominal')}\n"
            "print(json.dumps({n: {k: (v.tolist() if hasattr(v, 'tolist') else v) for k, v in d.items()}"
            " for n, d in out.items()}))\nprint('control' in sys.modules)\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    lines = res.stdout.strip().splitlines()
    assert lines[-1] == "False"
    got = json.loads(lines[-2])
    systems = {"open_loop": L.open_loop_statespace(NOMINAL),
               "backstepping_like": L.closed_loop_statespace(get_controller("backstepping_like"), NOMINAL,
                                                             measurement="nominal")}
    for n, sys_ in systems.items():
        d = got[n]
        for m in "ABCD":
            assert np.array_equal(np.array(d[m]), getattr(sys_, m)), (n, m)
        assert (d["states"], d["inputs"], d["outputs"], d["name"], d["dt"]) == (
            sys_.state_labels, sys_.input_labels, sys_.output_labels, sys_.name, sys_.dt)
