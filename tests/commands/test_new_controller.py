"""new-controller NAME: a controller name, a class name or a file name, the other two derived."""

import pytest

from tests.helpers import run_cli
from smib_analysis.commands.new_controller import class_name, parse_name, snake_name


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
