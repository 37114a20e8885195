"""The two-area system without an SVC (``svc_bus="none"``, smib_analysis.systems.two_area): its network, its
equilibrium, its open loop and AVR + PSS, and the refusal of a law with an SVC input."""

import json

import numpy as np
import pytest

from smib_analysis.errors import SmibInputError
from smib_analysis.spec import LoopSpec
from smib_analysis.systems.two_area import NO_SVC, TwoAreaSystem
from tests.helpers import run_cli


@pytest.fixture(scope="module")
def plain():
    return TwoAreaSystem(svc_bus=NO_SVC)


def _kron(Y, keep):
    """Eliminate every node not in ``keep`` from the admittance ``Y`` (pu) at once."""
    elim = [k for k in range(len(Y)) if k not in keep]
    return Y[np.ix_(keep, keep)] - Y[np.ix_(keep, elim)] @ np.linalg.solve(Y[np.ix_(elim, elim)], Y[np.ix_(elim, keep)])


def test_no_svc_electrical_power_is_the_plain_network_reduced_to_the_machines(plain):
    # second method: the whole network (machines behind x'_d, constant-impedance loads, no shunt anywhere) reduced in
    # one step to the four internal nodes, P_i = Re(E_i conj(sum_j Y_ij E_j)); the model instead keeps bus 8 and
    # solves its KCL with the SVC's B_sh symbolically, so this fails if a shunt is left at bus 8
    n = plain.n
    y4 = _kron(plain._extended_admittance(), list(range(n)))
    rng = np.random.default_rng(3)
    x0, u0 = plain.equilibrium["x"], plain.equilibrium["u"]
    for _ in range(3):
        x = x0.copy()
        x[:n] += 0.3 * rng.standard_normal(n)
        x[2 * n:3 * n] *= 1 + 0.1 * rng.standard_normal(n)
        e = x[2 * n:3 * n] * np.exp(1j * x[:n])
        p_hand = (e * np.conj(y4 @ e)).real
        m = plain.case.gen["M"] / plain.omega_s
        p_model = u0[n:2 * n] - m * plain.rhs(x)[n:2 * n]  # dw/dt = (P_m - P_E)/M with D = 0
        assert np.max(np.abs(p_model - p_hand)) < 1e-10


def test_no_svc_equilibrium_is_the_power_flow_and_b_l_is_zero(plain):
    n, eq = plain.n, plain.equilibrium
    assert plain.B_C == 0.0 and eq["x"][-1] == 0.0 and eq["u"][-1] == 0.0
    assert np.max(np.abs(plain.rhs(eq["x"]))) < 1e-10
    # the machines' electrical power at the equilibrium is the power flow's generation (independent: Newton)
    y4 = _kron(plain._extended_admittance(), list(range(n)))
    e = eq["x"][2 * n:3 * n] * np.exp(1j * eq["x"][:n])
    assert np.max(np.abs((e * np.conj(y4 @ e)).real - plain.power_flow.p_gen)) < 1e-9


def test_no_svc_equals_the_svc_variant_with_its_shunt_held_at_zero(plain, system):
    # B_L = B_C in the SVC variant is B_sh = 0: every row but B_L's must be the plain network's at any state
    n = plain.n
    rng = np.random.default_rng(5)
    x = plain.equilibrium["x"].copy()
    x[:n] += 0.2 * rng.standard_normal(n)
    xs = x.copy()
    xs[-1] = system.B_C
    assert np.max(np.abs(plain.rhs(x)[:-1] - system.rhs(xs)[:-1])) < 1e-10
    assert plain.rhs(x)[-1] == 0.0  # B_L stays identically 0


def test_no_svc_open_loop_modes_are_the_svc_variants_without_its_lag(plain, system):
    from smib_analysis.systems.two_area_linear import open_loop_statespace
    ol, ols = open_loop_statespace(plain), open_loop_statespace(system)
    assert ol.nstates == ols.nstates - 1 and "B_L" not in ol.state_labels and "u_r" not in ol.input_labels
    ev = np.sort_complex(np.linalg.eigvals(ol.A))
    evs = list(np.linalg.eigvals(ols.A))
    evs.pop(int(np.argmin(np.abs(np.array(evs) + 1.0 / system.T_r))))  # the SVC's -1/T_r (corrected lag)
    assert np.max(np.abs(ev - np.sort_complex(np.array(evs)))) < 1e-8


def test_no_svc_avr_pss_runs_and_keeps_the_svc_variants_modes(plain, system):
    from smib_analysis.systems.two_area_study import closed_loop
    a = np.sort_complex(np.linalg.eigvals(closed_loop(plain, "avr-pss").A))
    b = list(np.linalg.eigvals(closed_loop(system, "avr-pss").A))
    b.pop(int(np.argmin(np.abs(np.array(b) + 1.0 / system.T_r))))  # u_r is not fed back: B_L's row decouples
    assert len(a) == len(b) and np.max(np.abs(a - np.sort_complex(np.array(b)))) < 1e-6


def test_no_svc_open_loop_tie_fault_is_the_svc_variants(plain, system):
    from smib_analysis.systems import two_area_tds as TD
    from smib_analysis.systems.two_area_loop import TwoAreaLoop
    runs = []
    for s in (plain, system):
        sc = TD.tie_fault_scenario(s.case, bus=8, circuit="Line_4", t_end=3.0)
        runs.append(TD.run_loop(TwoAreaLoop(s), sc, rtol=1e-9, atol=1e-11, voltages=False))
    assert runs[0].status == runs[1].status
    assert np.max(np.abs(runs[0].x[:, :-1] - runs[1].x[:, :-1])) < 1e-7
    assert np.all(runs[0].x[:, -1] == 0.0)


def test_svc_law_on_the_system_without_an_svc_is_refused_before_work():
    with pytest.raises(SmibInputError, match="without an SVC input"):
        LoopSpec("decentralised-16", system="two-area", system_options={"svc_bus": NO_SVC}).build()
    with pytest.raises(SmibInputError, match="there is no SVC"):
        TwoAreaSystem(svc_bus=NO_SVC, B_C=0.3)


@pytest.mark.parametrize("argv", [
    ["simulate", "--system", "two-area", "--svc-bus", "none", "--controller", "decentralised-16"],
    ["linear", "--system", "two-area", "--svc-bus", "none", "--controller", "decentralised-16-ref1"],
    ["cct", "--system", "two-area", "--svc-bus", "none", "--controller", "decentralised-16"],
    ["linear", "--system", "two-area", "--svc-bus", "nine"],
])
def test_cli_svc_law_without_an_svc_is_one_line_exit_2(argv, capsys):
    code, out, err = run_cli(argv, capsys)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err


def test_cct_without_an_svc_defaults_to_the_open_loop_and_equals_the_svc_variants(capsys):
    # with u_r constant the SVC holds B_sh = 0: the open loop's tie-fault CCT is the same on both networks
    code, out, err = run_cli(["cct", "--system", "two-area", "--svc-bus", "none", "--json", "-"], capsys)
    assert code == 0, err
    plain = json.loads(out)
    code, out, err = run_cli(["cct", "--system", "two-area", "--controller", "open-loop", "--json", "-"], capsys)
    assert code == 0, err
    assert list(plain) == ["open-loop"] and plain["open-loop"]["cct"] == json.loads(out)["open-loop"]["cct"] > 0
