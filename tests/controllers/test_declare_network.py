"""The class-level part of a user controller declared for a network system (smib_analysis.controllers.declare_network):
per-machine gains, their units, svc_input; the SMIB's declarations unchanged."""

import dataclasses

import pytest

from smib_analysis.choices import SYSTEM_MACHINES
from smib_analysis.controllers.declare import UserController
from smib_analysis.errors import SmibInputError


def _make(**attrs):
    base = {"system": "two-area", "name": "net_decl", "label": "n", "provenance": "n", "gains": {"K": 2.0},
            "gain_units": {"K": "pu/pu"}, "feedback": lambda self, d: None}
    base.update(attrs)
    return type("Net", (UserController,), base)


def test_a_declaration_without_system_is_the_smibs_and_keeps_its_gains():
    cls = type("Smib", (UserController,), {"name": "smib_decl", "label": "s", "provenance": "s",
                                           "gains": {"k1": 2.0, "k2": 5.0}})
    assert cls.system == "smib" and [f.name for f in dataclasses.fields(cls.gains_type)] == ["k1", "k2"]


def test_network_gains_are_one_per_machine_with_the_declared_defaults():
    n = SYSTEM_MACHINES["two-area"]
    cls = _make(gains={"K": 2.0, "L": tuple(float(i) for i in range(1, n + 1))},
                gain_units={"K": "pu/pu", "L": "1/s"})
    g = cls.gains_type()
    assert [f.name for f in dataclasses.fields(g)] == [f"K_{i}" for i in range(1, n + 1)] + \
        [f"L_{i}" for i in range(1, n + 1)]
    assert g.values() == (2.0,) * n + tuple(float(i) for i in range(1, n + 1))
    c = cls()  # a network law is not designed on the SMIB: made without its checks
    assert c.lyapunov() is None


@pytest.mark.parametrize("attrs,match", [
    ({"gains": {"K": (1.0, 2.0)}}, "one value per machine"),
    ({"gains": {"K": (1.0, 2.0, 3.0, -4.0)}}, "positive finite"),
    ({"gains": {"K": 1.0}, "gain_units": None}, "gain_units"),
    ({"gains": {"K": 1.0}, "gain_units": {"K": ""}}, "unit"),
    ({"gains": {"K": 1.0}, "gain_units": {"K": "pu", "Z": "pu"}}, "units only of declared gains"),
    ({"svc_input": "yes"}, "svc_input"),
    ({"system": "three-area"}, "system"),
    ({"rate_claim": lambda self, d: None}, "rate_claim"),
])
def test_bad_network_declarations_are_one_input_error(attrs, match):
    with pytest.raises(SmibInputError, match=match):
        _make(**attrs)()


def test_a_network_law_is_refused_on_the_smib():
    c = _make()()
    for use in (c.law, lambda: c.law_from(None, None), lambda: c.check_system("smib")):
        with pytest.raises(SmibInputError, match="declared for system 'two-area'"):
            use()
