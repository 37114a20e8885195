"""``smib-analysis simulate``: --plot, '-' as standard output, --json FILE, integrator options, limits, the
two-area system; no Python None/nan in its words.

Expected statuses come from the issue's independent re-derivation (law (16) completes Case 1
at T_r = 0.2 s with delta_max about 0.876 rad, and stops at T_r = 0.02 s under ``measured``)."""

import io
import json
import re
import xml.etree.ElementTree as ET

import pytest

from smib_analysis.engines.result import COLUMNS
from smib_analysis.systems import two_area_tds as TD
from tests.helpers import run_cli


def test_simulate_tr_reading_first_case_1_json(capsys):
    """Issue 13's done criterion: `simulate --tr-reading first --case 1 --json` works."""
    code, out, err = run_cli(["simulate", "--tr-reading", "first", "--case", "1", "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["tr_reading"] == "first" and d["params"]["T_r"] == 0.2
    assert d["status"] == "ok" and d["finding"] is None
    assert d["metrics"]["delta_max"] == pytest.approx(0.876, abs=1e-3)


@pytest.mark.parametrize("suffix", ["png", "svg"])
def test_plot_writes_the_figure(suffix, capsys, tmp_path):
    target = tmp_path / f"run.{suffix}"
    code, out, _ = run_cli(["simulate", "--case", "2", "--t-end", "3", "--controller", "lqr",
                            "--plot", str(target)], capsys)
    assert code == 0 and f"figure written to {target}" in out
    data = target.read_bytes()
    if suffix == "png":
        assert data.startswith(b"\x89PNG\r\n\x1a\n")
    else:
        root = ET.fromstring(data)
        assert root.tag.endswith("svg")
        text = data.decode()
        assert "LQR" in text and "power angle δ (rad)" in text and ">lqr<" not in text
    assert list(tmp_path.iterdir()) == [target]  # no temporary file left


def test_csv_and_json_to_stdout_never_create_a_dash_file(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, _ = run_cli(["simulate", "--case", "2", "--t-end", "3", "--csv", "-"], capsys)
    lines = out.splitlines()
    t = sorted({round(float(r.split(",")[0]), 9) for r in lines[1:]})  # an event time is sampled on both sides
    assert code == 0 and lines[0] == ",".join(COLUMNS) and t == pytest.approx([0.01 * k for k in range(301)])
    code, out, _ = run_cli(["simulate", "--case", "2", "--t-end", "3", "--json", "-"], capsys)
    assert code == 0 and json.loads(out)["status"] == "ok"
    assert list(tmp_path.iterdir()) == []


def test_json_file_and_summary(capsys, tmp_path):
    target = tmp_path / "m.json"
    code, out, _ = run_cli(["simulate", "--case", "2", "--t-end", "3", "--json", str(target)], capsys)
    assert code == 0 and out.startswith("case 2 |") and f"metrics (JSON) written to {target}" in out
    assert json.loads(target.read_text())["case"] == "2"


def test_integrator_options_reach_the_run(capsys):
    code, out, _ = run_cli(["simulate", "--case", "2", "--t-end", "3", "--method", "RK45", "--rtol", "1e-6",
                            "--atol", "1e-8", "--dt-out", "0.1", "--csv", "-"], capsys)
    t = sorted({round(float(r.split(",")[0]), 9) for r in out.splitlines()[1:]})
    assert code == 0 and t == pytest.approx([0.1 * k for k in range(31)])
    code, out, _ = run_cli(["simulate", "--case", "2", "--t-end", "3", "--method", "RK45", "--rtol", "1e-6",
                            "--atol", "1e-8", "--dt-out", "0.1", "--json"], capsys)
    assert json.loads(out)["integrator"] == {"method": "RK45", "rtol": 1e-6, "atol": 1e-8, "dt_out": 0.1}


def test_progress_stays_on_stderr_under_json(capsys):
    code, out, err = run_cli(["sweep", "--study", "region", "--n", "2", "--controller", "open_loop", "--json"],
                             capsys)
    assert code == 0 and json.loads(out)["area_fraction"]["open_loop"] >= 0.0
    assert re.search(r"region[^:]*: 4/4 \(100 %\)", err) and "\r" not in err
    code, out, err = run_cli(["sweep", "--study", "region", "--n", "2", "--controller", "open_loop", "--json",
                              "--quiet"], capsys)
    assert code == 0 and err == ""


def test_plot_of_a_result_is_the_report_style():
    from smib_analysis.simulate import simulate
    fig = simulate("1", "backstepping_like").plot()
    axes = [a for a in fig.axes if a.get_visible()]
    assert len(axes) == 6
    assert [a.get_ylabel() for a in axes] == ["power angle δ (rad)", "speed deviation ω − ω_s (rad/s)",
                                              "transient EMF E (pu)", "SVC susceptance B_L (pu)",
                                              "active power P_E (pu)", "terminal (SVC-bus) voltage V_t (pu)"]
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend == ["Backstepping-like (16) (stopped at 1.3 s: resonance)"]
    assert axes[0].lines[0].get_linestyle() == "-"  # the paper's solid line for law (16)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    assert buf.getvalue().startswith(b"\x89PNG")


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


def test_simulate_limits_option(capsys):
    code, out, _ = run_cli(["simulate", "--limits", "--json", "--no-explain"], capsys)
    d = json.loads(out)
    assert code == 0 and d["limits"] is not None and d["status"] == "ok"  # the limits complete Case 1
    code, out, _ = run_cli(["simulate", "--limits", "off", "--json", "--no-explain"], capsys)
    assert json.loads(out)["limits"] is None

_PY = re.compile(r"\b(None|nan|inf)\b")


def test_simulate_says_not_determined_with_the_stop_time(capsys):
    code, out, _ = run_cli(["simulate", "--case", "1"], capsys)   # law (16), measured, T_r = 0.02 s: resonance
    assert code == 0 and not _PY.search(out)
    assert "synchronism kept: not determined: the run stopped at 1.305 s (resonance)" in out
    assert "settling (2 %) not determined: the run stopped at 1.305 s" in out
    code, out, _ = run_cli(["simulate", "--case", "2"], capsys)
    assert "synchronism kept: yes" in out and not _PY.search(out)
