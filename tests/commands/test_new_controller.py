"""``smib-analysis new-controller NAME``: a controller name, a class name or a file name, the other two derived;
the template it writes loads, holds x_e, runs Case 2 and runs as a script; nothing is overwritten."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import uuid

import pytest

from smib_analysis.commands.new_controller import class_name, parse_name, snake_name
from smib_analysis.commands.new_controller import class_name, render, write_new_file
from smib_analysis.controllers import load_controller
from tests.helpers import run_cli


@pytest.mark.parametrize("text, expected", [
    ("my_law", ("my_law", "MyLaw", None)),
    ("MyLaw", ("my_law", "MyLaw", None)),
    ("PIDLaw2", ("pid_law2", "PIDLaw2", None)),
    ("my_law.py", ("my_law", "MyLaw", "my_law.py")),
    ("ctrl/MyLaw.py", ("my_law", "MyLaw", "ctrl/MyLaw.py")),
])
def test_parse_name_derives_the_other_two(text, expected):
    assert parse_name(text) == expected


def test_snake_and_class_names_round_trip():
    for name in ("my_law", "law", "pole_placement_v"):  # (a digit after _ does not survive: p_2 -> P2 -> p2)
        assert snake_name(class_name(name)) == name


@pytest.mark.parametrize("arg, file, cls", [("MyLaw", "my_law.py", "MyLaw"), ("their_law.py", "their_law.py",
                                                                            "TheirLaw")])
def test_class_or_file_name_writes_a_template_that_loads(tmp_path, capsys, monkeypatch, arg, file, cls):
    from smib_analysis.controllers.plugins import controller_class, load_controller

    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(["new-controller", arg], capsys)
    assert code == 0, err
    assert (tmp_path / file).is_file() and f"{file}:{cls}" in out
    loaded = load_controller(f"{tmp_path / file}:{cls}")
    assert loaded.__name__ == cls and loaded.name == snake_name(cls)
    assert controller_class(loaded.name) is loaded


def test_an_existing_default_file_is_named_as_the_default_not_as_an_option(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "my_law.py").write_text("precious\n")
    code, out, err = run_cli(["new-controller", "MyLaw"], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "default file my_law.py" in err and "--out =" not in err
    assert (tmp_path / "my_law.py").read_text() == "precious\n"
    code, out, err = run_cli(["new-controller", "my_law", "--out", "my_law.py"], capsys)
    assert code == 2 and "--out = 'my_law.py'" in err  # the option the user gave is named as given


def test_a_file_name_and_out_together_are_refused(tmp_path, capsys):
    code, out, err = run_cli(["new-controller", str(tmp_path / "a.py"), "--out", str(tmp_path / "b.py")], capsys)
    assert code == 2 and "--out" in err and not list(tmp_path.iterdir())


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


def test_two_area_template_loads_and_is_the_examples_law(tmp_path, capsys, monkeypatch):
    # the template and examples/controllers/two_area_avr.py are two declarations of the same law, written apart:
    # the same closed loop (its Jacobian at x_e)
    import numpy as np

    from smib_analysis.systems.two_area import TwoAreaSystem
    from smib_analysis.systems.two_area_user import UserNetworkLaw
    monkeypatch.chdir(tmp_path)
    name = f"net_{uuid.uuid4().hex[:6]}"
    code, out, err = run_cli(["new-controller", name, "--system", "two-area"], capsys)
    assert code == 0 and "--system two-area" in out, err
    text = (tmp_path / f"{name}.py").read_text()
    assert 'system = "two-area"' in text
    mine = load_controller(f"{tmp_path / name}.py:{class_name(name)}")
    example = load_controller(os.path.join(os.path.dirname(__file__), "..", "..", "examples", "controllers",
                                           "two_area_avr.py") + ":TwoAreaAvr")
    system = TwoAreaSystem()
    a, b = UserNetworkLaw(system, mine).jacobian(), UserNetworkLaw(system, example).jacobian()
    assert np.max(np.abs(a - b)) < 1e-12 * np.max(np.abs(b))
    code, out, err = run_cli(["new-controller", "x_law", "--system", "three-area"], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1
