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
    loop = ClosedLoop(None, design_params=p)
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


def test_export_values_parse_back_to_the_grid_and_the_flags(tmp_path):
    import csv
    import json
    res = G.region_study(["open_loop"], n_delta=2, n_omega=2, workers=1)
    res.to_csv(tmp_path / "r.csv")
    res.to_json(tmp_path / "r.json")
    with open(tmp_path / "r.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    # the grid's end points are the documented default ranges: delta0 0.05..3.09 rad, omega0 -15..15 rad/s,
    # omega outer, delta inner
    assert [(float(r["delta0"]), float(r["omega0"])) for r in rows] == [(0.05, -15.0), (3.09, -15.0),
                                                                        (0.05, 15.0), (3.09, 15.0)]
    assert all(r["controller"] == "open_loop" for r in rows)
    flags = [r["converged"] == "True" for r in rows]
    assert all(r["converged"] in ("True", "False") for r in rows)
    assert flags == [bool(res.converged["open_loop"][i, j]) for i in range(2) for j in range(2)]
    assert [r["status"] for r in rows] == [str(res.status["open_loop"][i, j]) for i in range(2) for j in range(2)]
    data = json.loads((tmp_path / "r.json").read_text())
    assert [(r["delta0"], r["omega0"], r["converged"]) for r in data["rows"]] == [
        (float(r["delta0"]), float(r["omega0"]), f) for r, f in zip(rows, flags)]
    assert data["meta"]["area_fraction"]["open_loop"] == sum(flags) / 4
    # starting at delta0 = 3.09 rad with 15 rad/s toward pi, the open loop cannot converge
    assert not flags[3]
