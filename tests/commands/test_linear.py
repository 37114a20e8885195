"""``smib-analysis linear``: the readings, the pipeline's analysis, the eigenvalues with their multiplicities,
the two-area system.

Independent facts used: the open loop's SVC pole is -1/T_r (1/s) for constant u_r."""

import json
import re

import numpy as np
import pytest

from smib_analysis.systems import two_area_linear as TL
from smib_analysis.systems.two_area import TwoAreaSystem
from tests.helpers import run_cli


@pytest.mark.parametrize("reading, t_r", [("first", 0.2), ("second", 0.02)])
def test_linear_open_loop_svc_pole_follows_the_reading(reading, t_r, capsys):
    code, out, _ = run_cli(["linear", "--tr-reading", reading, "--json"], capsys)
    ev = np.array(json.loads(out)["open_loop"]["eigenvalues"])
    assert code == 0
    assert np.min(np.abs(ev[:, 0] + 1.0 / t_r) + np.abs(ev[:, 1])) < 1e-9


def test_linear_is_the_pipelines_and_the_measurement_model_does_not_apply(capsys):
    """The three measurement models give the same linearisation at x_e (`linear --measurement` builds each)."""
    from smib_analysis.controllers import available_controllers
    from smib_analysis.parameters import PlantParameters
    from smib_analysis.pipeline import linear_analysis
    code, out, _ = run_cli(["linear", "--tr-reading", "first", "--set", "H=4", "--json"], capsys)
    got = json.loads(out)
    plant = PlantParameters.paper("first").replace(H=4.0)
    ref = {m: linear_analysis(plant, available_controllers(), measurement=m)[0]
           for m in ("measured", "nominal", "oracle")}
    for name, r in ref["measured"].items():
        ev = r.as_dict()["eigenvalues"]
        assert np.allclose(got[name]["eigenvalues"], ev, rtol=1e-12, atol=1e-12)
        for m in ("nominal", "oracle"):
            assert np.allclose(ref[m][name].as_dict()["eigenvalues"], ev, rtol=1e-9, atol=1e-9), (name, m)
    assert run_cli(["linear", "--measurement", "nominal"], capsys)[0] == 0


def test_linear_two_area_shows_the_inter_area_mode(capsys):
    code, out, err = run_cli(["linear", "--system", "two-area"], capsys)
    assert code == 0, err
    _, modes = TL.two_area_modes(TwoAreaSystem())
    ia = next(m for m in modes if m.name == "inter-area")
    line = next(ln for ln in out.splitlines() if ln.strip().startswith("inter-area"))
    assert f"{ia.frequency_hz:6.3f}".strip() in line and f"{ia.zeta:7.4f}".strip() in line
    code, out, err = run_cli(["linear", "--system", "two-area", "--svc-bus", "7", "--json"], capsys)
    assert code == 0 and json.loads(out)["open_loop"]["states"][-1] == "B_L"


def test_linear_lists_every_eigenvalue_with_its_multiplicity(capsys):
    _, text, _ = run_cli(["linear", "--controller", "backstepping_like"], capsys)
    _, js, _ = run_cli(["linear", "--controller", "backstepping_like", "--json"], capsys)
    for name, d in json.loads(js).items():
        lam = np.array([complex(re_, im) for re_, im in d["eigenvalues"]])
        block = text.split(f"[{name}]", 1)[1].split("\n\n", 1)[0]
        rows = re.findall(r"^\s+\S.*?\s(-?\d+\.\d{4})(?: \+/- (\d+\.\d{4})j)?\s+(\d+)\s+-?\d", block, re.M)
        total = 0
        for re_s, im_s, mult in rows:
            z = complex(float(re_s), float(im_s or 0.0))
            n = int(np.sum(np.abs(lam - z) < 1e-3))                 # the JSON's count of this eigenvalue
            assert n == int(mult), (name, z, mult)
            total += int(mult) * (2 if im_s else 1)
        assert total == lam.size == 4, (name, rows)
    # law (16) at c1 = c2 = c3 = 10: the double eigenvalue -10 is listed once, with multiplicity 2
    assert re.search(r"-10\.0000\s+2\s", text)


@pytest.mark.slow
def test_cli_linear_two_area_controllers(capsys):
    code, out, err = run_cli(["linear", "--system", "two-area", "--controller", "open-loop",
                              "--controller", "avr-pss"], capsys)
    assert code == 0 and "two-area, avr-pss: x_e asymptotically stable" in out and "inter-area mode" in out


@pytest.mark.slow
def test_cli_linear_two_area_unknown_controller_is_one_line_exit_2(capsys):
    code, out, err = run_cli(["linear", "--system", "two-area", "--controller", "lqr"], capsys)
    assert code == 2 and "decentralised-16" in err and len(err.strip().splitlines()) == 1
