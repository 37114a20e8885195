"""Linearisation of the two-area system (smib_analysis.systems.two_area_linear): python-control objects, the
SVC pole, modes named by participation, ANDES's eigenvalues.

Tests marked ``andes`` compare with ANDES 2.0 (extra ``validate``) and are skipped without it."""

import numpy as np
import pytest

from smib_analysis.systems import two_area_linear as TL
from smib_analysis.systems.two_area import TwoAreaSystem


def test_open_loop_statespace_is_python_control(system):
    import control
    sys = TL.open_loop_statespace(system)
    assert isinstance(sys, control.StateSpace) and sys.nstates == 13 and sys.ninputs == 9
    assert sys.state_labels[-1] == "B_L"


def test_svc_pole_is_minus_one_over_tr_and_leaves_the_machine_modes_alone():
    lam = {}
    for bus, t_r in ((8, 0.02), (7, 0.2)):
        s = TwoAreaSystem(svc_bus=bus, T_r=t_r)
        ev = np.linalg.eigvals(s.jacobians()[0])
        assert np.min(np.abs(ev + 1 / t_r)) < 1e-9
        ev = ev[(np.abs(ev + 1 / t_r) > 1e-9) & (np.abs(ev) > TL.ZERO_TOL)]  # the zero pair: rounding only
        lam[bus] = np.sort_complex(ev)
    assert lam[7].size == 10 and np.max(np.abs(lam[7] - lam[8])) < 1e-9  # B_sh = 0 at x_e: the same network


def test_modes_named_by_participation(system):
    _, modes = TL.two_area_modes(system)
    names = [m.name for m in modes]
    assert names.count("inter-area") == 1 and names.count("local, area 1") == 1
    assert names.count("local, area 2") == 1 and names.count("SVC") == 1 and names.count("field") == 2
    osc = {m.name: m for m in modes if m.kind == "electromechanical" and m.eigenvalue.imag > 0}
    # Kundur (Sec. 12.8): the inter-area mode is the slowest swing; each local mode lives in its own area
    assert osc["inter-area"].frequency_hz < min(osc["local, area 1"].frequency_hz, osc["local, area 2"].frequency_hz)
    assert set(osc["local, area 1"].machines) == {1, 2} and set(osc["local, area 2"].machines) == {3, 4}


@pytest.mark.andes
@pytest.mark.parametrize("tol,bound", [(1e-12, 1e-11), (1e-6, 1e-8)])
def test_open_loop_eigenvalues_equal_andes_eig_of_flux_decay_genrou(system, tol, bound):
    from scipy.optimize import linear_sum_assignment

    from smib_analysis.systems import andes_reference as R
    mu, names, _ = R.andes_eigenvalues(tol=tol)
    assert len(mu) == 24  # 4 x (delta, omega, e'q, e'd, e''d, e''q)
    lam = np.linalg.eigvals(system.jacobians()[0])
    svc = np.abs(lam + 1 / system.T_r) < 1e-9
    assert svc.sum() == 1
    ours = np.concatenate([lam[~svc], R.decoupled_eigenvalues()])
    cost = np.abs(ours[:, None] - mu[None, :])
    r, c = linear_sum_assignment(cost)
    moving = np.abs(ours[r]) > TL.ZERO_TOL  # the angle-reference pair is zero up to rounding in both
    assert moving.sum() == 22
    assert np.max(cost[r, c][moving]) <= bound
    assert np.max(np.abs(mu[c][~moving])) < TL.ZERO_TOL


@pytest.mark.andes
def test_participation_factors_equal_those_of_andes_state_matrix(system):
    # modal.py on ANDES's own state matrix (24 states, omega in pu: participation is scale invariant)
    from smib_analysis.modal import modal_analysis
    from smib_analysis.systems import andes_reference as R
    mu, names, ss = R.andes_eigenvalues()
    theirs = modal_analysis(np.array(ss.EIG.As), states=[str(n) for n in names])
    ours, named = TL.two_area_modes(system)
    assert [str(n).split()[0] for n in names[:12]] == ["delta"] * 4 + ["omega"] * 4 + ["e1q"] * 4
    checked = 0
    for m in named:
        if m.kind == "electromechanical" and m.eigenvalue.imag > 0:
            i = int(np.argmin(np.abs(ours.eigenvalues - m.eigenvalue)))
            j = int(np.argmin(np.abs(theirs.eigenvalues - m.eigenvalue)))
            assert np.max(np.abs(ours.participation[:12, i] - theirs.participation[:12, j])) < 1e-8
            assert np.max(theirs.participation[12:, j]) < 1e-12  # the decoupled flux states take no part
            checked += 1
    assert checked == 3
