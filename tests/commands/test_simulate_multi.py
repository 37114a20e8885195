"""``simulate --controller A --controller B ...``: every controller on the same case, one figure, one table."""

from __future__ import annotations

import csv
import io
import json

import pytest

from tests.helpers import run_cli
from tests.user_helpers import EXAMPLES

PP = f"{EXAMPLES}/pole_placement.py:PolePlacement"
_BASE = ["simulate", "--case", "2", "--t-end", "3", "--no-explain"]


def _csv_rows(text):
    return list(csv.reader(io.StringIO(text)))


def test_each_controllers_rows_equal_its_own_run(tmp_path, capsys):
    """The stacked CSV and the JSON list hold, per controller, exactly what a run of that controller alone writes."""
    both = [tmp_path / "both.csv", tmp_path / "both.json"]
    code, _, err = run_cli(_BASE + ["--controller", "lqr", "--controller", PP, "--controller", "backstepping_like",
                                    "--csv", str(both[0]), "--json", str(both[1])], capsys)
    assert code == 0, err
    rows = _csv_rows(both[0].read_text())
    data = json.loads(both[1].read_text())
    assert isinstance(data, list) and [d["controller"] for d in data] == ["lqr", "pole_placement",
                                                                          "backstepping_like"]
    for i, (spec, name) in enumerate((("lqr", "lqr"), (PP, "pole_placement"),
                                      ("backstepping_like", "backstepping_like"))):
        one = [tmp_path / f"{name}.csv", tmp_path / f"{name}.json"]
        assert run_cli(_BASE + ["--controller", spec, "--csv", str(one[0]), "--json", str(one[1])], capsys)[0] == 0
        single = _csv_rows(one[0].read_text())
        assert rows[0] == ["controller", *single[0]]  # the same columns, the controller first
        assert [r[1:] for r in rows[1:] if r[0] == name] == single[1:]
        assert data[i] == json.loads(one[1].read_text())


def test_one_controller_keeps_the_single_run_outputs(tmp_path, capsys):
    """One --controller writes an object (not a list) and a CSV without a controller column, as the default run."""
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert run_cli(_BASE + ["--json", str(a), "--csv", str(tmp_path / "a.csv")], capsys)[0] == 0
    assert run_cli(_BASE + ["--controller", "backstepping_like", "--json", str(b)], capsys)[0] == 0
    assert a.read_bytes() == b.read_bytes()
    assert isinstance(json.loads(a.read_text()), dict)
    assert (tmp_path / "a.csv").read_text().startswith("t,segment,")


def test_the_plot_overlays_every_controller_with_a_legend_entry_each(tmp_path, capsys, monkeypatch):
    from smib_analysis import plotting
    figures = []
    real = plotting.save_figure
    monkeypatch.setattr(plotting, "save_figure", lambda fig, path, **kw: (figures.append(fig), real(fig, path,
                                                                                                 **kw))[1])
    out = tmp_path / "both.svg"
    code, text, err = run_cli(_BASE + ["--controller", "lqr", "--controller", "backstepping_like", "--plot", str(out)],
                              capsys)
    assert code == 0, err
    assert out.stat().st_size > 0 and "figure written to" in text
    assert len(figures) == 1
    (legend,) = figures[0].legends
    labels = [t.get_text() for t in legend.get_texts()]
    assert labels == ["LQR", "Backstepping-like (16)"]
    assert all(len(ax.get_lines()) >= 2 for ax in figures[0].axes if ax.get_visible())
    assert text.count("case 2 |") == 2  # one summary block per controller


def test_too_many_controllers_is_one_line_exit_2(capsys):
    from smib_analysis.bounds import MAX_SIMULATE_CONTROLLERS
    names = ["open_loop", "backstepping_like", "backstepping", "backstepping_consistent", "immersion_invariance",
             "linearised_backstepping_like", "lqr", "conventional", PP]
    assert len(names) == MAX_SIMULATE_CONTROLLERS + 1
    argv = _BASE + [a for n in names for a in ("--controller", n)]
    code, out, err = run_cli(argv, capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "--controller" in err and f"at most {MAX_SIMULATE_CONTROLLERS}" in err


@pytest.mark.parametrize("extra, words", [
    (["--controller", "lqr", "--controller", "lqr"], "each controller once"),
    (["--controller", "lqr", "--controller", "backstepping_like", "--gain", "c1=5"], "--gain"),
])
def test_a_repeated_controller_or_a_shared_gain_is_refused(capsys, extra, words):
    code, out, err = run_cli(_BASE + extra, capsys)
    assert code == 2 and out == "" and words in err and err.count("\n") == 1
