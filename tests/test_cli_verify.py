"""The verify sub-command: exit code and JSON shape."""

import json

from smib_analysis.cli import main


def test_verify_json_shape(capsys):
    code = main(["verify", "--json"])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert isinstance(data["errata"], list) and data["errata"]
    for rec in data["errata"]:
        for key in ("equation", "item", "printed", "derived", "verdict", "note", "correction", "residual"):
            assert key in rec
        assert isinstance(rec["printed"], (str, int, float, type(None)))
    verdicts = {r["item"]: r["verdict"] for r in data["errata"]}
    assert verdicts["(4) f3"] == "misprint" and verdicts["(4) f1"] == "consistent"


def test_verify_table(capsys):
    assert main(["verify"]) == 0
    out = capsys.readouterr().out
    assert "(4) f4" in out and "misprint" in out
