"""A user's controller on the command line: new-controller, --controller SPEC on every command, the config.

The template is checked by what it must do (load, hold x_e, run Case 2 to its end, run as a script);
the commands by their exit code, their one-line errors and the controller's label in their output.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import uuid

import pytest

from smib_analysis.commands.new_controller import class_name, render, write_new_file
from smib_analysis.config import ReportConfig, config_from_dict, load_config, to_toml
from smib_analysis.controllers import load_controller
from smib_analysis.errors import SmibInputError

from tests.user_helpers import EXAMPLES
from tests.helpers import run_cli

PSS = f"{EXAMPLES}/pss_avr.py:PssAvr"
POLES = f"{EXAMPLES}/pole_placement.py:PolePlacement"


# ------------------------------------------------------------------ new-controller
def test_new_controller_writes_a_template_that_loads_and_runs(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    name = f"law_{uuid.uuid4().hex[:6]}"
    code, out, err = run_cli(["new-controller", name], capsys)
    assert code == 0, err
    path = tmp_path / f"{name}.py"
    assert path.is_file() and f"wrote {name}.py" in out
    spec = f"{path}:{class_name(name)}"
    code, out, err = run_cli(["simulate", "--case", "2", "--controller", spec, "--no-explain"], capsys)
    assert code == 0, err
    assert "law (16), c1 = 5, c2 = c3 = 8" in out and "status: ok" in out
    code, out, err = run_cli(["simulate", "--case", "2", "--t-end", "3", "--controller", spec, "--gain", "c1=4",
                              "--json", "-", "--no-explain"], capsys)
    assert code == 0 and json.loads(out)["gains"] == {"c1": 4.0, "c2": 8.0, "c3": 8.0}
    code, out, err = run_cli(["simulate", "--controller", spec, "--gain", "k9=4"], capsys)
    assert code == 2 and "a gain of" in err and len(err.strip().splitlines()) == 1


def test_the_template_runs_as_a_script(tmp_path):
    name = f"script_{uuid.uuid4().hex[:6]}"
    path = tmp_path / f"{name}.py"
    write_new_file(path, render(name, str(path)))
    out = subprocess.run([sys.executable, str(path)], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "Case 2 (T_r reading second): ok" in out.stdout and "Case 1 (T_r reading first): ok" in out.stdout
    assert f"{class_name(name)}(gains=" in out.stdout


@pytest.mark.parametrize("case", ["exists", "folder", "not py", "missing folder", "symlink"])
def test_new_controller_never_overwrites_or_writes_elsewhere(tmp_path, capsys, case):
    target = tmp_path / "law.py"
    if case == "exists":
        target.write_text("precious\n")
    elif case == "folder":
        target.mkdir()
    elif case == "not py":
        target = tmp_path / "law.txt"
    elif case == "missing folder":
        target = tmp_path / "nope" / "law.py"
    elif case == "symlink":
        os.symlink(tmp_path / "elsewhere.py", target)
    before = sorted(p.name for p in tmp_path.iterdir())
    code, out, err = run_cli(["new-controller", "law", "--out", str(target)], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    if case == "exists":
        assert target.read_text() == "precious\n"


@pytest.mark.parametrize("name", ["Bad-Name", "lqr", "open_loop", "1law"])
def test_new_controller_refuses_a_bad_name(tmp_path, capsys, name):
    code, out, err = run_cli(["new-controller", name, "--out", str(tmp_path / "x.py")], capsys)
    assert code == 2 and "NAME" in err and not (tmp_path / "x.py").exists()


def test_new_controller_without_a_name(capsys):
    code, out, err = run_cli(["new-controller"], capsys)
    assert code == 2 and "NAME" in err


# ------------------------------------------------------------------ --controller SPEC on the commands
def test_simulate_linear_and_sweep_take_a_spec(capsys):
    code, out, err = run_cli(["simulate", "--case", "2", "--controller", PSS, "--no-explain"], capsys)
    assert code == 0 and "Nonlinear PSS + AVR (example)" in out
    code, out, err = run_cli(["linear", "--controller", POLES, "--controller", "lqr", "--json"], capsys)
    assert code == 0
    data = json.loads(out)
    assert set(data) == {"open_loop", "pole_placement", "lqr"}
    assert sorted(round(z[0], 6) for z in data["pole_placement"]["eigenvalues"]) == [-20.0, -5.0, -3.0, -2.0]
    code, out, err = run_cli(["sweep", "--study", "region", "--n", "2", "--controller", PSS, "--executor", "serial",
                              "--json"], capsys)
    assert code == 0 and set(json.loads(out)["area_fraction"]) == {"pss_avr"}


@pytest.mark.slow
def test_cct_and_verify_take_a_spec(capsys):
    code, out, err = run_cli(["cct", "--controller", POLES, "--executor", "serial", "--json", "--quiet"], capsys)
    assert code == 0 and "pole_placement" in json.loads(out)
    code, out, err = run_cli(["verify", "--controller", POLES, "--json", "-", "--quiet"], capsys)
    assert code == 0
    mine = [r for r in json.loads(out)["lyapunov"] if r["controller"] == "pole_placement"]
    assert [r["verdict"] for r in mine] == ["consistent"] * 3


@pytest.mark.parametrize("argv", [["simulate", "--controller"], ["linear", "--controller"], ["verify", "--controller"],
                                  ["list", "--controller"], ["report", "--controller"], ["cct", "--controller"],
                                  ["sweep", "--controller"]])
@pytest.mark.parametrize("bad", ["no/such/file.py:Law", "examples/controllers/pss_avr.py:NoSuchClass", "x:y:z",
                                 "__import__('os').getcwd()"])
def test_a_bad_spec_is_one_line_exit_2(argv, bad, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(pathlib.Path(EXAMPLES).parents[1])
    extra = ["--out", str(tmp_path / "r")] if argv[0] == "report" else []
    code, out, err = run_cli(argv + [bad] + extra, capsys)
    assert code == 2, (argv, bad, err)
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "r").exists()


def test_report_takes_only_user_controllers(capsys, tmp_path):
    code, out, err = run_cli(["report", "--controller", "lqr", "--out", str(tmp_path / "r")], capsys)
    assert code == 2 and "report config" in err


# ------------------------------------------------------------------ the report config
def test_user_controllers_never_come_from_a_file(tmp_path):
    load_controller(PSS)
    with pytest.raises(SmibInputError, match="command line"):
        config_from_dict({"user_controllers": ["pss_avr"]})
    (tmp_path / "c.toml").write_text(f'controllers = ["{PSS}"]\n')
    with pytest.raises(SmibInputError, match="controllers"):
        load_config(tmp_path / "c.toml")
    (tmp_path / "d.toml").write_text('controllers = ["pss_avr"]\n')  # not even the name of a loaded one
    with pytest.raises(SmibInputError, match="controllers"):
        load_config(tmp_path / "d.toml")


def test_user_controllers_join_every_list_and_config_toml_keeps_registry_names(tmp_path):
    load_controller(PSS)
    with pytest.raises(SmibInputError, match="loaded in this process"):
        ReportConfig(user_controllers=("never_loaded_law",))
    cfg = ReportConfig(user_controllers=("pss_avr",), paper_controllers=("backstepping_like",)).resolved()
    assert cfg.controllers[-1] == "pss_avr" and cfg.paper_controllers == ("backstepping_like", "pss_avr")
    assert cfg.studies_controllers == ("open_loop", "backstepping_like", "pss_avr")
    assert cfg.resolved() == cfg  # idempotent
    text = to_toml(cfg)
    assert f"#   --controller {os.path.realpath(PSS.split(':')[0])}:PssAvr" in text
    body = "\n".join(line for line in text.splitlines() if not line.startswith("#"))
    assert "pss_avr" not in body
    (tmp_path / "config.toml").write_text(text)
    again = load_config(tmp_path / "config.toml")
    assert again.user_controllers == () and "pss_avr" not in again.resolved().controllers


def test_report_judges_its_folder_before_importing_the_controller(tmp_path, capsys):
    """A refused --out is one error line, and the user's file is not even imported (it would leave a mark)."""
    mark = tmp_path / "imported"
    ctrl = tmp_path / "marking.py"
    ctrl.write_text(f"open({str(mark)!r}, 'w').close()\n")
    out = tmp_path / "busy"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n")
    code, _, err = run_cli(["report", "--controller", f"{ctrl}:Law", "--out", str(out)], capsys)
    assert code == 2 and "out" in err and len(err.strip().splitlines()) == 1
    assert not mark.exists() and sorted(p.name for p in out.iterdir()) == ["notes.txt"]


def test_list_takes_registry_names_and_specs(capsys):
    code, out, err = run_cli(["list", "--controller", "lqr", "--controller", POLES, "--json"], capsys)
    assert code == 0
    assert [c["name"] for c in json.loads(out)["user_controllers"]][:1] == ["pole_placement"]
