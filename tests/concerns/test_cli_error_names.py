"""A command's error names the option the user gave (``--wall-budget``, ``--set H``, ``--csv: output file``), or
the default that was used; never an option the user did not give, never the package's own argument name."""

from __future__ import annotations

import argparse

import pytest

from tests.helpers import run_cli
from smib_analysis.errors import SmibInputError

CASES = [
    (["simulate", "--wall-budget", "0"], "--wall-budget = 0.0"),
    (["simulate", "--rtol", "1e-30"], "--rtol = 1e-30"),
    (["simulate", "--atol", "-1"], "--atol = -1.0"),
    (["simulate", "--dt-out", "0"], "--dt-out = 0.0"),
    (["simulate", "--t-end", "-1"], "--t-end = -1.0"),
    (["simulate", "--set", "H=-1"], "--set H = -1.0"),
    (["simulate", "--gain", "c1=-1"], "--gain c1 = -1.0"),
    (["simulate", "--controller", "nope"], "--controller = 'nope'"),
    (["simulate", "--plot", "x.pdf"], "--plot: figure file = 'x.pdf'"),
    (["simulate", "--scenario", "no-such-file.toml"], "--scenario: scenario file = 'no-such-file.toml'"),
    (["simulate", "--json", "-", "--csv", "-"], "--json, --csv = '-'"),
    (["simulate", "--csv", "/no/such/folder/x.csv"], "--csv: output file = '/no/such/folder/x.csv'"),
    (["cct", "--limits"], "--limits = 'default'"),
    (["cct", "--workers", "1000"], "--workers = 1000"),
    (["cct", "--resume"], "--resume = True"),
    (["cct", "--chunk-size", "0"], "--chunk-size = 0"),
    (["sweep", "--study", "robustness", "--n", "100000000"], "--n = 100000000"),
    (["sweep", "--study", "robustness", "--seed", "-1"], "--seed = -1"),
    (["sweep", "--study", "robustness", "--limits"], "--limits = 'default'"),
    (["sweep", "--study", "region", "--measurement", "oracle"], "--measurement = 'oracle'"),
    (["linear", "--set", "H=0"], "--set H = 0.0"),
    (["powerflow", "--svc-bus", "1"], "--svc-bus = 1"),
    (["report", "--out", "/"], "--out = '/'"),
]


@pytest.mark.parametrize("argv, words", CASES, ids=[" ".join(a) for a, _ in CASES])
def test_the_error_names_the_option_given(argv, words, capsys):
    code, out, err = run_cli(argv + ["--quiet"] if argv[0] in ("cct", "sweep", "report") else argv, capsys)
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert err.startswith(f"smib-analysis: error: {words} is invalid: allowed "), err


def test_new_controller_names_the_default_file_not_an_option_never_given(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "my_law.py").write_text("# mine\n")
    code, _, err = run_cli(["new-controller", "my_law"], capsys)
    assert code == 2 and "--out =" not in err and "the default file my_law.py" in err


def _actions():
    p = argparse.ArgumentParser()
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--measurement", default=None)
    p.add_argument("--set", dest="sets", action="append", default=[])
    return p._actions


def test_an_option_not_given_is_named_only_as_its_own_default():
    from smib_analysis.commands.options import option_error
    args = argparse.Namespace(workers=2, measurement=None, sets=[])
    # the option's default itself was the bad value: say so
    assert str(option_error(SmibInputError("workers", 2, "x"), args, _actions())).startswith("--workers (default) = 2")
    # a value from elsewhere (a config file) under a field that is also an option's name: kept as it is
    e = SmibInputError("measurement", "bogus", "x")
    assert option_error(e, args, _actions()) is e
    # a field that is already an option, or a field no option matches, is kept
    for e in (SmibInputError("--out", "x", "y"), SmibInputError("event[0].t", 3.0, "y")):
        assert option_error(e, args, _actions()) is e


def test_a_set_name_is_named_only_when_the_user_set_it():
    from smib_analysis.commands.options import option_error
    args = argparse.Namespace(workers=2, measurement=None, sets=["D=1"])
    assert str(option_error(SmibInputError("D", -1.0, "x"), args, _actions())).startswith("--set D = ")
    e = SmibInputError("H", -1.0, "x")
    assert option_error(e, args, _actions()) is e
