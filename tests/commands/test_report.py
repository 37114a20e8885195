"""``smib-analysis report``: the options go into the report's configuration."""

import pytest

from smib_analysis import cli
from tests.helpers import StopCommand


def test_report_options_go_into_the_report_config(monkeypatch, tmp_path, capsys):
    import smib_analysis.report as report
    from smib_analysis.config import ReportConfig
    seen = {}

    def fake(cfg, out, quiet=False, force=False):
        seen["cfg"] = cfg
        raise StopCommand
    monkeypatch.setattr(report, "build_report", fake)
    f = tmp_path / "c.toml"
    f.write_text('tr_reading = "second"\nmeasurement = "nominal"\nstudies = false\n')
    argv = ["report", "--config", str(f), "--tr-reading", "first", "--limits", "off", "--out", str(tmp_path / "r")]
    with pytest.raises(StopCommand):
        cli._run(cli.build_parser().parse_args(argv))
    cfg = seen["cfg"]
    assert isinstance(cfg, ReportConfig)
    assert (cfg.tr_reading, cfg.measurement, cfg.limits, cfg.studies) == ("first", "nominal", "off", False)
    with pytest.raises(StopCommand):
        cli._run(cli.build_parser().parse_args(["report", "--measurement", "oracle", "--limits",
                                                "--out", str(tmp_path / "r")]))
    assert (seen["cfg"].tr_reading, seen["cfg"].measurement, seen["cfg"].limits) == ("second", "oracle", "default")
