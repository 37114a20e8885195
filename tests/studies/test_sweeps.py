"""Eigenvalue sweeps (smib_analysis.studies.sweeps)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from smib_analysis.controllers import get_controller
from smib_analysis.errors import SmibInputError
from smib_analysis.studies.sweeps import eigenvalue_sweep, plot_sweep


@pytest.fixture(scope="module")
def pm_sweep():
    ctrls = [get_controller(n) for n in ("backstepping_like", "lqr")]
    return eigenvalue_sweep("P_m", [0.9, 1.0, 1.1], controllers=ctrls)


def test_sweep_shapes_and_nominal_point(pm_sweep):
    r = pm_sweep
    assert r.systems == ("open_loop", "backstepping_like", "lqr")
    assert r.eigenvalues.shape == (3, 3, 4) and r.converged.all()
    # the nominal point keeps the design equilibrium delta_e
    assert r.equilibria[1, 1, 0] == pytest.approx(r.metadata["nominal"]["delta_e"], abs=1e-10)
    # an unknown P_m step moves the equilibrium angle but not law (16)'s eigenvalues
    assert abs(r.equilibria[1, 2, 0] - r.equilibria[1, 0, 0]) > 0.1
    assert np.max(np.abs(r.eigenvalues[1] - r.eigenvalues[1, 1])) < 1e-8
    assert np.ptp(r.eigenvalues[2].real) > 1e-3  # the LQR poles do move


def test_sweep_export_and_plot(pm_sweep, tmp_path):
    text = pm_sweep.to_json(tmp_path / "s.json")
    csv_text = pm_sweep.to_csv(tmp_path / "s.csv")
    # the export protocol of every result: the text is returned, and written to the path when given
    assert text == (tmp_path / "s.json").read_text() == pm_sweep.to_json()
    assert csv_text == (tmp_path / "s.csv").read_text() == pm_sweep.to_csv()
    data = json.loads((tmp_path / "s.json").read_text())
    assert data["parameter"] == "P_m" and len(data["eigenvalues"][0]) == 3
    assert len((tmp_path / "s.csv").read_text().splitlines()) == 1 + 3 * 3 * 4
    fig = plot_sweep(pm_sweep)
    ax_map, ax_re = fig.axes[:2]
    assert "1/s" in ax_map.get_xlabel() and "pu" in ax_re.get_xlabel()


def test_sweep_records_points_without_equilibrium():
    r = eigenvalue_sweep("P_m", [1.0, 0.3], controllers=[get_controller("backstepping_like")])
    # a -0.7 pu unknown step would need delta < 0 under law (16): no admissible equilibrium
    assert r.converged[1].tolist() == [True, False] and np.isnan(r.eigenvalues[1, 1]).all()


def test_sweep_rejects_bad_input():
    with pytest.raises(SmibInputError):
        eigenvalue_sweep("V_inf")
    with pytest.raises(SmibInputError):
        eigenvalue_sweep("X_L", [-0.1], controllers=[])


def test_oracle_sweep_is_computed_not_silently_nan():
    """The oracle measurement model linearises (its law sees the actual P_m): every point converges."""
    from smib_analysis import linear
    from smib_analysis.parameters import PlantParameters
    ctrl = get_controller("backstepping_like")
    r = eigenvalue_sweep("P_m", [0.9, 1.1], controllers=[ctrl], measurement="oracle")
    assert r.converged.all() and np.all(np.isfinite(r.eigenvalues))
    # an oracle law knows P_m: it holds delta_e at every operating point (measured does not, above)
    assert np.allclose(r.equilibria[1, :, 0], r.metadata["nominal"]["delta_e"], atol=1e-9)
    # independent check of one point: the same loop linearised directly
    plant = PlantParameters.paper().replace(P_m=1.1)
    ss = linear.closed_loop_statespace(ctrl, plant, design_params=PlantParameters.paper(), measurement="oracle")
    lam = np.linalg.eigvals(ss.A)
    np.testing.assert_allclose(np.sort_complex(lam), np.sort_complex(r.eigenvalues[1, 1]), atol=1e-9)
def test_sweep_is_the_same_on_local_processes(pm_sweep):
    ctrls = [get_controller(n) for n in ("backstepping_like", "lqr")]
    par = eigenvalue_sweep("P_m", [0.9, 1.0, 1.1], controllers=ctrls, executor="processes", workers=2)
    assert np.array_equal(par.eigenvalues, pm_sweep.eigenvalues, equal_nan=True)
    assert np.array_equal(par.equilibria, pm_sweep.equilibria) and par.metadata == pm_sweep.metadata


def test_merged_sweeps_of_disjoint_controllers_equal_one_sweep_of_them_all(pm_sweep):
    """The report sweeps the paper's laws and each user law apart (a changed law alone is swept again) and merges."""
    from smib_analysis.studies.sweeps import merge_sweeps
    parts = [eigenvalue_sweep("P_m", [0.9, 1.0, 1.1], controllers=[get_controller(n)]) for n in ("lqr", "backstepping_like")]
    m = merge_sweeps(parts, order=("open_loop", "backstepping_like", "lqr"))
    assert m.systems == pm_sweep.systems and m.metadata == pm_sweep.metadata and m.unit == pm_sweep.unit
    for f in ("values", "eigenvalues", "equilibria", "converged"):
        a, b = getattr(m, f), getattr(pm_sweep, f)
        assert a.dtype == b.dtype and np.array_equal(a, b, equal_nan=f != "converged"), f
    assert merge_sweeps(parts).systems == ("open_loop", "lqr", "backstepping_like")  # default: the parts' order


def test_merge_refuses_sweeps_that_do_not_fit():
    from smib_analysis.studies.sweeps import merge_sweeps
    a = eigenvalue_sweep("P_m", [0.9, 1.0], controllers=[])
    with pytest.raises(SmibInputError, match="same values"):
        merge_sweeps([a, eigenvalue_sweep("P_m", [0.9, 1.1], controllers=[])])
    with pytest.raises(SmibInputError, match="same values"):
        merge_sweeps([a, eigenvalue_sweep("H", [3.0, 4.0], controllers=[])])
    with pytest.raises(SmibInputError, match="once"):
        merge_sweeps([a], order=("open_loop", "lqr"))
    with pytest.raises(SmibInputError, match="at least one"):
        merge_sweeps([])
