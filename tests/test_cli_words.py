"""The CLI says what it means: no Python None/nan, a CCT that does not exist is said in words, and `linear`
lists every eigenvalue with its multiplicity (checked against the JSON eigenvalues, a second path)."""

import json
import re

import numpy as np

from helpers import run_cli

_PY = re.compile(r"\b(None|nan|inf)\b")


def test_simulate_says_not_determined_with_the_stop_time(capsys):
    code, out, _ = run_cli(["simulate", "--case", "1"], capsys)   # law (16), measured, T_r = 0.02 s: resonance
    assert code == 0 and not _PY.search(out)
    assert "synchronism kept: not determined: the run stopped at 1.305 s (resonance)" in out
    assert "settling (2 %) not determined: the run stopped at 1.305 s" in out
    code, out, _ = run_cli(["simulate", "--case", "2"], capsys)
    assert "synchronism kept: yes" in out and not _PY.search(out)


def test_cct_unstable_at_every_clearing_time_is_said_in_words(capsys):
    code, out, _ = run_cli(["cct", "--controller", "backstepping_like", "--quiet"], capsys)
    assert code == 0
    assert "unstable at every clearing time tried (≥ 1 ms)" in out and "CCT 0.000" not in out


def test_linear_lists_every_eigenvalue_with_its_multiplicity(capsys):
    _, text, _ = run_cli(["linear", "--controller", "backstepping_like"], capsys)
    _, js, _ = run_cli(["linear", "--controller", "backstepping_like", "--json"], capsys)
    for name, d in json.loads(js).items():
        lam = np.array([complex(re_, im) for re_, im in d["eigenvalues"]])
        block = text.split(f"[{name}]", 1)[1].split("\n\n", 1)[0]
        rows = re.findall(r"^\s+\S.*?\s(-?\d+\.\d{4})(?: \+/- (\d+\.\d{4})j)?\s+(\d+)\s+-?\d", block, re.M)
        total = 0
        for re_s, im_s, mult in rows:
            z = complex(float(re_s), float(im_s or 0.0))
            n = int(np.sum(np.abs(lam - z) < 1e-3))                 # the JSON's count of this eigenvalue
            assert n == int(mult), (name, z, mult)
            total += int(mult) * (2 if im_s else 1)
        assert total == lam.size == 4, (name, rows)
    # law (16) at c1 = c2 = c3 = 10: the double eigenvalue -10 is listed once, with multiplicity 2
    assert re.search(r"-10\.0000\s+2\s", text)
