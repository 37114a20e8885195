"""A user's own controller on the two-area system (smib_analysis.systems.two_area_user): a re-declaration of the
decentralised law (16) against the registered law, a per-machine AVR against a hand computation, and bad input."""

import json
import os

import numpy as np
import pytest
import sympy as sp

from smib_analysis.choices import SYSTEM_MACHINES
from smib_analysis.controllers.declare import UserController
from smib_analysis.errors import SmibInputError
from smib_analysis.spec import LoopSpec
from smib_analysis.systems.two_area import NO_SVC, TwoAreaSystem
from smib_analysis.systems.two_area_user import UserNetworkLaw
from tests.helpers import run_cli

EXAMPLE = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "controllers", "two_area_avr.py")


class Law16Ref1(UserController):
    """Law (16) per machine on its local model, angles from machine 1, written from the paper's (12), (14), (16)
    through the user API only (an independent transcription of systems/two_area_control.py's construction)."""

    system = "two-area"
    name = "user_law16_ref1"
    label = "law (16) re-declared"
    provenance = "tests: law (16) of the paper, (12), (14), (16), on each machine's local model"
    gains = {"c1": 10.0, "c2": 10.0, "c3": 10.0}
    gain_units = {"c1": "1/s", "c2": "1/s", "c3": "1/s"}
    SVC_MACHINE = 2  # G3 (0-based): the registered law's default, the largest |Y_ks| (asserted in the test)

    def feedback(self, d):
        n, p, k = d.n, d.p, d.k
        theta_e = [d.delta_e[j] - d.delta_e[0] for j in range(n)]
        u_f, u_r = [], None
        for i in range(n):
            th = sp.Symbol("th_local", real=True)
            # the local model: the other machines frozen at the equilibrium (angles from machine 1)
            frozen = {d.delta[j]: (th if j == i else theta_e[j]) for j in range(n)}
            frozen.update({d.E[j]: d.E_e[j] for j in range(n) if j != i})
            P = d.model_P_E[i].xreplace(frozen)
            P3 = P.xreplace({d.B_L: p.B_C})  # B_sh = B_L - B_C = 0: the power without the SVC
            P4 = P - P3
            x2 = d.omega[i] - p.omega_s
            e_dot = (-d.E[i] - (p.X_d[i] - p.X_dp[i]) * d.I_d[i]) / p.T0[i]  # measured I_d
            b_dot = -(d.B_L - p.B_L0) / p.T_r                                # the corrected lag
            f3 = sp.diff(P3, th) * x2 + sp.diff(P3, d.E[i]) * e_dot
            g31 = sp.diff(P3, d.E[i])
            f4 = sp.diff(P4, th) * x2 + sp.diff(P4, d.E[i]) * e_dot + sp.diff(P4, d.B_L) * b_dot
            g41, g42 = sp.diff(P4, d.E[i]), sp.diff(P4, d.B_L)
            here = {th: d.delta[i] - d.delta[0]}
            x1 = d.delta[i] - d.delta[0] - theta_e[i]
            x3 = P3.xreplace(here)
            x4 = d.P_E[i] - x3  # measured P_E
            M, D, Pm = p.M[i], p.D[i], d.P_m[i]
            c1, c2, c3 = k.c1[i], k.c2[i], k.c3[i]
            common = (c1 + 1) * x1 / 2 + (c1 + 1 - D / M) * x2 / 2
            PP, QQ = common + (Pm - x3) / M, common - x4 / M                 # (12)
            x2dot = (Pm - D * x2 - x3 - x4) / M
            rest = c1 * x1 + (c1 + 3) * x2 / 2 + (c1 + 1 - D / M) * x2dot / 2
            Pt, Qt = c2 * PP + rest, c3 * QQ + rest                          # (14)
            f3, g31, f4, g41, g42 = (e.xreplace(here) for e in (f3, g31, f4, g41, g42))
            v1 = (-f3 + M * Pt) / g31                                        # (16)
            v2 = (-f4 - g41 * v1 + M * Qt) / g42
            u_f.append(p.T0[i] * v1)
            if i == self.SVC_MACHINE:
                u_r = p.T_r * v2
        return u_f + [u_r]


class ProportionalAvr(UserController):
    system = "two-area"
    name = "user_p_avr"
    label = "P AVR"
    provenance = "tests: a proportional AVR per machine and an SVC voltage regulator"
    gains = {"K_A": (10.0, 20.0, 30.0, 40.0), "K_V": 3.0}
    gain_units = {"K_A": "pu/pu", "K_V": "pu/pu"}

    def feedback(self, d):
        return [d.u_fe[i] + d.k.K_A[i] * (d.V_te[i] - d.V_t[i]) for i in range(d.n)] + [d.k.K_V[0] * (d.V_se - d.V_s)]


class AvrNoSvc(ProportionalAvr):
    name = "user_p_avr_no_svc"
    svc_input = False

    def feedback(self, d):
        return super().feedback(d)[:-1]


@pytest.fixture(scope="module")
def law16(system):
    return UserNetworkLaw(system, Law16Ref1)


def test_machines_of_the_declaration_are_the_cases(system):
    assert SYSTEM_MACHINES["two-area"] == system.n


def test_redeclared_law16_equals_the_registered_law_at_states_and_in_its_jacobian(system, law16):
    from smib_analysis.systems.two_area_control import DecentralisedLaw16
    ref = DecentralisedLaw16(system, reference="machine", ref_machine=1)
    assert ref.svc_machine == Law16Ref1.SVC_MACHINE + 1
    rng = np.random.default_rng(7)
    x0 = system.equilibrium["x"]
    for _ in range(3):
        x = x0 + 0.05 * rng.standard_normal(x0.size) * np.r_[np.ones(4), np.zeros(4), 0.2 * np.ones(4), 0.5]
        assert np.allclose(law16.inputs(x), ref.inputs(x), rtol=1e-10, atol=1e-10)
    A, B = law16.jacobian(), ref.jacobian()
    assert np.max(np.abs(A - B)) < 1e-8 * np.max(np.abs(B))
    assert law16.equilibrium_residual() < 1e-12


def test_redeclared_law16_trajectory_equals_the_registered_laws(system, law16):
    from smib_analysis.systems import two_area_tds as TD
    from smib_analysis.systems.two_area_loop import TwoAreaLoop
    user = TwoAreaLoop(system, law16)
    ref = LoopSpec("decentralised-16-ref1", system="two-area").build()
    sc = TD.line_trip_scenario(system.case, line="Line_8", t_end=6.0)
    a, b = (TD.run_loop(lp, sc, rtol=1e-10, atol=1e-12, voltages=False) for lp in (user, ref))
    assert a.status == b.status
    assert np.max(np.abs(a.x[:, :4] - b.x[:, :4])) < 1e-7  # the trip moves delta by ~0.05 rad: a real trajectory
    assert np.max(np.abs(a.x[:, :4] - a.x[0, :4])) > 1e-2


def test_proportional_avr_equals_a_hand_computation_at_a_state(system):
    law = UserNetworkLaw(system, ProportionalAvr)
    n = system.n
    x = system.equilibrium["x"].copy()
    x[:n] += np.array([0.1, -0.05, 0.02, 0.0])
    x[2 * n:3 * n] *= np.array([1.02, 0.99, 1.0, 1.01])
    x[-1] += 0.05
    # by hand: the bus voltages from the network's linear solve (not the symbolic reduction the law uses)
    vb0 = np.abs(system.bus_voltages(system.equilibrium["x"])[0])
    vb = np.abs(system.bus_voltages(x)[0])
    gi = [system.case.bus_index(b) for b in system.case.gen_bus]
    vt0, vt = vb0[gi], vb[gi]  # the machines' terminals are their buses (E' behind r_a + j x'_d)
    u_e = system.equilibrium["u"]
    k_a = np.array([10.0, 20.0, 30.0, 40.0])
    expected_uf = u_e[:n] + k_a * (vt0 - vt)
    s = system.case.bus_index(8)
    expected_ur = 3.0 * (vb0[s] - vb[s])
    u = law.inputs(x)
    assert np.max(np.abs(u[:n] - expected_uf)) < 1e-9 and abs(u[-1] - expected_ur) < 1e-10
    assert np.max(np.abs(u[:n] - u_e[:n])) > 1e-2  # the state is away from x_e: the gains matter
    assert np.all(u[n:2 * n] == u_e[n:2 * n])


def test_gains_per_machine_are_fields_and_a_dict_sets_one_or_every_machine(system):
    names = [f.name for f in __import__("dataclasses").fields(ProportionalAvr.gains_type)]
    assert names == ["K_A_1", "K_A_2", "K_A_3", "K_A_4", "K_V_1", "K_V_2", "K_V_3", "K_V_4"]
    law = UserNetworkLaw(system, ProportionalAvr, {"K_A": 5.0, "K_V_1": 2.0})
    assert law.gains.values() == (5.0, 5.0, 5.0, 5.0, 2.0, 3.0, 3.0, 3.0)


# ------------------------------------------------------------------ bad input
def test_gains_of_the_wrong_count_are_refused():
    with pytest.raises(SmibInputError, match="one value per machine"):
        class Three(UserController):  # noqa: F841
            system = "two-area"
            name = "three"
            label = provenance = "x"
            gains = {"K_A": (1.0, 2.0, 3.0)}
            gain_units = {"K_A": "pu/pu"}
    with pytest.raises(SmibInputError, match="one per machine: 4"):
        LoopSpec(ProportionalAvr(), system="two-area", gains={"K_A": (1.0, 2.0)}).build()
    from smib_analysis.controllers.backstepping_like import BacksteppingLikeGains
    with pytest.raises(SmibInputError, match="one per machine"):
        LoopSpec("decentralised-16", system="two-area", gains=(BacksteppingLikeGains(),) * 3).build()


@pytest.mark.parametrize("body,match", [
    ({"feedback": lambda self, d: [d.u_fe[i] for i in range(d.n)]}, "5 expressions"),
    ({"feedback": lambda self, d: [d.u_fe[i] + sp.Symbol("z") for i in range(d.n)] + [0]}, "free symbols"),
    ({"feedback": lambda self, d: [d.E[i] for i in range(d.n)] + [0]}, "holds the plant at x_e"),
    ({"feedback": lambda self, d: ["u"] * 5}, "never parsed"),
    ({"gain_units": None}, "gain_units"),
    ({"lyapunov_candidate": lambda self, d: None}, "lyapunov_candidate"),
])
def test_bad_declarations_are_one_input_error(system, body, match):
    attrs = {"system": "two-area", "name": "bad_decl", "label": "b", "provenance": "b", "gains": {"K": 1.0},
             "gain_units": {"K": "pu"}, "feedback": lambda self, d: [d.u_fe[i] for i in range(d.n)] + [0]}
    attrs.update(body)
    with pytest.raises(SmibInputError, match=match):
        cls = type("Bad", (UserController,), attrs)
        UserNetworkLaw(system, cls)


def test_laws_on_the_wrong_system_are_refused_before_work(system):
    with pytest.raises(SmibInputError, match="declared for system 'two-area'"):
        LoopSpec(ProportionalAvr()).build()
    from smib_analysis.controllers.declare import UserController as U

    class Smib(U):
        name = "smib_law_x"
        label = provenance = "s"
        states = "physical"

        def feedback(self, d):
            return list(d.u_e)
    with pytest.raises(SmibInputError, match="declared for system 'smib'"):
        LoopSpec(Smib(), system="two-area").build()
    with pytest.raises(SmibInputError, match="SMIB law"):
        LoopSpec("backstepping_like", system="two-area").build()


def test_svc_input_on_the_system_without_an_svc_is_refused_and_the_field_law_runs():
    plain = TwoAreaSystem(svc_bus=NO_SVC)
    with pytest.raises(SmibInputError, match="without an SVC input"):
        UserNetworkLaw(plain, ProportionalAvr)
    law = UserNetworkLaw(plain, AvrNoSvc)
    x = plain.equilibrium["x"].copy()
    x[0] += 0.1
    assert law.inputs(x)[-1] == 0.0 and law.rhs(x)[-1] == 0.0


def test_cli_runs_the_example_on_the_two_area_system(capsys, tmp_path):
    out = tmp_path / "run.json"
    code, _, err = run_cli(["simulate", "--system", "two-area", "--controller", f"{EXAMPLE}:TwoAreaAvr",
                            "--t-end", "4", "--json", str(out)], capsys)
    assert code == 0, err
    d = json.loads(out.read_text())
    assert d["controller"] == "two_area_avr" and d["status"] == "ok", d
    assert d["provenance"].startswith("examples/controllers/two_area_avr.py")
    code, text, err = run_cli(["linear", "--system", "two-area", "--controller", f"{EXAMPLE}:TwoAreaAvr"], capsys)
    assert code == 0 and "two_area_avr: x_e asymptotically stable" in text, err


@pytest.mark.parametrize("argv", [
    ["simulate", "--case", "1", "--controller", f"{EXAMPLE}:TwoAreaAvr"],
    ["linear", "--controller", f"{EXAMPLE}:TwoAreaAvr"],
    ["simulate", "--system", "two-area", "--svc-bus", "none", "--controller", f"{EXAMPLE}:TwoAreaAvr"],
    ["linear", "--system", "two-area", "--controller", "examples/controllers/pss_avr.py:PssAvr"],
    ["cct", "--system", "two-area", "--controller", "examples/controllers/pss_avr.py:PssAvr"],
    ["report", "--system", "two-area", "--controller", f"{EXAMPLE}:TwoAreaAvr"],
])
def test_cli_wrong_system_or_svc_is_one_line_exit_2(argv, capsys):
    code, out, err = run_cli(argv, capsys)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err


def test_a_changed_law_of_the_same_class_name_gets_other_code(system):
    # the generated code is cached on disk by the law's digest: a class edited in a script (same name, no file
    # digest) must not reuse the old law's code
    def make(gain_sign):
        attrs = {"system": "two-area", "name": "edited_law", "label": "e", "provenance": "e", "gains": {"K": 1.0},
                 "gain_units": {"K": "pu s/rad"},
                 "feedback": lambda self, d: [d.u_fe[i] + gain_sign * d.k.K[i] * (d.omega[i] - d.p.omega_s)
                                              for i in range(d.n)] + [0]}
        return type("Edited", (UserController,), attrs)
    a, b = UserNetworkLaw(system, make(1.0)), UserNetworkLaw(system, make(-1.0))
    assert a.lane_key() != b.lane_key()
    x = system.equilibrium["x"].copy()
    x[4] += 1.0  # omega_1 - omega_s = 1 rad/s
    assert a.inputs(x)[0] - b.inputs(x)[0] == pytest.approx(2.0, abs=1e-12)


def test_smib_report_refuses_a_two_area_law_before_writing(capsys, tmp_path):
    out = tmp_path / "r"
    code, text, err = run_cli(["report", "--controller", f"{EXAMPLE}:TwoAreaAvr", "--out", str(out)], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "declared for 'two-area'" in err, err
    assert not out.exists()


def test_list_records_the_system_units_and_provenance_of_a_two_area_law(capsys):
    code, out, err = run_cli(["list", "--controller", f"{EXAMPLE}:TwoAreaAvr", "--json"], capsys)
    assert code == 0, err
    entry = next(c for c in json.loads(out)["user_controllers"] if c["name"] == "two_area_avr")
    assert entry["system"] == "two-area" and entry["gain_units"]["K_S"] == "pu s/rad"
    assert entry["gains"]["K_A_4"] == 20.0 and entry["provenance"].startswith("examples/controllers/two_area_avr.py")


def test_simulate_gain_sets_a_user_laws_gain_per_machine_or_on_every_machine(capsys):
    code, out, err = run_cli(["simulate", "--system", "two-area", "--controller", f"{EXAMPLE}:TwoAreaAvr",
                              "--gain", "K_A=30", "--gain", "K_S_2=1", "--t-end", "3", "--json", "-"], capsys)
    assert code == 0, err
    g = json.loads(out)["gains"]
    assert [g[f"K_A_{i}"] for i in range(1, 5)] == [30.0] * 4 and [g[f"K_S_{i}"] for i in range(1, 5)] == [2, 1, 2, 2]
    for argv in (["--controller", f"{EXAMPLE}:TwoAreaAvr", "--gain", "K_Z=1"],
                 ["--controller", "decentralised-16", "--gain", "c1=3"]):
        code, out, err = run_cli(["simulate", "--system", "two-area", *argv], capsys)
        assert code == 2 and len(err.strip().splitlines()) == 1 and "--gain" in err, err


@pytest.mark.parametrize("measurement", ["nominal", "oracle"])
def test_measurement_models_mean_on_a_user_law_what_they_mean_on_law16(system, measurement):
    # on a tripped network the three models differ (the signals or the local models see the trip or not)
    from smib_analysis.systems.two_area_control import DecentralisedLaw16
    user = UserNetworkLaw(system, Law16Ref1, measurement=measurement)
    ref = DecentralisedLaw16(system, reference="machine", ref_machine=1, measurement=measurement)
    p = system.parameter_vector(("Line_8",))
    x = system.equilibrium["x"].copy()
    x[:4] += np.array([0.03, -0.02, 0.01, 0.0])
    assert np.allclose(user.inputs(x, p), ref.inputs(x, p), rtol=1e-10, atol=1e-10)
    measured = DecentralisedLaw16(system, reference="machine", ref_machine=1)
    assert np.max(np.abs(ref.inputs(x, p) - measured.inputs(x, p))) > 1e-4  # the models do differ here
