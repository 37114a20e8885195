"""The verify sub-command: exit code and JSON shape (one record type for errata and Lyapunov checks)."""

import json

from smib_analysis.cli import main

FIELDS = {"equation", "item", "printed", "derived", "verdict", "correction", "note", "residual", "details",
          "controller"}


def test_verify_json_shape(capsys):
    code = main(["verify", "--json"])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert isinstance(data["errata"], list) and data["errata"]
    assert isinstance(data["lyapunov"], list) and data["lyapunov"]
    for rec in data["errata"] + data["lyapunov"]:
        assert set(rec) == FIELDS
        assert isinstance(rec["printed"], (str, int, float, type(None)))
        assert rec["residual"] is None or isinstance(rec["residual"], float)
    assert all(rec["controller"] is None for rec in data["errata"])
    assert all(rec["controller"] for rec in data["lyapunov"])
    verdicts = {r["item"]: r["verdict"] for r in data["errata"]}
    assert verdicts["(4) f3"] == "misprint" and verdicts["(4) f1"] == "consistent"
    assert verdicts["App. 'adaptive' (19)"] == "misprint"
    lyap = {(r["controller"], r["item"]): r["verdict"] for r in data["lyapunov"]}
    assert lyap[("backstepping_like", "(17) holds on the derived, corrected model")] == "consistent"


def test_verify_table(capsys):
    assert main(["verify"]) == 0
    out = capsys.readouterr().out
    assert "(4) f4" in out and "misprint" in out
    assert "lyapunov: 34 checks, " in out
