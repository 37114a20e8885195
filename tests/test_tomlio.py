"""TOML input (smib_analysis.tomlio): a byte-order mark is accepted, what the parser cannot take and integers beyond
the float range are one input error."""

import pytest

from smib_analysis.errors import SmibInputError
from smib_analysis.scenarios import load_scenario

SCENARIO = '[scenario]\nname = "x"\nt_end = 3.0\n[[event]]\nt = 0.5\nkind = "set_pm"\nfactor = 1.1\n'


def test_utf8_bom_is_accepted(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + SCENARIO.encode())
    assert load_scenario(path).t_end == 3.0


@pytest.mark.parametrize("text", ["a = " + "[" * 50_000 + "]" * 50_000, "t = 1" + "0" * 5000],
                         ids=["nested too deeply", "integer too long"])
def test_toml_the_parser_cannot_take_is_an_input_error(tmp_path, text):
    path = tmp_path / "x.toml"
    path.write_text(text)
    with pytest.raises(SmibInputError, match="valid TOML"):
        load_scenario(path)


def test_integer_beyond_the_float_range_is_an_input_error(tmp_path):
    path = tmp_path / "x.toml"
    path.write_text("[scenario]\nt_end = 1" + "0" * 400 + "\n[[event]]\nt = 0.5\nkind = \"fault\"\n")
    with pytest.raises(SmibInputError) as info:
        load_scenario(path)
    assert info.value.field == "scenario.t_end" and len(str(info.value)) < 400
