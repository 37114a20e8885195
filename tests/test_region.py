"""Region-of-attraction slices: the equilibrium converges, a far point does not, batch equals a scalar run."""

import numpy as np

from smib_analysis.closedloop import ClosedLoop
from smib_analysis.engines import integrate
from smib_analysis.parameters import PlantParameters
from smib_analysis.scenarios import Scenario
from smib_analysis.studies import region as G
from smib_analysis.studies.cct import BAND


def test_small_grid_open_loop():
    p = PlantParameters()
    eq = p.equilibrium()
    res = G.region_study(["open_loop"], n_delta=3, n_omega=3, delta_range=(eq.delta, 3.0),
                         omega_range=(0.0, 30.0), t_end=10.0, workers=1)
    c = res.converged["open_loop"]
    assert c.shape == (3, 3)
    assert c[0, 0]            # the equilibrium itself
    assert not c[2, 2]        # delta0 = 3 rad and +30 rad/s: pole slip
    # each verdict agrees with an independent scalar (LSODA, event-located) run
    loop = ClosedLoop(None, ctrl_params=p)
    for i, w in enumerate(res.omega0):
        for j, d in enumerate(res.delta0):
            r = integrate(loop, Scenario("r", (), 10.0), y0=[d, w, eq.E, eq.B_L], dt_out=None,
                          band=BAND, target=[eq.delta, 0.0, eq.E, eq.B_L])
            assert (r.status == "settled") == bool(c[i, j]), (d, w, r.status)


def test_export(tmp_path):
    res = G.region_study(["open_loop"], n_delta=2, n_omega=2, workers=1)
    res.to_csv(tmp_path / "r.csv")
    assert (tmp_path / "r.csv").read_text().startswith("controller,delta0,omega0,converged,status")
    assert 0.0 <= res.area_fraction()["open_loop"] <= 1.0
    assert np.all(np.diff(res.delta0) > 0)
