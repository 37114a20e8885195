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
    m = F.closed_loop_model(system, "avr-pss")
    y0 = m.y0()
    pp = system.parameter_vector()
    assert np.max(np.abs(m.rhs(y0, pp))) < 1e-9
    h = 1e-6
    J = np.column_stack([(m.rhs(y0 + h * e, pp) - m.rhs(y0 - h * e, pp)) / (2 * h) for e in np.eye(len(y0))])
    mine = np.sort_complex(np.linalg.eigvals(J))
    ref = np.sort_complex(np.linalg.eigvals(avr_pss_closed_loop(system).A))
    big = np.abs(ref) > 1e-4
    assert len(mine) == len(ref)
    assert np.allclose(np.sort_complex(mine[np.abs(mine) > 1e-4]), ref[big], rtol=1e-4, atol=1e-4)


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


@pytest.mark.parametrize("kwargs,needle", [({"n": 0}, "n"), ({"seed": -1}, "seed"), ({"spread": 1.0}, "spread"),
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
