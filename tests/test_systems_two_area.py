"""The two-area system (smib_analysis.systems): case data, power flow, model, linearisation, CLI.

Tests marked ``andes`` compare with ANDES 2.0 (extra ``validate``) and are skipped without it.
"""

import importlib.util

import numpy as np
import pytest

from smib_analysis.systems import kundur_data as K
from smib_analysis.systems import powerflow as PF


@pytest.fixture(autouse=True)
def _skip_without_andes(request):
    """Tests marked ``andes`` are skipped when ANDES is not installed (extra ``validate``)."""
    if request.node.get_closest_marker("andes") and importlib.util.find_spec("andes") is None:
        pytest.skip("ANDES is not installed (pip install 'smib-analysis[validate]')")


def _andes():
    andes = pytest.importorskip("andes")
    andes.config_logger(stream_level=50)
    return andes


def _andes_system(tol=None):
    andes = _andes()
    ss = andes.load(andes.get_case("kundur/kundur_full.xlsx"), no_output=True, default_config=True)
    if tol is not None:
        ss.PFlow.config.tol = tol
    ss.PFlow.run()
    return ss


# ---------------------------------------------------------------- 1. case data
def test_case_has_the_documented_shape():
    c = K.case_data()
    assert len(c.bus_ids) == 10 and len(c.lines) == 15 and len(c.gen_bus) == 4
    assert c.load_bus == (7, 8) and c.slack_bus == 1 and c.pv_bus == (2, 3, 4)
    assert c.toggle == (("Line_8", 2.0),)


def test_machine_data_converted_to_system_base_by_hand():
    # 900 MVA machine, 100 MVA system: x'_d = 0.3 * 100/900, M = 2H = 13 * 900/100 (Kundur, Example 12.6)
    c = K.case_data()
    assert np.allclose(c.gen["xd1"], 0.3 / 9.0, rtol=0, atol=1e-15)
    assert np.allclose(c.gen["xd"], 1.8 / 9.0, rtol=0, atol=1e-15)
    assert np.allclose(c.gen["M"], [117.0, 117.0, 111.15, 111.15], rtol=1e-15)


@pytest.mark.andes
def test_transcription_equals_the_case_read_through_andes():
    assert K.read_andes_tables() == K.TRANSCRIPTION
    ss = _andes_system()
    assert {n: m.n for n, m in ss.models.items() if m.n} == K.MODEL_COUNTS


@pytest.mark.andes
def test_system_base_conversion_equals_andes():
    ss = _andes_system()
    c = K.case_data()
    for name in ("ra", "xl", "xd1", "xd", "xq", "xd2", "xq1", "xq2", "M", "D", "Td10"):
        assert np.array_equal(c.gen[name], np.asarray(getattr(ss.GENROU, name).v)), name
    assert ss.config.mva == K.S_BASE


# ---------------------------------------------------------------- 2. power flow
def _branch_flows_balance(case, r):
    """Injections summed line by line from ANDES's printed Line equations (not through Y_bus)."""
    p = np.zeros(len(case.bus_ids))
    q = np.zeros(len(case.bus_ids))
    for ln in case.lines:
        i, k = case.bus_index(ln["bus1"]), case.bus_index(ln["bus2"])
        v1, v2, a1, a2 = r.v[i], r.v[k], r.theta[i], r.theta[k]
        y = 1 / ((ln["r"] + 1e-8) + 1j * (ln["x"] + 1e-8))
        ghk, bhk = y.real, y.imag
        gh, bh = ln["g1"] + ln["g"] / 2, ln["b1"] + ln["b"] / 2
        t, th = ln["tap"], a1 - a2 - ln["phi"]
        p[i] += v1 ** 2 * (gh + ghk) / t ** 2 - v1 * v2 * (ghk * np.cos(th) + bhk * np.sin(th)) / t
        q[i] += -v1 ** 2 * (bh + bhk) / t ** 2 - v1 * v2 * (ghk * np.sin(th) - bhk * np.cos(th)) / t
        p[k] += v2 ** 2 * (gh + ghk) - v1 * v2 * (ghk * np.cos(th) - bhk * np.sin(th)) / t
        q[k] += -v2 ** 2 * (bh + bhk) + v1 * v2 * (ghk * np.sin(th) + bhk * np.cos(th)) / t
    return p, q


def test_power_flow_satisfies_the_line_equations():
    c = K.case_data()
    r = PF.newton_power_flow(c)
    p, q = _branch_flows_balance(c, r)
    gi = [c.bus_index(b) for b in c.gen_bus]
    spec_p = np.zeros(10)
    spec_p[gi] = r.p_gen
    spec_q = np.zeros(10)
    spec_q[gi] = r.q_gen
    for b, lp, lq in zip(c.load_bus, c.load_p, c.load_q):
        spec_p[c.bus_index(b)] -= lp
        spec_q[c.bus_index(b)] -= lq
    assert np.max(np.abs(p - spec_p)) < 1e-11 and np.max(np.abs(q - spec_q)) < 1e-11
    assert np.allclose(r.p_gen[1:], c.pv_p, atol=1e-11)
    assert np.allclose(r.v[[0, 1, 2, 3]], 1.0, atol=0) and r.theta[0] == c.slack_a


@pytest.mark.andes
@pytest.mark.parametrize("tol,bound", [(None, 1e-6), (1e-12, 1e-12)])
def test_power_flow_equals_andes_pflow(tol, bound):
    ss = _andes_system(tol)
    r = PF.newton_power_flow(K.case_data())
    assert np.max(np.abs(r.v - ss.Bus.v.v)) <= bound
    assert np.max(np.abs(r.theta - ss.Bus.a.v)) <= bound
    assert abs(r.p_gen[0] - ss.Slack.p.v[0]) <= 10 * bound


# ---------------------------------------------------------------- 3. model, equilibrium
from smib_analysis.errors import SmibInputError  # noqa: E402
from smib_analysis.systems.two_area import TwoAreaSystem  # noqa: E402


@pytest.fixture(scope="module")
def system():
    return TwoAreaSystem()


def test_equilibrium_from_the_power_flow_is_a_fixed_point_of_the_reduced_network(system):
    # the power flow (bus network, constant power) and the Kron-reduced network (loads as impedances,
    # machines behind x'_d) are two computations; they agree only if the reduction and the equilibrium are right
    assert np.max(np.abs(system.rhs(system.equilibrium["x"]))) < 1e-10


@pytest.mark.parametrize("bus", [7, 8])
def test_svc_bus_voltage_of_the_reduced_network_equals_the_power_flow(bus):
    s = TwoAreaSystem(svc_bus=bus)
    assert abs(s.svc_voltage() - s.power_flow.v[s.case.bus_index(bus)]) < 1e-12


def test_svc_node_voltage_solves_its_kcl_symbolically():
    import sympy as sp

    from smib_analysis.systems import two_area_model as TM
    kcl = TM.network_equations(2)["kcl"]
    assert [sp.simplify(sp.together(k)) for k in kcl] == [0, 0]


def test_jacobian_equals_central_differences(system):
    x0, u0 = system.equilibrium["x"], system.equilibrium["u"]
    A, B = system.jacobians()
    rng = np.random.default_rng(1)
    x = x0 + 1e-2 * rng.standard_normal(x0.size)  # away from the equilibrium: every term counts
    A, B = system.jacobians(x, u0)
    h = 1e-6
    fd = np.column_stack([(system.rhs(x + h * e, u0) - system.rhs(x - h * e, u0)) / (2 * h)
                          for e in np.eye(x.size)])
    assert np.max(np.abs(A - fd)) < 1e-5 * max(1.0, np.max(np.abs(A)))
    fdu = np.column_stack([(system.rhs(x, u0 + h * e) - system.rhs(x, u0 - h * e)) / (2 * h)
                           for e in np.eye(u0.size)])
    assert np.max(np.abs(B - fdu)) < 1e-6 * max(1.0, np.max(np.abs(B)))


@pytest.mark.parametrize("bus,what", [(1, "slack"), (11, "a bus of the case"), (7.0, "a bus of the case")])
def test_bad_svc_bus_is_one_input_error(bus, what):
    with pytest.raises(SmibInputError, match=what):
        TwoAreaSystem(svc_bus=bus)


# ---------------------------------------------------------------- 4. linearisation
from smib_analysis.systems import two_area_linear as TL  # noqa: E402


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


# ---------------------------------------------------------------- 5. CLI
import json  # noqa: E402

from helpers import run_cli  # noqa: E402


def test_system_names_of_the_options_equal_the_registry():
    from smib_analysis.commands import options as O
    from smib_analysis.systems import DEFAULT_SYSTEM, SYSTEMS
    assert O.SYSTEM_NAMES == tuple(SYSTEMS) and O.SYSTEM_NAMES[0] == DEFAULT_SYSTEM
    assert O.CASE_SOURCE_NAMES == K.CASE_SOURCES


@pytest.mark.andes
def test_case_read_through_andes_gives_the_same_power_flow_and_equilibrium(capsys):
    code, out, err = run_cli(["powerflow", "--system", "two-area", "--case-source", "andes", "--json"], capsys)
    assert code == 0, err
    code, out2, err = run_cli(["powerflow", "--system", "two-area", "--json"], capsys)
    assert code == 0 and out == out2


def test_powerflow_json_is_the_power_flow(capsys):
    code, out, err = run_cli(["powerflow", "--system", "two-area", "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    r = PF.newton_power_flow(K.case_data())
    assert [d["buses"][str(b)]["v"] for b in r.bus_ids] == r.v.tolist()
    assert [d["buses"][str(b)]["theta"] for b in r.bus_ids] == r.theta.tolist()
    assert sorted(d["machines"]) == ["1", "2", "3", "4"] and d["svc"]["bus"] == 8
    # the equilibrium's electrical power balances: P_m = P_g (r_a = 0 in the case)
    assert all(abs(m["P_m"] - m["P_g"]) < 1e-12 for m in d["machines"].values())


def test_linear_two_area_shows_the_inter_area_mode(capsys):
    code, out, err = run_cli(["linear", "--system", "two-area"], capsys)
    assert code == 0, err
    _, modes = TL.two_area_modes(TwoAreaSystem())
    ia = next(m for m in modes if m.name == "inter-area")
    line = next(ln for ln in out.splitlines() if ln.strip().startswith("inter-area"))
    assert f"{ia.frequency_hz:6.3f}".strip() in line and f"{ia.zeta:7.4f}".strip() in line
    code, out, err = run_cli(["linear", "--system", "two-area", "--svc-bus", "7", "--json"], capsys)
    assert code == 0 and json.loads(out)["open_loop"]["states"][-1] == "B_L"


def test_list_shows_the_systems(capsys):
    code, out, err = run_cli(["list", "--json"], capsys)
    assert code == 0 and [s["name"] for s in json.loads(out)["systems"]] == ["smib", "two-area"]


@pytest.mark.parametrize("argv,needle", [
    (["linear", "--system", "nine-bus"], "--system"),
    (["powerflow", "--system", "two-area", "--svc-bus", "11"], "svc_bus = 11"),
    (["powerflow", "--system", "two-area", "--svc-bus", "1"], "other than the slack bus"),
    (["linear", "--system", "two-area", "--set", "H=3"], "--set"),
    (["linear", "--svc-bus", "7"], "only with --system two-area"),
    (["linear", "--case-source", "andes"], "only with --system two-area"),
    (["powerflow", "--system", "smib"], "--system"),
])
def test_bad_system_input_is_one_line_exit_2(capsys, argv, needle):
    code, out, err = run_cli(argv, capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and needle in err and "Traceback" not in err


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


# ---------------------------------------------------------------- 6. time domain
from smib_analysis.systems import two_area_tds as TD  # noqa: E402


def test_open_loop_run_stays_at_the_equilibrium_before_the_event(system):
    r = TD.simulate_open_loop(system, TD.line_trip_scenario(system.case, t_end=3.0))
    assert r.status == "ok"
    pre = r.t < 2.0
    assert np.max(np.abs(r.x[pre] - system.equilibrium["x"])) < 1e-9
    assert np.max(np.abs(r.x[~pre][-1, :4] - system.equilibrium["x"][:4])) > 1e-2  # the trip moves it


def test_engine_tolerance_converges(system):
    sc = TD.tie_fault_scenario(system.case, t_end=2.0)
    ref = TD.simulate_open_loop(system, sc, rtol=1e-12, atol=1e-13, method="DOP853")
    loose = TD.simulate_open_loop(system, sc, rtol=1e-7, atol=1e-9)
    tight = TD.simulate_open_loop(system, sc)
    e_loose = np.max(np.abs(loose.x[-1, :4] - ref.x[-1, :4]))
    e_tight = np.max(np.abs(tight.x[-1, :4] - ref.x[-1, :4]))
    assert e_tight < 1e-7 and e_tight < e_loose


@pytest.mark.parametrize("kwargs,needle", [
    ({"bus": 1, "circuit": "Line_11"}, "islands"),
    ({"bus": 8, "circuit": "Line_2"}, "a line at the fault bus 8"),
    ({"bus": 12}, "fault bus"),
    ({"t_fault": 1.0, "t_clear": 0.5}, "t_clear"),
])
def test_bad_fault_is_one_input_error(system, kwargs, needle):
    with pytest.raises(SmibInputError, match=needle):
        TD.tie_fault_scenario(system.case, **kwargs)


def _andes_difference(system, scenario, shifted, h):
    from smib_analysis.systems import andes_reference as R
    ta, da, _ = R.andes_tds(scenario, h)
    ev = np.array(scenario.times[1:])
    keep = np.min(np.abs(ta[:, None] - ev[None, :]), axis=1) > 1e-3
    r = TD.simulate_open_loop(system, shifted, t_out=ta[keep])
    ours = np.array([r.x[np.argmin(np.abs(r.t - t)), :4] for t in ta[keep]])
    return float(np.max(np.abs(ours - da[keep])))


@pytest.mark.andes
@pytest.mark.slow
@pytest.mark.parametrize("kind", ["line trip", "tie fault"])
def test_delta_converges_to_andes_tds_as_its_step_shrinks(system, kind):
    from smib_analysis.systems.andes_reference import ANDES_EVENT_DELAY as d
    c = system.case
    if kind == "line trip":
        sc, shifted = (TD.line_trip_scenario(c, t_end=3.0), TD.line_trip_scenario(c, t_trip=2.0 + d, t_end=3.0))
    else:
        sc = TD.tie_fault_scenario(c, t_end=2.0)
        shifted = TD.tie_fault_scenario(c, t_fault=1.0 + d, t_clear=1.1 + d, t_end=2.0)
    exact = [_andes_difference(system, sc, sc, h) for h in (1 / 60, 1 / 240)]
    assert exact[1] < exact[0] < 5e-4  # smaller with ANDES's step, down to its event floor (~1e-4 rad)
    e = [_andes_difference(system, sc, shifted, h) for h in (1 / 60, 1 / 120, 1 / 240)]
    assert 3.0 < e[0] / e[1] and 3.0 < e[1] / e[2] and e[2] < 3e-5  # the trapezoidal rule's second order


def test_bus_voltages_at_the_equilibrium_are_the_power_flow(system):
    assert np.max(np.abs(system.bus_voltages(system.equilibrium["x"])[0] - system.power_flow.phasors)) < 1e-12
    x = system.equilibrium["x"].copy()
    x[-1] += 0.5  # the SVC away from B_C: the full network and the symbolic reduced one agree at its bus
    assert abs(abs(system.bus_voltages(x)[0][system.case.bus_index(8)]) - system.svc_voltage(x)) < 1e-12


def test_simulate_two_area_json_and_plot(capsys, tmp_path, system):
    fig = tmp_path / "two_area.png"
    code, out, err = run_cli(["simulate", "--system", "two-area", "--event", "tie-fault", "--t-end", "2",
                              "--json", "--plot", str(fig)], capsys)
    assert code == 0, err
    d = json.loads(out)
    run = TD.simulate_open_loop(system, TD.tie_fault_scenario(system.case, t_end=2.0))
    assert d["status"] == "ok" and d["metrics"]["delta_final"] == run.x[-1, :4].tolist()
    assert d["metrics"]["v_min"]["8"] < 0.01  # the faulted bus, through the 1e-4 pu fault impedance
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("argv,needle", [
    (["simulate", "--system", "two-area", "--case", "1"], "--case"),
    (["simulate", "--event", "tie-fault"], "only with --system two-area"),
    (["simulate", "--system", "two-area", "--controller", "lqr"], "--controller"),
    (["simulate", "--system", "two-area", "--event", "tie-fault", "--fault-bus", "1", "--line", "Line_11"],
     "islands"),
    (["simulate", "--system", "two-area", "--event", "tie-fault", "--fault-bus", "12"], "fault bus = 12"),
    (["simulate", "--system", "two-area", "--line", "Line_99"], "Line_99"),
    (["simulate", "--line", "Line_8"], "only with --system two-area"),
])
def test_bad_simulate_two_area_input_is_one_line_exit_2(capsys, argv, needle):
    code, out, err = run_cli(argv, capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and needle in err
