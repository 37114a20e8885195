"""No user string is ever evaluated: static scan of the package and injection through every string input.

The static scan parses every module of ``smib_analysis`` (``ast``) and refuses calls of
``eval``, ``exec``, the builtin ``compile``, ``sympify``, ``parse_expr``, ``parse_latex``,
``S`` / ``sympy.S`` on a non-constant or string argument, ``__import__`` of a non-constant,
and ``lambdify`` anywhere but :mod:`smib_analysis.codegen`.

The behavioural tests put Python code (with a side effect: creating a marker file) and a
SymPy-looking expression in every string field of a scenario TOML file, of the report
configuration (when present) and in every string CLI argument, and check that each is
refused with :class:`SmibInputError` / exit code 2, or (free-text labels: scenario name,
description, report title) kept verbatim as data, and that the marker file never appears.
"""

import ast
import os
import pathlib
import uuid

import pytest

import smib_analysis
from smib_analysis import cli
from smib_analysis.errors import SmibInputError
from smib_analysis.scenarios import load_scenario
from tests.helpers import run_cli

PKG = pathlib.Path(smib_analysis.__file__).parent
FORBIDDEN = {"eval", "exec", "sympify", "parse_expr", "parse_latex"}
LAMBDIFY_ALLOWED = {"codegen.py"}


def _call_name(node: ast.Call) -> str | None:
    f = node.func
    if isinstance(f, ast.Name):
        return f.id
    if isinstance(f, ast.Attribute):
        return f.attr
    return None


def _violations(path: pathlib.Path, root: pathlib.Path = PKG):
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            for a in node.names:
                if a.name.split(".")[-1] in FORBIDDEN:
                    out.append((node.lineno, f"import {a.name}"))
        if not isinstance(node, ast.Call):
            continue
        name = _call_name(node)
        rel = path.relative_to(root).as_posix()
        if name in FORBIDDEN:
            out.append((node.lineno, name))
        elif name == "compile" and isinstance(node.func, ast.Name):  # builtin compile (re.compile is fine)
            out.append((node.lineno, "compile"))
        elif name == "lambdify" and path.name not in LAMBDIFY_ALLOWED:
            out.append((node.lineno, "lambdify outside codegen.py"))
        elif name == "__import__" and not (node.args and isinstance(node.args[0], ast.Constant)):
            out.append((node.lineno, "__import__ of a computed name"))
        elif name == "S" and node.args and not (isinstance(node.args[0], ast.Constant)
                                                and isinstance(node.args[0].value, (int, float))):
            out.append((node.lineno, f"S(...) on a non-number in {rel}"))
    return out


def test_static_scan_finds_no_eval_sympify_or_stray_lambdify():
    files = sorted(PKG.rglob("*.py"))
    assert len(files) > 10
    bad = {f.relative_to(PKG).as_posix(): v for f in files if (v := _violations(f))}
    assert bad == {}


def test_static_scan_can_fail(tmp_path):
    """The scanner flags each forbidden form (so the test above can fail)."""
    src = ("import sympy as sp\nx = eval('1')\nexec('y=1')\nsp.sympify(s)\ncompile(s, 'f', 'exec')\n"
           "sp.lambdify([], 1)\nsp.S(user)\n__import__(name)\nsp.S(2)\nre.compile('a')\n")
    f = tmp_path / "mod.py"
    f.write_text(src)
    found = [v for _, v in _violations(f, tmp_path)]
    assert len(found) == 7, found


# ------------------------------------------------------------------ injection
@pytest.fixture
def marker():
    path = pathlib.Path(f"/tmp/pwned_{uuid.uuid4().hex}")
    yield path
    assert not path.exists(), "a user string was executed"


def payloads(marker):
    return [f"__import__('os').system('touch {marker}')",
            f"exec(\"open('{marker}', 'w').close()\")",
            "Symbol('x')**2 + sin(delta)",
            "1e3*c1"]


def _toml_str(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _scenario_text(field: str, value: str) -> str:
    head = {"name": '"x"', "description": '"d"', "t_end": "3.0"}
    ev = {"t": "0.5", "kind": '"fault"', "location": "0.5", "reactance": "0.0"}
    if field.startswith("scenario."):
        head[field.split(".")[1]] = _toml_str(value)
    else:
        ev[field.split(".")[1]] = _toml_str(value)
    return ("[scenario]\n" + "".join(f"{k} = {v}\n" for k, v in head.items())
            + "[[event]]\n" + "".join(f"{k} = {v}\n" for k, v in ev.items()))


REFUSED_TOML_FIELDS = ["scenario.t_end", "event.t", "event.kind", "event.location", "event.reactance"]
LABEL_TOML_FIELDS = ["scenario.name", "scenario.description"]


@pytest.mark.parametrize("field", REFUSED_TOML_FIELDS)
def test_code_in_a_scenario_value_is_refused(tmp_path, marker, field):
    for i, code in enumerate(payloads(marker)):
        p = tmp_path / f"s{i}.toml"
        p.write_text(_scenario_text(field, code))
        with pytest.raises(SmibInputError) as info:
            load_scenario(p)
        assert field.split(".")[1] in info.value.field
        assert info.value.value == code  # reported verbatim, not evaluated


@pytest.mark.parametrize("field", LABEL_TOML_FIELDS)
def test_code_in_a_scenario_label_is_kept_verbatim(tmp_path, marker, field):
    for i, code in enumerate(payloads(marker)):
        p = tmp_path / f"s{i}.toml"
        p.write_text(_scenario_text(field, code))
        sc = load_scenario(p)
        assert getattr(sc, field.split(".")[1]) == code


def test_code_as_a_scenario_key_is_refused(tmp_path, marker):
    for i, code in enumerate(payloads(marker)):
        p = tmp_path / f"k{i}.toml"
        p.write_text(f"[scenario]\n{_toml_str(code)} = 1.0\n[[event]]\nt = 0.5\nkind = \"fault\"\n")
        with pytest.raises(SmibInputError, match="key"):
            load_scenario(p)


CLI_STRING_ARGS = [
    ["simulate", "--case"],
    ["simulate", "--controller"],
    ["simulate", "--measurement"],
    ["simulate", "--scenario"],
    ["simulate", "--t-end"],
    ["linear", "--tr-reading"],
    ["cct", "--controller"],
    ["sweep", "--study"],
    ["sweep", "--controller"],
    ["report", "--config"],
]


@pytest.mark.parametrize("argv", CLI_STRING_ARGS, ids=[" ".join(a) for a in CLI_STRING_ARGS])
def test_code_in_a_cli_argument_is_refused(argv, marker, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for code in payloads(marker):
        rc, out, err = run_cli(argv + [code], capsys)
        assert rc == 2, (argv, code, err)
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_code_as_csv_path_is_a_path_not_code(marker, capsys, tmp_path, monkeypatch):
    """``--csv`` takes a file name: code there is a (refused: missing folder) path, never run."""
    monkeypatch.chdir(tmp_path)
    code = payloads(marker)[0]
    rc, out, err = run_cli(["simulate", "--case", "2", "--t-end", "3", "--controller", "open_loop",
                             "--csv", code], capsys)
    assert rc == 2 and "output file" in err and len(err.strip().splitlines()) == 1
    assert os.listdir(tmp_path) == []
    literal = "__import__('os').getcwd()"  # no folder part: a legal, if odd, file name, written as such
    rc, out, err = run_cli(["simulate", "--case", "2", "--t-end", "3", "--controller", "open_loop",
                             "--csv", literal], capsys)
    assert rc == 0 and os.listdir(tmp_path) == [literal]
    assert (tmp_path / literal).read_text().startswith("t,segment,delta")


def test_every_cli_choice_option_refuses_code(marker, capsys):
    """Every option of every registered command that has fixed argparse choices refuses code."""
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, p in sub.choices.items():
        for act in p._actions:
            if act.choices and act.option_strings:
                rc, out, err = run_cli([name, act.option_strings[0], payloads(marker)[0]], capsys)
                assert rc == 2 and len(err.strip().splitlines()) == 1, (name, act.option_strings)


REPORT_STRING_FIELDS = ["tr_reading", "cases", "controllers", "paper_controllers", "measurement",
                        "compare_measurements", "limits"]


@pytest.mark.parametrize("field", REPORT_STRING_FIELDS)
def test_code_in_the_report_config_is_refused(tmp_path, marker, field):
    config = pytest.importorskip("smib_analysis.config")
    for i, code in enumerate(payloads(marker)):
        for value in (_toml_str(code), "[" + _toml_str(code) + "]"):
            p = tmp_path / f"c{i}.toml"
            p.write_text(f"{field} = {value}\n")
            with pytest.raises(SmibInputError) as info:
                config.load_config(p)
            assert field in info.value.field


def test_code_in_the_report_title_is_kept_verbatim(tmp_path, marker):
    config = pytest.importorskip("smib_analysis.config")
    code = payloads(marker)[0]
    p = tmp_path / "c.toml"
    p.write_text(f"title = {_toml_str(code)}\n")
    assert config.load_config(p).title == code
