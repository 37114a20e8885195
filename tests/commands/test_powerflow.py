"""``smib-analysis powerflow``: the JSON is the power flow, the case read through ANDES gives the same one."""

import json

import pytest

from smib_analysis.systems import kundur_data as K
from smib_analysis.systems import powerflow as PF
from tests.helpers import run_cli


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
