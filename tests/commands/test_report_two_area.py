"""``smib-analysis report --system two-area``: its options and bad input (one line, exit 2)."""

import pytest

from smib_analysis.cli import main


def test_report_help_names_the_systems(capsys):
    assert main(["report", "--help"]) == 0
    out = capsys.readouterr().out
    assert "--system" in out and "two-area" in out


def test_smib_controller_with_the_two_area_report_is_one_line_exit_2(capsys, tmp_path):
    rc = main(["report", "--system", "two-area", "--controller", "examples/controllers/pole_placement.py:PolePlacement",
               "--out", str(tmp_path / "r")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "--controller" in err[0] and "two-area" in err[0]
    assert not (tmp_path / "r").exists()


def test_unknown_system_is_refused_by_the_parser(capsys):
    assert main(["report", "--system", "three-area"]) == 2
    assert "three-area" in capsys.readouterr().err


def test_the_two_area_report_never_lands_on_the_default_report(monkeypatch, tmp_path):
    """Without --out the two-area study alone goes to reports/two-area, not over reports/default."""
    from smib_analysis.report import build as B

    seen = {}

    class _Stop(Exception):
        pass

    def capture(cfg, out, **kw):
        seen["out"] = out
        raise _Stop

    monkeypatch.setattr(B, "build_two_area_report", capture)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(_Stop):
        main(["report", "--system", "two-area", "--quiet"])
    assert seen["out"] == "reports/two-area"
    with pytest.raises(_Stop):
        main(["report", "--system", "two-area", "--quiet", "--out", "mine"])
    assert seen["out"] == "mine"
