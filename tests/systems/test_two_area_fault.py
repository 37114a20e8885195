"""The tie fault at the SVC's bus, its CCT, the measurement models of law (16), the robustness draw (two-area).

Expectations are independent of the code under test: the Kron reduction's linearity at a kept node, the
python-control interconnection of the linear AVR + PSS, runs either side of a CCT at tighter tolerances,
the definition of each measurement model, hand-made verdict inputs.
"""

import numpy as np
import pytest

from smib_analysis import choices as C
from smib_analysis.errors import SmibInputError
from smib_analysis.systems import two_area_fault as F
from smib_analysis.systems.two_area_tds import ANDES_FAULT_IMPEDANCE

pytestmark = pytest.mark.slow

MEASURED, NOMINAL, ORACLE = "measured", "nominal", "oracle"


@pytest.fixture(scope="module")
def system():
    from smib_analysis.systems.two_area import TwoAreaSystem
    return TwoAreaSystem()


# ---------------------------------------------------------------- the fault stage
def test_fault_stage_admittance_is_the_shunt_added_at_the_kept_svc_node(system):
    # the SVC bus is a kept node of the Kron reduction: a shunt there adds to its diagonal entry only
    y_f = 1.0 / ANDES_FAULT_IMPEDANCE
    pre = system.reduced_admittance()
    fault = system.reduced_admittance(shunts={system.svc_bus: y_f})
    want = pre.copy()
    want[-1, -1] += y_f
    assert np.allclose(fault, want, rtol=1e-9, atol=1e-6)
    # and the bus is shorted: |V_s| ~ 0 on the fault stage at x_e
    sc = F.fault_scenario(system, 0.1, False)
    st = sc.stages[1]
    assert st.name == "fault" and st.faults == ((system.svc_bus, ANDES_FAULT_IMPEDANCE),)
    pf = system.parameter_vector(st.out_of_service, {b: 1.0 / z for b, z in st.faults})
    assert system.svc_voltage(p=pf) < 1e-2 < 0.9 < system.svc_voltage()  # 0.0038 pu through j1e-4 pu


def test_fault_scenario_stages_with_and_without_reclosing(system):
    a = F.fault_scenario(system, 0.2, True, settle=5.0)
    assert [s.name for s in a.stages] == ["pre-fault", "fault", "post-fault", "reclosed"]
    assert a.times == (0.0, F.T_FAULT, F.T_FAULT + 0.2, F.T_FAULT + 0.2 + F.RECLOSE_DELAY)
    assert a.t_end == pytest.approx(a.times[-1] + 5.0)
    b = F.fault_scenario(system, 0.2, False, settle=5.0)
    assert [s.name for s in b.stages] == ["pre-fault", "fault", "post-fault"]
    assert b.stages[2].out_of_service == ("Line_4",)


# ---------------------------------------------------------------- the nonlinear AVR + PSS
def test_nonlinear_avr_pss_linearises_to_the_python_control_interconnection(system):
    from smib_analysis.systems.two_area_baseline import avr_pss_closed_loop
    loop = F.closed_loop_model(system, "avr-pss")
    y0 = loop.equilibrium()
    pp = system.parameter_vector()
    pc = np.asarray(system.equilibrium["u"], float)
    rhs = loop.functions("math").rhs  # the generated kernel (the compiled lane's expressions) on one lane
    assert y0.size == 3 * system.n + 1 + 4 * system.n
    assert np.max(np.abs(rhs(y0, pp, pc, loop.k))) < 1e-9
    h = 1e-6
    J = np.column_stack([(rhs(y0 + h * e, pp, pc, loop.k) - rhs(y0 - h * e, pp, pc, loop.k)) / (2 * h)
                         for e in np.eye(len(y0))])
    mine = np.sort_complex(np.linalg.eigvals(J))
    ref = np.sort_complex(np.linalg.eigvals(avr_pss_closed_loop(system).A))
    big = np.abs(ref) > 1e-4
    assert len(mine) == len(ref)
    assert np.allclose(np.sort_complex(mine[np.abs(mine) > 1e-4]), ref[big], rtol=1e-4, atol=1e-4)


# ---------------------------------------------------------------- the compiled lane against a SciPy reference
class _Reference:
    """An independent closed loop for ``solve_ivp``: the system's and the law's generated ``math`` functions, and
    the AVR + PSS as python-control's realisation of its transfer functions in Python (the pre-engine code)."""

    def __init__(self, system, name, measurement=MEASURED):
        from smib_analysis.systems.two_area_loop import CONTROLLERS
        self.system, n = system, system.n
        self.ns = len(system.symbols.states)
        self.shift = np.zeros(self.ns)
        self.shift[n:2 * n] = system.omega_s
        self.u0 = np.array(system.equilibrium["u"], float)
        self.law, self.n_extra = None, 0
        if name.startswith("decentralised"):
            from smib_analysis.systems.two_area_control import DecentralisedLaw16
            self.law = DecentralisedLaw16(system, measurement=measurement, **CONTROLLERS[name])
        elif name == "avr-pss":
            import control

            from smib_analysis.systems.two_area_baseline import KUNDUR_AVR_PSS as g
            from smib_analysis.systems.two_area_baseline import terminal_voltage_function
            sv = control.tf("s")
            pss = g.K_STAB * (sv * g.T_w / (1 + sv * g.T_w)) * (1 + sv * g.T1) / (1 + sv * g.T2) \
                * (1 + sv * g.T3) / (1 + sv * g.T4) / system.omega_s
            ss = control.ss(pss)
            self.pa, self.pb = np.asarray(ss.A, float), np.asarray(ss.B, float).ravel()
            self.pc, self.pd = np.asarray(ss.C, float).ravel(), float(np.asarray(ss.D).ravel()[0])
            self.np_ = self.pa.shape[0]
            self.ka, self.tr = g.K_A, g.T_R
            self.vt = terminal_voltage_function(system)
            self.vref = self.vt(system.equilibrium["x"], system.parameter_vector())
            self.n_extra = n * (self.np_ + 1)

    def y0(self):
        y = np.concatenate([self.system.equilibrium["x"], np.zeros(self.n_extra)])
        y[self.system.n:2 * self.system.n] -= self.system.omega_s
        return y

    def rhs(self, t, y, pp):
        s, n, ns = self.system, self.system.n, self.ns
        x = y[:ns] + self.shift
        u = self.u0.copy()
        if self.law is not None:
            v = self.law.kernel.law(x, pp, self.law.extra)
            u[:n], u[-1] = v[:n], v[n]
        if self.n_extra == 0:
            return np.asarray(s.kernel.rhs(x, u, pp), float)
        z = y[ns:].reshape(n, self.np_ + 1)
        dw, vt = x[n:2 * n] - s.omega_s, self.vt(x, pp)
        dz = np.empty_like(z)
        for i in range(n):
            q = z[i, :self.np_]
            dz[i, :self.np_] = self.pa @ q + self.pb * dw[i]
            dz[i, -1] = (self.ka * (self.vref[i] - vt[i] + self.pc @ q + self.pd * dw[i]) - z[i, -1]) / self.tr
        u[:n] += z[:, -1]
        return np.concatenate([np.asarray(s.kernel.rhs(x, u, pp), float), dz.ravel()])

    def run(self, scenario, method, rtol, atol):
        """``[(stage name, t_end of the stage or the stop, plant state there)]`` and the stop time (or None)."""
        from scipy.integrate import solve_ivp
        n, m = self.system.n, np.asarray(self.system.case.gen["M"], float)

        def slip(t, y, pp):
            d = y[:n]
            return np.pi - np.max(np.abs(d - d @ m / m.sum()))
        slip.terminal, slip.direction = True, -1
        y, out = self.y0(), []
        ends = scenario.times[1:] + (scenario.t_end,)
        for t0, t1, st in zip(scenario.times, ends, scenario.stages):
            pp = self.system.parameter_vector(st.out_of_service, {b: 1.0 / z for b, z in st.faults})
            sol = solve_ivp(self.rhs, (t0, t1), y, method=method, rtol=rtol, atol=atol, args=(pp,), events=slip)
            assert sol.status >= 0, sol.message
            if sol.status == 1:
                out.append((st.name, float(sol.t_events[0][0]), sol.y_events[0][0][:self.ns]))
                return out, float(sol.t_events[0][0])
            y = sol.y[:, -1]
            out.append((st.name, t1, y[:self.ns].copy()))
        return out, None


def _stage_ends(run, system):
    """The compiled run's ``(t, plant state)`` at each stage's end (each event time appears twice: the first)."""
    y = run.x.copy()
    y[:, system.n:2 * system.n] -= system.omega_s
    return run.t, y


@pytest.mark.parametrize("ctl,method", [("open-loop", "Radau"), ("decentralised-16-ref1", "DOP853"),
                                        ("avr-pss", "DOP853")])
def test_compiled_tie_fault_matches_a_scipy_reference_stage_by_stage(system, ctl, method):
    # the fault cleared after 0.1 s and reclosed: four stages; the compiled lane (DOPRI5, numba, the engine's
    # stages) against solve_ivp on an independent right-hand side at tight tolerances, at every stage's end
    # Radau's finite-difference Jacobians of the Python right-hand side are the slow part: a shorter horizon
    tight, settle = (1e-10, 0.3) if method == "Radau" else (1e-11, 1.0)
    sc = F.fault_scenario(system, 0.1, True, settle=settle)
    ref, t_stop = _Reference(system, ctl).run(sc, method, tight, tight / 100)
    assert t_stop is None and [r[0] for r in ref] == ["pre-fault", "fault", "post-fault", "reclosed"]
    run = F.simulate_fault(system, ctl, 0.1, True, settle=settle, dt_out=None, rtol=1e-11, atol=1e-13,
                           max_nfev=2_000_000)
    assert run.status == "ok" and run.meta["method"] == "DOPRI5"
    t, y = _stage_ends(run, system)
    n = system.n
    for name, te, yr in ref:
        row = int(np.flatnonzero(np.isclose(t, te, rtol=0, atol=1e-12))[0])
        assert np.max(np.abs(y[row, :n] - yr[:n])) < 2e-7, name  # rad
        assert np.max(np.abs(y[row] - yr)) < 2e-6, name  # rad, rad/s, pu


def test_compiled_stop_instant_of_a_lost_synchronism_matches_the_scipy_event(system):
    # cleared after 0.6 s (beyond the open loop's CCT), not reclosed: a pole slip; the compiled lane's located
    # stop (dense output, bisection) against solve_ivp's event on the same margin pi - |delta_i - delta_COI|
    sc = F.fault_scenario(system, 0.6, False, settle=10.0)
    ref, t_ref = _Reference(system, "open-loop").run(sc, "DOP853", 1e-12, 1e-14)
    assert t_ref is not None and ref[-1][0] == "post-fault"
    run = F.simulate_fault(system, "open-loop", 0.6, False, dt_out=None, rtol=1e-11, atol=1e-13,
                           max_nfev=2_000_000)
    assert run.status == "slip" and "loss of synchronism" in run.message
    assert abs(run.t_stop - t_ref) < 1e-6  # s
    assert np.max(np.abs(run.x[-1, :system.n] - ref[-1][2][:system.n])) < 1e-5  # rad
    assert run.max_coi_angle == pytest.approx(np.pi, abs=1e-9)


def test_scipy_lane_of_the_engines_gives_the_same_fault_run(system):
    # the same loop, stages and stop tests through the event-located lane (SciPy) instead of the compiled one
    a = F.simulate_fault(system, "avr-pss", 0.1, False, settle=2.0, dt_out=None, rtol=1e-10, atol=1e-12)
    b = F.simulate_fault(system, "avr-pss", 0.1, False, settle=2.0, dt_out=None, rtol=1e-10, atol=1e-12,
                         method="DOP853", max_nfev=2_000_000)
    assert a.status == b.status == "ok"
    assert np.max(np.abs(a.x[-1] - b.x[-1])) < 1e-6


# ---------------------------------------------------------------- measurement models of law (16)
@pytest.fixture(scope="module")
def laws(system):
    from smib_analysis.systems.two_area_control import DecentralisedLaw16
    return {m: DecentralisedLaw16(system, reference="machine", measurement=m) for m in C.MEASUREMENTS}


def test_measurement_models_agree_on_the_intact_network_and_differ_where_the_law_sees_the_fault(system, laws):
    rng = np.random.default_rng(5)
    n = system.n
    pre = system.parameter_vector()
    fault = system.parameter_vector((), {system.svc_bus: 1.0 / ANDES_FAULT_IMPEDANCE})
    post = system.parameter_vector(("Line_4",))
    for _ in range(3):
        x = system.equilibrium["x"].copy()
        x[:n] += rng.normal(0, 0.05, n)
        x[2 * n:3 * n] += rng.normal(0, 0.02, n)
        u = {m: law.inputs(x, pre) for m, law in laws.items()}
        assert np.allclose(u[MEASURED], u[ORACLE], rtol=1e-9, atol=1e-9)
        assert np.allclose(u[NOMINAL], u[ORACLE], rtol=1e-9, atol=1e-9)
        for p in (fault, post):
            # nominal: x rebuilt with the law's pre-fault network -- the stage is not seen at all
            assert np.allclose(laws[NOMINAL].inputs(x, p), u[NOMINAL], rtol=1e-12, atol=1e-12)
            # measured sees the stage through its signals only, oracle through its local models too
            um, uo = laws[MEASURED].inputs(x, p), laws[ORACLE].inputs(x, p)
            assert not np.allclose(um, u[MEASURED]) and not np.allclose(um, uo)


# ---------------------------------------------------------------- CCT
def test_cct_bracket_verified_by_runs_either_side_at_tighter_tolerances(system):
    from smib_analysis.studies.two_area_cct import critical_clearing_time
    for ctl in ("open-loop", "avr-pss"):
        p = critical_clearing_time(system, ctl, reclose=False, tol=5e-3, settle=5.0)
        lo, hi = p.bracket
        assert not p.censored and 0 < lo < hi <= lo + 5e-3 + 1e-12 and p.cct == lo
        kw = dict(settle=5.0, dt_out=None, rtol=1e-8, atol=1e-10, max_nfev=200_000)
        assert F.simulate_fault(system, ctl, lo, False, **kw).status == "ok"
        assert F.simulate_fault(system, ctl, hi, False, **kw).status == "slip"


def test_cct_is_zero_with_the_reason_when_x_e_is_unstable(system):
    from smib_analysis.studies.two_area_cct import critical_clearing_time
    from smib_analysis.systems.two_area_study import linear_study
    assert not linear_study(system, ["decentralised-16"])["decentralised-16"]["stable"]
    p = critical_clearing_time(system, "decentralised-16", reclose=True)
    assert p.cct == 0.0 and p.runs == 0 and "x_e not asymptotically stable" in p.reason


def test_cct_study_on_the_serial_executor_matches_the_function(system):
    from smib_analysis.studies.two_area_cct import critical_clearing_time, two_area_cct_study
    r = two_area_cct_study(["open-loop"], reclose=(False,), tol=1e-2, settle=5.0, executor=C.IN_PROCESS_EXECUTOR)
    (row,) = r.rows()
    want = critical_clearing_time(system, "open-loop", reclose=False, tol=1e-2, settle=5.0)
    assert row["cct_s"] == want.cct and row["tol_s"] == 1e-2
    assert "cct_s" in r.to_csv().splitlines()[0]


def test_two_area_studies_on_dask_equal_the_serial_executor():
    # the CCT (compiled-lane runs in the worker) and the robustness draw (reactances drawn there) on a Dask
    # worker process give the serial executor's rows
    from smib_analysis import executor_dask
    if not executor_dask.available():
        pytest.skip('needs the extra "smib-analysis[dask]"')
    from smib_analysis.executor import Executor
    from smib_analysis.studies.two_area_cct import two_area_cct_study
    from smib_analysis.studies.two_area_robustness import two_area_robustness_study
    kc = dict(reclose=(False,), tol=1e-2, settle=5.0)
    kr = dict(n=2, seed=4)
    local = (two_area_cct_study(["avr-pss"], executor="serial", **kc),
             two_area_robustness_study(["open-loop"], executor="serial", **kr))
    with Executor("dask", workers=1) as ex:
        remote = (two_area_cct_study(["avr-pss"], executor=ex, **kc),
                  two_area_robustness_study(["open-loop"], executor=ex, **kr))
    assert remote[0].meta["executor"] != local[0].meta["executor"]
    for a, b in zip(remote, local):
        assert a.rows() == b.rows()


@pytest.mark.parametrize("kwargs,needle", [({"controllers": ["pss"]}, "controller"),
                                           ({"measurements": ["ideal"]}, "measurement"),
                                           ({"measurements": []}, "measurements"),
                                           ({"tol": 0.0}, "tol")])
def test_bad_cct_input_is_one_input_error(kwargs, needle):
    from smib_analysis.studies.two_area_cct import two_area_cct_study
    with pytest.raises(SmibInputError, match=needle):
        two_area_cct_study(executor=C.IN_PROCESS_EXECUTOR, **kwargs)


# ---------------------------------------------------------------- robustness
def test_draws_do_not_depend_on_the_chunking():
    from smib_analysis.studies.two_area_robustness import draw_factors
    whole = draw_factors(0, 7, 3, 0.3, 4)
    assert np.array_equal(whole[4:], draw_factors(4, 7, 3, 0.3, 4))
    assert whole.min() >= 0.7 and whole.max() <= 1.3
    assert not np.array_equal(whole, draw_factors(0, 7, 4, 0.3, 4))


def test_robustness_draw_keeps_x_e_and_judges_each_draw(system):
    from smib_analysis.studies.two_area_robustness import drawn_system, two_area_robustness_study
    f = np.ones((2, system.n))
    f[0] *= 1.2
    plant = drawn_system(system, f)
    assert np.allclose(plant.equilibrium["x"], system.equilibrium["x"])
    assert np.allclose(plant.case.gen["M"], 1.2 * system.case.gen["M"])
    r = two_area_robustness_study(["open-loop"], n=3, seed=1, executor=C.IN_PROCESS_EXECUTOR)
    assert [row["draw"] for row in r.rows()] == [0, 1, 2]
    assert r.summary()["open-loop"]["draws"] == 3


def _hand_built_admittance(case, factors):
    """The bus admittance (pu) from the case's branches with ``x`` times ``factors``: series ``1/(r + j x)`` (with
    ANDES's documented ``1e-8`` pu added to ``r`` and ``x``), half the charging ``j b/2`` at each end (every tap
    of the case is 1 at 0 rad)."""
    ids = list(case.bus_ids)
    Y = np.zeros((len(ids), len(ids)), complex)
    for ln, f in zip(case.lines, factors):
        assert ln["tap"] == 1.0 and ln["phi"] == 0.0 and ln["g"] == ln["g1"] == ln["b1"] == 0.0
        i, k = ids.index(ln["bus1"]), ids.index(ln["bus2"])
        y, sh = 1.0 / ((ln["r"] + 1e-8) + 1j * (ln["x"] * f + 1e-8)), 0.5j * ln["b"]
        Y[i, i] += y + sh
        Y[k, k] += y + sh
        Y[i, k] -= y
        Y[k, i] -= y
    return Y


def _mismatch(case, Y, V):
    """Largest power mismatch (pu) of the bus voltages ``V`` on ``Y``: PQ buses inject minus their load, PV buses
    their set power at their set voltage (the slack is free)."""
    s = V * np.conj(Y @ V)
    ids, bad = list(case.bus_ids), []
    want = {b: 0j for b in ids}
    for b, p, q in zip(case.load_bus, case.load_p, case.load_q):
        want[b] -= p + 1j * q
    pv = dict(zip(case.pv_bus, case.pv_p))
    for b in ids:
        i = ids.index(b)
        if b == case.slack_bus:
            continue
        if b in pv:
            bad.append(abs(s[i].real - (pv[b] + want[b].real)))
        else:
            bad.append(abs(s[i] - want[b]))
    return max(bad)


def test_reactance_draw_changes_the_network_and_its_power_flow(system):
    from smib_analysis.studies.two_area_robustness import (DEFAULT_REACTANCE_SPREAD, draw_factors,
                                                           draw_reactance_factors, drawn_system)
    case, nl = system.case, len(system.case.lines)
    assert DEFAULT_REACTANCE_SPREAD == 0.1
    fx = draw_reactance_factors(0, 5, 0, 0.3, 0.1, system.n, nl)
    assert fx.shape == (5, nl) and 0.9 <= fx.min() < 0.95 and 1.05 < fx.max() <= 1.1
    # the machine factors of a draw are the machine-only draw's: the reactances come after them
    assert np.array_equal(draw_factors(0, 5, 0, 0.3, system.n), draw_factors(0, 5, 0, 0.3, system.n))
    assert np.array_equal(draw_reactance_factors(2, 5, 0, 0.3, 0.1, system.n, nl), fx[2:])
    plant = drawn_system(system, np.ones((2, system.n)), fx[0])
    assert [ln["x"] for ln in plant.case.lines] == pytest.approx([ln["x"] * f for ln, f in zip(case.lines, fx[0])])
    V = plant.power_flow.phasors
    # the drawn plant's power flow solves the hand-built admittance of the drawn branches ...
    assert _mismatch(case, _hand_built_admittance(case, fx[0]), V) < 1e-9
    # ... which the nominal voltages do not, and the equilibrium moves with it
    assert _mismatch(case, _hand_built_admittance(case, fx[0]), system.power_flow.phasors) > 1e-2
    assert _mismatch(case, _hand_built_admittance(case, np.ones(nl)), system.power_flow.phasors) < 1e-9
    assert np.max(np.abs(plant.equilibrium["x"] - system.equilibrium["x"])) > 1e-3
    assert np.max(np.abs(plant.reduced_admittance() - system.reduced_admittance())) > 1e-2


def test_robustness_study_draws_the_reactances_by_default_and_not_at_zero_spread(system):
    from smib_analysis.studies.two_area_robustness import two_area_robustness_study
    a = two_area_robustness_study(["open-loop"], n=2, seed=0, executor=C.IN_PROCESS_EXECUTOR)
    b = two_area_robustness_study(["open-loop"], n=2, seed=0, reactance_spread=0.0, executor=C.IN_PROCESS_EXECUTOR)
    assert a.meta["reactance_spread"] == 0.1 and b.meta["reactance_spread"] == 0.0
    for ra, rb in zip(a.rows(), b.rows()):
        assert ra["M_factor_1"] == rb["M_factor_1"] and rb["x_factor_Line_4"] == 1.0 != ra["x_factor_Line_4"]
        assert ra["inter_area_zeta"] != rb["inter_area_zeta"]  # the network moved the inter-area mode


@pytest.mark.parametrize("kwargs,needle", [({"n": 0}, "n"), ({"seed": -1}, "seed"), ({"spread": 1.0}, "spread"),
                                           ({"reactance_spread": -0.1}, "reactance_spread"),
                                           ({"controllers": ["x"]}, "controller")])
def test_bad_robustness_input_is_one_input_error(kwargs, needle):
    from smib_analysis.studies.two_area_robustness import two_area_robustness_study
    with pytest.raises(SmibInputError, match=needle):
        two_area_robustness_study(executor=C.IN_PROCESS_EXECUTOR, **kwargs)


# ---------------------------------------------------------------- verdict
def _study(stable_coi, stable_ref):
    from types import SimpleNamespace
    mode = SimpleNamespace(eigenvalue=complex(-1, 1), machines=(1, 2), area_share=(0.5, 0.5), as_dict=lambda: {})
    return {"decentralised-16": {"stable": stable_coi, "rightmost": mode, "inter_area": mode},
            "decentralised-16-ref1": {"stable": stable_ref, "rightmost": mode, "inter_area": mode}}


def _cct(ol, coi, ref):
    rows = []
    for name, v in (("open-loop", ol), ("decentralised-16", coi), ("decentralised-16-ref1", ref)):
        for rc in (True, False):
            rows.append({"controller": name, "measurement": C.DEFAULT_MEASUREMENT, "reclose": rc, "cct_s": v,
                         "tol_s": 0.002, "reason": "slip"})
    return rows


@pytest.mark.parametrize("coi,ref,status", [(0.5, 0.5, "supported"), (0.499, 0.6, "supported"),
                                            (0.4, 0.6, "partly supported")])
def test_verdict_judges_the_cct_against_the_open_loop(coi, ref, status):
    from smib_analysis.systems.two_area_study import remark1_verdict
    v = remark1_verdict(_study(True, True), None, cct=_cct(0.5, coi, ref))
    assert v["status"] == status
    assert v["cct_by_reading"]["decentralised-16"] is (coi >= 0.5 - 0.002)
    assert "critical clearing time" in v["criterion"]
    assert not any("not judged" in r for r in v["reasons"])
    assert "not judged" in " ".join(remark1_verdict(_study(True, True))["reasons"])


def test_decentralised_law_on_a_system_that_is_not_the_two_area_one_is_one_error():
    from smib_analysis.parameters import PlantParameters
    from smib_analysis.systems.two_area_control import DecentralisedLaw16
    with pytest.raises(SmibInputError, match="system"):
        DecentralisedLaw16(PlantParameters())
