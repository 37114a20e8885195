"""The report's configuration (smib_analysis.config): bad values, the TOML round trip, unreadable files."""

from __future__ import annotations

import pytest

from smib_analysis import SmibInputError
from smib_analysis.claims import Reading
from smib_analysis.claims.readings import AXIS_ORDER
from smib_analysis.config import ReportConfig, config_from_dict, load_config, to_toml


# ------------------------------------------------------------------ config
@pytest.mark.parametrize("data", [
    {"t_end_s": 5.0},                       # unknown key
    {"t_end": "10"},                        # not a number
    {"t_end": 1.0},                         # before the last event of case 2
    {"cases": ["3"]},
    {"cases": "1"},
    {"controllers": ["no_such_law"]},
    {"controllers": ["lqr", "lqr"]},
    {"measurement": "psychic"},
    {"limits": {"uf_min": 0.0, "uf_max": 5.0, "bl_min": 0.0}},
    {"limits": {"uf_min": 1.0, "uf_max": 0.5, "bl_min": 0.0, "bl_max": 1.0}},
    {"limits": "sometimes"},
    {"workers": 0},
    {"sweeps": "yes"},
    {"tr_reading": "third"},
    {"method": "Euler"},
])
def test_bad_config_raises_input_error(data):
    with pytest.raises(SmibInputError):
        config_from_dict(data)


def test_config_round_trips_through_config_toml(tmp_path):
    cfg = ReportConfig(t_end=4.0, cases=("2",), limits={"uf_min": 0.0, "uf_max": 6.0, "bl_min": 0.0,
                                                        "bl_max": 0.6}).resolved()
    path = tmp_path / "config.toml"
    path.write_text(to_toml(cfg, {"python": "3.x"}))
    assert load_config(path).resolved() == cfg


def test_unreadable_or_invalid_toml(tmp_path):
    with pytest.raises(SmibInputError):
        load_config(tmp_path / "missing.toml")
    p = tmp_path / "bad.toml"
    p.write_text("t_end = = 3")
    with pytest.raises(SmibInputError):
        load_config(p)


def test_cli_bad_config_exits_2(tmp_path, capsys):
    from smib_analysis.cli import main

    p = tmp_path / "c.toml"
    p.write_text('colour = "blue"\n')
    assert main(["report", "--config", str(p), "--out", str(tmp_path / "r"), "--quiet"]) == 2
    assert "colour" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_config_readings_default_and_extra_axes():
    cfg = ReportConfig()
    rs = cfg.readings()
    assert len(rs) == 2 * 3 * 2 and rs[0] == Reading()
    assert len({r.key for r in rs}) == len(rs)
    more = ReportConfig(compare_lag="all", compare_tr_readings=[], limits="off").readings()
    assert len(more) == 3 * 2 and {r.lag for r in more} == {"corrected", "printed"}
    first = ReportConfig(tr_reading="first").readings()
    assert first[0].tr_reading == "first" and {r.tr_reading for r in first} == {"first", "second"}
    assert set(AXIS_ORDER) == set(cfg.axis_values())


@pytest.mark.parametrize("data", [{"compare_tr_readings": ["third"]}, {"lag": "sideways"},
                                  {"compare_convention": "tcr_magnitudes"}, {"figure_horizon": 2.0},
                                  {"figure_horizon": 12.0}, {"compare_e_dynamics": ["network", "network"]}])
def test_bad_reading_options_raise_input_error(data):
    from smib_analysis import SmibInputError
    from smib_analysis.config import config_from_dict
    with pytest.raises(SmibInputError):
        config_from_dict(data)


@pytest.mark.parametrize("data", [{"studies": "yes"}, {"studies_draws": 0}, {"studies_draws": 2.5},
                                  {"studies_grid": 1}, {"studies_grid": True}, {"studies_controllers": ["nope"]},
                                  {"studies_controllers": "open_loop"}])
def test_bad_studies_options_raise_input_error(data):
    with pytest.raises(SmibInputError):
        config_from_dict(data)


def test_studies_controllers_default_is_open_loop_and_paper_set():
    cfg = ReportConfig().resolved()
    assert cfg.studies_controllers == ("open_loop", *cfg.paper_controllers)
    assert "studies = true" in to_toml(ReportConfig())
