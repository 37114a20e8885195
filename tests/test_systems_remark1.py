"""Remark 1 on the two-area system: the decentralised law (16), the AVR+PSS baseline, the study, the proof.

Expectations are independent of the code under test: the SMIB's own law (16) (a machine against an
infinite bus), central differences, the power flow's voltages, the open loop's eigenvalues.
"""

import dataclasses

import numpy as np
import pytest
import sympy as sp

from smib_analysis import model as smib_model
from smib_analysis import symbols as S
from smib_analysis.codegen import compile_expressions
from smib_analysis.controllers.backstepping_like import BacksteppingLike, BacksteppingLikeGains
from smib_analysis.errors import SmibInputError
from smib_analysis.systems import two_area_control as TC
from smib_analysis.systems import two_area_model as TM

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def system():
    from smib_analysis.systems.two_area import TwoAreaSystem
    return TwoAreaSystem()


@pytest.fixture(scope="module")
def law(system):
    return TC.DecentralisedLaw16(system)


# ---------------------------------------------------------------- 1. the law
SMIB_VALUES = {S.X_dp: 0.3, S.X_T: 0.1, S.X_L: 0.5, S.V: 1.05, S.M: 0.04, S.D: 0.01, S.T0: 6.0, S.X_d: 1.8,
               S.B_C: 0.3, S.B_L0: 0.3, S.T_r: 0.02, S.P_m: 0.9, S.delta_e: 0.8, S.omega_s: 376.99}


@pytest.mark.parametrize("signals,speed", [(m, "absolute") for m in TC.SIGNALS] + [(TC.NETWORK, "reference")])
def test_law_reduces_to_the_smib_law_16_against_an_infinite_bus(signals, speed):
    """Machine 1 against 'machine 2' = an infinite bus V/0 at omega_s (reference machine 2), SVC between
    X'_d + X_T and X_L: the decentralised law is the SMIB's law (16) (on the model with the network's I_d)."""
    v = SMIB_VALUES
    y, ls = TM.symbols_for(2), TC.law_symbols(2)
    law = TC.decentralised_law(2, 0, "machine", 1, speed=speed, signals=signals)
    x1, xl = v[S.X_dp] + v[S.X_T], v[S.X_L]
    B = {(0, 0): -1 / x1, (0, 2): 1 / x1, (2, 0): 1 / x1, (1, 1): -1 / xl, (1, 2): 1 / xl, (2, 1): 1 / xl,
         (2, 2): -1 / x1 - 1 / xl}
    params = {y.M[0]: v[S.M], y.D[0]: v[S.D], y.T0[0]: v[S.T0], y.X_d[0]: v[S.X_d], y.X_dp[0]: v[S.X_dp],
              y.M[1]: 1.0, y.D[1]: 0.0, y.T0[1]: 1.0, y.X_d[1]: 1.0, y.X_dp[1]: 0.5,
              S.omega_s: v[S.omega_s], S.B_C: v[S.B_C], S.B_L0: v[S.B_L0], S.T_r: v[S.T_r],
              y.P_m[0]: v[S.P_m], y.P_m[1]: 0.0, ls.theta_e[0]: v[S.delta_e], ls.theta_e[1]: 0.0,
              ls.E_e[0]: 1.1, ls.E_e[1]: v[S.V]}
    params.update({y.G[a][b]: 0.0 for a in range(3) for b in range(3)})
    params.update({y.B[a][b]: B.get((a, b), 0.0) for a in range(3) for b in range(3)})
    c = BacksteppingLikeGains(c1=7.0, c2=3.0, c3=5.0)
    params.update(dict(zip(ls.gains[:3], c.values())))
    params.update(dict(zip(ls.gains[3:], (1.0, 1.0, 1.0))))
    params.update({c: params[q] for q, c in zip(y.params, TC.controller_parameters(2)) if q in params})
    f, g = smib_model.derived_fg(e_dynamics="network")
    smib = BacksteppingLike(c).law_from(f, g)
    smib_u = sp.Matrix([S.T0 * smib[0], S.T_r * smib[1]]).xreplace(
        dict(zip(S.X, smib_model.state_map()))).xreplace(c.substitution())
    one = compile_expressions(smib_u.xreplace(v), [(S.delta, S.omega, S.E, S.B_L)], "math")
    two = compile_expressions(sp.ImmutableMatrix([law[0], law[2]]).xreplace(params), [y.states], "math")
    rng = np.random.default_rng(3)
    for _ in range(5):
        d, w, e, b = 0.8 + rng.normal(0, 0.2), v[S.omega_s] + rng.normal(0, 1), 1.1 + rng.normal(0, 0.1), \
            0.3 + rng.normal(0, 0.05)
        state = [d, 0.0, w, v[S.omega_s], e, v[S.V], b]
        got = two(state)
        want = one((d, w, e, b))
        assert np.allclose(got, want, rtol=1e-9, atol=1e-9), (got, want)


def test_closed_loop_equilibrium_is_the_open_loop_x_e(law, system):
    # at x_e: dx/dt = 0 and the law's inputs are the open loop's u_fe and u_r = 0
    assert law.equilibrium_residual() < 1e-9
    assert np.allclose(law.inputs(system.equilibrium["x"]), system.equilibrium["u"], rtol=0, atol=1e-9)


def test_closed_loop_jacobian_equals_central_differences(law, system):
    x0 = np.array(system.equilibrium["x"], float)
    rng = np.random.default_rng(0)
    x = x0 + np.concatenate([rng.normal(0, 0.02, 4), rng.normal(0, 0.1, 4), rng.normal(0, 0.01, 4), [0.01]])
    J = law.jacobian(x)
    h = 1e-6
    num = np.column_stack([(law.rhs(x + h * e) - law.rhs(x - h * e)) / (2 * h) for e in np.eye(len(x))])
    assert np.allclose(J, num, rtol=1e-5, atol=1e-4 * np.abs(num).max())


def test_bad_gains_and_machines_are_one_clear_error(system):
    with pytest.raises(SmibInputError, match="gains"):
        TC.DecentralisedLaw16(system, gains=(BacksteppingLikeGains(),) * 3)
    with pytest.raises(SmibInputError, match="svc_machine"):
        TC.DecentralisedLaw16(system, svc_machine=5)
    with pytest.raises(SmibInputError, match="reference"):
        TC.DecentralisedLaw16(system, reference="slack")


# ---------------------------------------------------------------- 2. AVR + PSS
def test_terminal_voltage_at_the_equilibrium_is_the_power_flow_voltage(system):
    from smib_analysis.systems.two_area_baseline import terminal_voltage_jacobian
    vt, _ = terminal_voltage_jacobian(system)
    gi = [system.case.bus_index(b) for b in system.case.gen_bus]
    assert np.allclose(vt, system.power_flow.v[gi], rtol=0, atol=1e-10)


def test_avr_pss_with_zero_gains_adds_only_its_own_poles(system):
    from smib_analysis.systems.two_area_baseline import KUNDUR_AVR_PSS, avr_pss_closed_loop
    from smib_analysis.systems.two_area_linear import open_loop_statespace
    g = dataclasses.replace(KUNDUR_AVR_PSS, K_A=1e-12, K_STAB=1e-12)
    ev = np.sort_complex(np.linalg.eigvals(avr_pss_closed_loop(system, g).A))
    ol = np.linalg.eigvals(open_loop_statespace(system).A)
    own = [-1 / g.T_R, -1 / g.T_w, -1 / g.T2, -1 / g.T4] * system.n
    want = np.sort_complex(np.concatenate([ol, own]))
    assert np.allclose(ev, want, atol=1e-5)


# ---------------------------------------------------------------- 3. the verdict's logic
def _fake(stable):
    from smib_analysis.systems.two_area_study import ModeRow
    r = ModeRow(complex(-1.0 if stable else 1.0, 2.0), 0.1, 0.3, (0.5, 0.5), 0.9, (1, 3))
    return {"inter_area": r, "stable": stable, "rightmost": r, "modes": (r,)}


def test_verdict_follows_stability_of_every_reading():
    from smib_analysis.systems.two_area_study import remark1_verdict
    assert remark1_verdict({"decentralised-16": _fake(True), "decentralised-16-ref1": _fake(True)})["holds"]
    v = remark1_verdict({"decentralised-16": _fake(False), "decentralised-16-ref1": _fake(True)})
    assert not v["holds"] and v["status"] == "partly supported" and "unstable" in v["reasons"][0]
    v = remark1_verdict({"decentralised-16": _fake(False), "decentralised-16-ref1": _fake(False)})
    assert v["status"] == "not supported"
    from smib_analysis.checks.record import INCONSISTENT, CheckRecord
    failed = [CheckRecord("(17)", "dV/dt < 0", "a", "b", INCONSISTENT, note="coupling")]
    v = remark1_verdict({"decentralised-16": _fake(True), "decentralised-16-ref1": _fake(True)}, failed)
    assert v["status"] == "partly supported" and any("coupling" in r for r in v["reasons"])


# ---------------------------------------------------------------- 4. the proof
def test_rate_decomposition_is_exact_and_is_17_without_coupling():
    from smib_analysis.systems.two_area_proof import rate_decomposition
    d = rate_decomposition()
    assert d["residual"] == 0
    D1, D3, D4, U = sp.symbols("D1 D3 D4 U", real=True)
    from smib_analysis.controllers.base import generic_model
    ctl = BacksteppingLike()
    f, g = generic_model()
    v2 = ctl.law_from(f, g)[1]
    rest = sum(e for k, e in d["terms"].items() if k != "(17)").subs({D1: 0, D3: 0, D4: 0}).subs(U, v2)
    assert sp.simplify(rest) == 0
    # and each named coupling term is really there: a nonzero D1 alone changes the rate
    assert sp.simplify(d["terms"]["reference motion"].subs(D1, 1)) != 0


def test_composite_rate_equals_the_derivative_of_v_along_the_flow(law, system):
    from smib_analysis.systems.two_area_proof import LyapunovStudy
    st = LyapunovStudy(law)
    x0 = np.asarray(system.equilibrium["x"], float)
    assert np.allclose(st.z(x0), 0, atol=1e-9)
    rng = np.random.default_rng(5)
    x = x0 + np.concatenate([rng.normal(0, 0.05, 4), rng.normal(0, 0.2, 4), rng.normal(0, 0.02, 4), [0.02]])
    _, rate, _ = st.rate(x)
    f = law.rhs(x)
    h = 1e-6
    V = lambda y: 0.5 * st.z(y) @ st.z(y)  # noqa: E731
    assert np.isclose(rate, (V(x + h * f) - V(x - h * f)) / (2 * h), rtol=1e-5)


# ---------------------------------------------------------------- 5. CLI
def test_cli_linear_two_area_controllers(capsys):
    from tests.helpers import run_cli
    code, out, err = run_cli(["linear", "--system", "two-area", "--controller", "open-loop",
                              "--controller", "avr-pss"], capsys)
    assert code == 0 and "two-area, avr-pss: x_e asymptotically stable" in out and "inter-area mode" in out


def test_cli_linear_two_area_unknown_controller_is_one_line_exit_2(capsys):
    from tests.helpers import run_cli
    code, out, err = run_cli(["linear", "--system", "two-area", "--controller", "lqr"], capsys)
    assert code == 2 and "decentralised-16" in err and len(err.strip().splitlines()) == 1


# ---------------------------------------------------------------- 6. closed-loop time domain
def test_closed_loop_line_trip_settles_at_a_post_trip_equilibrium(system):
    from smib_analysis.systems import two_area_closed_tds as CT
    from smib_analysis.systems import two_area_tds as TD
    law = TC.DecentralisedLaw16(system, reference="machine", ref_machine=1, measurement="oracle")  # told of the trip
    run = CT.simulate_closed_loop(law, TD.line_trip_scenario(system.case, t_trip=0.5, t_end=8.0))
    assert run.status == "ok"
    pre = run.x[run.t <= 0.5]
    assert np.allclose(pre, system.equilibrium["x"], rtol=0, atol=1e-8)  # x_e is kept before the trip
    pp = system.parameter_vector(("Line_8",))
    # the stable closed loop comes to a synchronous motion on the post-trip network: equal angle rates
    # (a common frequency offset: no governor, D = 0), every other rate zero
    f = law.rhs(run.x[-1], pp)
    n = system.n
    assert np.ptp(f[:n]) < 1e-4 and np.max(np.abs(f[n:])) < 1e-3
    c = CT.coi_angles(run, system)
    assert np.allclose(c @ system.case.gen["M"], 0, atol=1e-9)
