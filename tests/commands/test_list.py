"""``smib-analysis list``: every registry in its JSON, controllers by their labels, the systems."""

import json

from tests.helpers import run_cli


def test_list_shows_the_systems(capsys):
    code, out, err = run_cli(["list", "--json"], capsys)
    assert code == 0 and [s["name"] for s in json.loads(out)["systems"]] == ["smib", "two-area"]


# ------------------------------------------------------------------ list
def test_list_json_covers_every_registry(capsys):
    from smib_analysis.commands.list import PARAMETER_UNITS
    from smib_analysis.controllers import REGISTRY
    from smib_analysis.parameters import PlantParameters
    code, out, _ = run_cli(["list", "--json"], capsys)
    d = json.loads(out)
    assert code == 0
    assert [c["name"] for c in d["controllers"]] == ["open_loop", *REGISTRY]
    from smib_analysis import available_controllers
    assert [c["name"] for c in d["controllers"]] == list(available_controllers(open_loop=True))  # they agree
    assert available_controllers() == tuple(REGISTRY)
    by = {c["name"]: c for c in d["controllers"]}
    assert by["backstepping_like"]["label"] == "Backstepping-like (16)"
    assert by["backstepping_like"]["gains"] == {"c1": 10.0, "c2": 10.0, "c3": 10.0}
    assert all(c["provenance"] for c in d["controllers"])
    assert [c["name"] for c in d["cases"]] == ["1", "2"]
    assert {m["name"] for m in d["measurements"]} == {"measured", "nominal", "oracle"}
    assert {r["name"]: r["T_r"] for r in d["tr_readings"]} == {"first": 0.2, "second": 0.02}  # paper, Section 4
    assert [p["name"] for p in d["parameters"]] == list(PARAMETER_UNITS)
    assert set(PARAMETER_UNITS) == set(PlantParameters().as_dict())
    assert d["model_options"]["lag"]["default"] == "corrected"


def test_list_text_names_controllers_by_label(capsys):
    code, out, _ = run_cli(["list"], capsys)
    assert code == 0
    for label in ("Backstepping-like (16)", "LQR", "AVR + PSS + SVC (static)", "T_r = 0.2 s"):
        assert label in out
