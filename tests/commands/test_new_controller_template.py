"""The new-controller template says what it does: ``python FILE`` makes exactly the runs its docstring lists, and
they complete; the Case 1 finding it describes is what the default reading gives."""

from __future__ import annotations

import ast
import re
import runpy


def _written(tmp_path, name="tpl_runs"):
    from smib_analysis.commands.new_controller import class_name, render
    path = tmp_path / f"{name}.py"
    path.write_text(render(name, str(path)))
    return path, class_name(name)


def _listed_runs(doc):
    """(case, T_r in s) of the docstring's list of runs."""
    block = doc.split("it makes these runs", 1)[1].split("\n\n", 2)[1]
    return [(c, float(t)) for c, t in re.findall(r"^ +Case (\d) at T_r = ([0-9.]+) s", block, re.M)]


def test_the_docstring_lists_the_runs_the_file_makes(tmp_path, monkeypatch, capsys):
    import smib_analysis
    from smib_analysis.commands.new_controller import RUNS
    from smib_analysis.parameters import TR_READINGS
    path, _ = _written(tmp_path)
    doc = ast.get_docstring(ast.parse(path.read_text()))
    listed = _listed_runs(doc)
    assert listed == [(c, TR_READINGS[r]) for c, r in RUNS]
    made = []
    real = smib_analysis.simulate

    def recording(scenario, loop, *args, **kwargs):
        res = real(scenario, loop, *args, **kwargs)
        made.append((scenario.name, loop.plant_params.T_r, str(res.status)))
        return res
    monkeypatch.setattr(smib_analysis, "simulate", recording)
    runpy.run_path(str(path), run_name="__main__")
    assert [(c, t) for c, t, _ in made] == listed  # these runs, in this order, and no other
    assert all(s == "ok" for _, _, s in made), made  # "each of which completes"
    out = capsys.readouterr().out
    assert out.count("(reached t_end)") == len(listed)


def test_the_finding_the_docstring_describes_is_what_the_default_reading_gives(tmp_path, capsys):
    """Case 1 at the default T_r = 0.02 s, measured: the template's law stops in network resonance; the two
    command lines the docstring shows first complete."""
    from tests.helpers import run_cli
    path, cls = _written(tmp_path, "tpl_finding")
    doc = ast.get_docstring(ast.parse(path.read_text()))
    assert "In Case 1 at the default T_r = 0.02 s" in doc and "network\nresonance" in doc
    spec = f"{path}:{cls}"
    code, out, err = run_cli(["simulate", "--case", "1", "--controller", spec, "--no-explain"], capsys)
    assert code == 0, err
    assert "status: resonance" in out
    for line in re.findall(r"^    (smib-analysis simulate .*)$", doc, re.M):
        argv = line.split()[1:]
        argv = [spec if a.endswith(f":{cls}") else a for a in argv]
        code, out, err = run_cli(argv + ["--no-explain"], capsys)
        assert code == 0 and "status: ok" in out, (line, out, err)


def test_the_commands_own_docstring_says_what_python_file_does():
    from smib_analysis.commands import new_controller as N
    assert "simulates Case 1" not in N.__doc__ and "RUNS" in N.__doc__
