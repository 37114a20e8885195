"""The one result-export protocol (smib_analysis.export): the same bytes as before it, the same contract everywhere.

``tests/data/export_protocol/results.pickle`` holds five small results (a CCT study of LQR, a
robustness study of 2 draws, a 3 x 2 region slice, a P_m eigenvalue sweep of 3 points and a 1.5 s run
of case 1) computed by the code before the protocol; ``old_sha256.json`` the SHA-256 of what that
code's ``to_csv(path)`` / ``to_json(path)`` wrote (equal to the text they returned).  The current code
must write and return the same bytes from the same objects.
"""

from __future__ import annotations

import hashlib
import json
import pathlib
import pickle

import pytest

from smib_analysis.export import Exported, json_table, render_records, render_rows

DATA = pathlib.Path(__file__).parent / "data" / "export_protocol"
OLD = json.loads((DATA / "old_sha256.json").read_text())


@pytest.fixture(scope="module")
def results():
    with open(DATA / "results.pickle", "rb") as fh:
        return pickle.load(fh)


@pytest.mark.parametrize("key", sorted(OLD))
def test_bytes_are_those_of_the_code_before_the_protocol(results, tmp_path, key):
    name, fmt = key.split(".")
    res = results[name]
    assert isinstance(res, Exported)
    path = tmp_path / f"out.{fmt}"
    text = getattr(res, f"to_{fmt}")(path)
    assert isinstance(text, str)
    assert path.read_bytes() == text.encode("utf-8")
    assert hashlib.sha256(path.read_bytes()).hexdigest() == OLD[key]
    assert getattr(res, f"to_{fmt}")() == text  # no path: the same text, nothing written


def test_the_default_texts_are_the_csv_and_json_modules_output():
    """Independent rendering with csv/json by hand: header, empty cell for NaN, "\\n" ends, null in JSON."""
    rows = [{"a": 1, "b": 0.5, "c": "x,y"}, {"a": 2, "b": float("nan"), "c": "z"}]
    assert render_rows(rows, ["a", "b", "c"]) == 'a,b,c\n1,0.5,"x,y"\n2,,z\n'
    assert render_records([[1, float("inf")]]) == "1,\n"
    assert json.loads(json_table(rows, {"m": 1})) == {"meta": {"m": 1}, "rows": [
        {"a": 1, "b": 0.5, "c": "x,y"}, {"a": 2, "b": None, "c": "z"}]}

    class Table(Exported):
        meta = {"n": 2}

        def rows(self):
            return rows

    t = Table()
    assert t.to_csv() == render_rows(rows, ["a", "b", "c"])
    assert json.loads(t.to_json())["meta"] == {"n": 2}
