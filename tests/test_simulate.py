"""Nonlinear simulation: equilibrium, tolerance convergence, an independent RK4, events, limits, export, CLI."""

import json
import math

import numpy as np
import pytest

from smib_analysis import PlantParameters, SmibInputError
from smib_analysis.controllers import REGISTRY
from smib_analysis.metrics import result_metrics
from smib_analysis.closedloop import STATUSES, ClosedLoop
from smib_analysis.scenarios import Event, Scenario, get_case
from smib_analysis.simulate import MEASUREMENTS, Limits, simulate

P = PlantParameters()
QUIET = Scenario("quiet", (), 10.0)
KEYS = ("delta_max", "delta_min", "delta_final", "omega_dev_max", "vt_min", "settling_time_delta",
        "uf_max", "uf_min", "bl_max", "bl_min")


def test_open_loop_stays_at_equilibrium():
    r = simulate(QUIET, None)
    assert r.ok and r.synchronism is True
    assert np.abs(r.states - np.array(P.equilibrium().physical)).max() < 1e-9


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_every_closed_loop_stays_at_equilibrium(name):
    r = simulate(QUIET, name)
    assert r.ok, r.message
    assert np.abs(r.states - np.array(P.equilibrium().physical)).max() < 1e-9
    assert np.abs(r.x - np.array(P.equilibrium().x)).max() < 1e-9


def rk4_open_loop_case1(h=2.5e-4, t_end=3.0):
    """Open loop, Case 1, hand-coded plant and hand-reduced stages (independent of the package code)."""
    Xd, Xdp, XT, XL, T0, Tr, D, H, V = 1.1, 0.2, 0.1, 0.2, 4.0, 0.02, 0.2, 5.0, 1.0
    ws = 2 * math.pi * 60
    M, X1, BC, BL0, de, Pm = 2 * H / ws, Xdp + XT, 0.3, 0.3, 0.4964, 1.0
    E0 = Pm * (X1 + XL) / (V * math.sin(de))
    uf0 = (Xd + XT + XL) / (X1 + XL) * E0 - (Xd - Xdp) / (X1 + XL) * V * math.cos(de)
    ur0 = BC - BL0
    # stages: (t_start, V_th, X_th); mid-line bolted fault: 0.2 to ground || 0.4 to V
    stages = [(0.0, V, XL), (0.5, V * 0.2 / 0.6, 0.2 * 0.4 / 0.6), (1.0, V, 0.4), (1.5, V, XL)]

    def f(y, vth, xth):
        d, w, E, BL = y
        pe = E * vth * math.sin(d) / (X1 + xth - X1 * xth * (BL - BC))
        return np.array([w - ws, (Pm - pe - D * (w - ws)) / M,
                         (-E - (Xd - Xdp) * (E - vth * math.cos(d)) / (X1 + xth) + uf0) / T0,
                         (-(BL - BL0) + ur0) / Tr])

    y = np.array([de, ws, E0, BC])
    out = {0.0: y.copy()}
    n = round(t_end / h)
    for i in range(n):
        t = i * h
        vth, xth = [s[1:] for s in stages if s[0] <= t + 1e-12][-1]
        k1 = f(y, vth, xth)
        k2 = f(y + h / 2 * k1, vth, xth)
        k3 = f(y + h / 2 * k2, vth, xth)
        k4 = f(y + h * k3, vth, xth)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[round((i + 1) * h, 10)] = y.copy()
    return out


def test_open_loop_fault_matches_independent_rk4():
    ref = rk4_open_loop_case1()
    r = simulate(get_case("1", t_end=3.0), None)
    assert r.ok
    for tt in (0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 3.0):
        i = np.nonzero(np.isclose(r.t, tt, atol=1e-12))[0][-1]
        assert np.allclose(r.states[i], ref[tt], rtol=0, atol=5e-8), (tt, r.states[i] - ref[tt])


@pytest.mark.slow
@pytest.mark.parametrize("case", ["1", "2"])
@pytest.mark.parametrize("name", ["open_loop", *sorted(REGISTRY)])
def test_halving_tolerances_changes_metrics_little(case, name):
    a = result_metrics(simulate(case, name))
    b = result_metrics(simulate(case, name, rtol=0.5e-8, atol=0.5e-10))
    assert a["status"] == b["status"]
    for k in KEYS + ("t_stop",):
        if isinstance(a[k], float) and math.isnan(a[k]):
            assert math.isnan(b[k]), k
        else:
            assert abs(a[k] - b[k]) < 1e-4, (k, a[k], b[k])


@pytest.mark.slow
@pytest.mark.parametrize("measurement", sorted(MEASUREMENTS))
@pytest.mark.parametrize("case", ["1", "2"])
@pytest.mark.parametrize("name", ["open_loop", *sorted(REGISTRY)])
def test_every_case_controller_measurement_reports_synchronism(case, name, measurement):
    r = simulate(case, name, measurement=measurement)
    assert r.status in STATUSES
    assert r.synchronism in (True, False, None)
    assert (r.synchronism is True) == r.ok
    if not r.ok:
        assert "stage" in r.message and "t =" in r.message
    m = result_metrics(r)
    assert set(KEYS) <= set(m) and m["synchronism"] == r.synchronism


def test_case2_measured_equals_nominal_without_network_change():
    # no network change in Case 2: the measured P_e, P_svc are the pre-fault formulas (2); the two
    # compiled kernels differ only in round-off (their parameters come from different vectors)
    a = simulate("2", "backstepping_like", measurement="measured")
    b = simulate("2", "backstepping_like", measurement="nominal")
    assert np.array_equal(a.t, b.t) and np.abs(a.states - b.states).max() < 1e-8


def test_long_fault_loses_synchronism_open_loop():
    sc = Scenario("long", (Event(0.5, "fault"),), 5.0)
    r = simulate(sc, None)
    assert r.status == "lost_synchronism" and r.synchronism is False
    assert "fault" in r.message and 0.5 < r.t_stop < 5.0
    assert r.delta[-1] == pytest.approx(math.pi - 1e-3, abs=1e-6)


def test_bolted_fault_at_svc_bus_is_singular_for_closed_loop():
    sc = Scenario("close", (Event(0.5, "fault", (("location", 0.0),)), Event(0.6, "open_line")), 3.0)
    r = simulate(sc, "backstepping_like")
    assert r.status == "singular" and r.synchronism is None and r.t_stop == 0.5
    assert "fault" in r.message


def test_limits_saturate_and_are_reported():
    lim = Limits.default(P)
    assert lim.uf_max == pytest.approx(5 * P.equilibrium().u_f) and lim.bl_max == pytest.approx(0.6)
    r = simulate("1", "backstepping_like", measurement="oracle", limits=True)
    assert r.u_f.min() >= lim.uf_min and r.u_f.max() <= lim.uf_max
    assert r.B_L.min() >= lim.bl_min - 1e-9 and r.B_L.max() <= lim.bl_max + 1e-9
    assert set(r.limit_time) == {"u_f_lower", "u_f_upper", "B_L_lower", "B_L_upper"}
    over = r.u_f_cmd > lim.uf_max
    assert over.any() and r.limit_time["u_f_upper"] > 0
    assert r.limit_time["u_f_upper"] == pytest.approx(over.sum() * 0.01, abs=0.05)
    quiet = simulate(QUIET, "backstepping_like", limits=True)
    assert all(v == 0.0 for v in quiet.limit_time.values())


def test_limits_must_contain_equilibrium():
    with pytest.raises(SmibInputError, match="limits"):
        simulate("2", None, limits=Limits(0.0, 1.0, 0.0, 0.6))
    with pytest.raises(SmibInputError, match="uf_max"):
        Limits(1.0, 0.5, 0.0, 0.6)


def test_plant_differs_from_controller_parameters():
    plant = P.replace(X_L=0.25, delta_e=0.55)
    r = simulate("2", "backstepping_like", plant_params=plant)
    # the run starts at rest: the closed loop's equilibrium, not the plant's own operating point
    # (the law regulates delta to its nominal delta_e)
    loop = ClosedLoop("backstepping_like", design_params=P, plant_params=plant)
    y0 = r.states[0] - [0.0, plant.omega_s, 0.0, 0.0]
    assert np.max(np.abs(loop.rhs(y0))) < 1e-9
    assert abs(r.states[0][0] - plant.delta_e) > 0.01
    assert r.status in STATUSES and r.options["plant_params"]["X_L"] == 0.25


@pytest.mark.parametrize("kw, field", [({"measurement": "perfect"}, "measurement"), ({"rtol": -1.0}, "rtol"),
                                       ({"dt_out": 0.0}, "dt_out"), ({"method": "Euler"}, "method"),
                                       ({"t_end": float("nan")}, "t_end"), ({"limits": "yes"}, "limits")])
def test_bad_options_raise_named_error(kw, field):
    with pytest.raises(SmibInputError, match=field):
        simulate("2", None, **kw)


def test_unknown_controller():
    with pytest.raises(SmibInputError, match="controller"):
        simulate("1", "pid")


def test_csv_and_json_export(tmp_path):
    r = simulate("2", None, t_end=3.0)
    r.to_csv(tmp_path / "r.csv")
    rows = (tmp_path / "r.csv").read_text().splitlines()
    assert rows[0].split(",")[:3] == ["t", "segment", "delta"] and len(rows) == len(r.t) + 1
    assert [p.name for p in tmp_path.iterdir()] == ["r.csv"]  # no temporary left behind
    d = json.loads(r.to_json(tmp_path / "r.json"))
    assert d["status"] == "ok" and len(d["signals"]["t"]) == len(r.t)
    assert d["events"][0] == {"t": 0.5, "kind": "set_pm", "factor": 1.2}
    # event times are sampled on both sides
    assert np.count_nonzero(r.t == 0.5) == 2 and np.count_nonzero(r.t == 2.5) == 2


def test_cli_json(capsys, tmp_path):
    from smib_analysis.cli import main
    assert main(["simulate", "--case", "2", "--controller", "open_loop", "--json", "--t-end", "4"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["case"] == "2" and d["controller"] == "open_loop" and d["measurement"] == "measured"
    assert {"delta_max", "delta_min", "delta_final", "omega_dev_max", "vt_min", "settling_time_delta",
            "synchronism", "uf_min", "uf_max", "bl_min", "bl_max"} <= set(d["metrics"])
    f = tmp_path / "s.toml"
    f.write_text("event = []\n[scenario]\nname = 'q'\nt_end = 1.0\n")
    assert main(["simulate", "--scenario", str(f), "--controller", "open_loop", "--csv", str(tmp_path / "o.csv")]) == 0
    assert (tmp_path / "o.csv").exists()
    assert main(["simulate", "--measurement", "psychic"]) == 2


def test_csv_export_values_follow_the_hand_network_formulas(tmp_path):
    """Every CSV row: the network outputs recomputed by hand from the row's own delta, E, B_L and the stage.

    Stage Thevenin values of Case 1 by hand (X_L = 0.2, each line 0.4, bolted fault mid-line):
    pre-fault / reclosed (1, 0.2); fault (V_inf/3, 0.4 * 0.2 / 0.6); line open (1, 0.4).
    """
    import cmath
    import csv
    r = simulate("1", "lqr", t_end=3.0)
    r.to_csv(tmp_path / "r.csv")
    with open(tmp_path / "r.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(r.t)
    stages = {"prefault": (1.0, 0.2), "fault": (1.0 / 3.0, 0.4 * 0.2 / 0.6), "line_open": (1.0, 0.4),
              "reclosed": (1.0, 0.2)}
    x1, b_c, delta_e, omega_s = 0.2 + 0.1, 0.3, 0.4964, 2 * math.pi * 60.0
    seen = set()
    for k, row in enumerate(rows):
        v = {c: float(x) for c, x in row.items()}
        name = r.segments[int(row["segment"])]["stage"]
        seen.add(name)
        V, X = stages[name]
        d, E, bsh = v["delta"], v["E"], v["B_L"] - b_c
        vm = (E * cmath.exp(1j * d) / x1 + V / X) / (1 / x1 + 1 / X - bsh)
        p_e = E * V * math.sin(d) / (x1 + X)
        P_E = E * V * math.sin(d) / (x1 + X - x1 * X * bsh)
        assert v["V_t"] == pytest.approx(abs(vm), rel=1e-9), (k, name)
        assert (v["P_E"], v["P_e"], v["P_svc"]) == pytest.approx((P_E, p_e, P_E - p_e), rel=1e-9, abs=1e-12), k
        assert (v["x1"], v["x2"]) == pytest.approx((d - delta_e, v["omega"] - omega_s), abs=1e-9)
        assert (v["x3"], v["x4"]) == pytest.approx((p_e, P_E - p_e), rel=1e-9, abs=1e-12)  # measured: the stage's
        assert v["u_f"] == v["u_f_cmd"]                                                  # no limits
        # the exported numbers are the result's own, exactly (repr round trip)
        assert (v["t"], v["delta"], v["V_t"]) == (r.t[k], r.delta[k], r.V_t[k])
    assert seen == set(stages)
