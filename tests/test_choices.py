"""The registries of smib_analysis.choices are the one source of every user-facing key.

The done-when test of the loop spec: a new measurement model that is a new combination of the
existing flags is one registry entry, and simulate, the spec and the linearisation run through it.
"""

import dataclasses

import numpy as np
import pytest

from smib_analysis import choices
from smib_analysis.choices import MEASUREMENTS, MeasurementModel


@pytest.fixture
def hybrid(monkeypatch):
    """A measurement model added at runtime: x rebuilt with the controller's formulas, the law sees the stage."""
    assert ("controller", True) not in {(m.x_from, m.law_sees_stage) for m in MEASUREMENTS.values()}
    monkeypatch.setitem(MEASUREMENTS, "hybrid", MeasurementModel(
        "hybrid", "controller", True, "x rebuilt with the controller's formulas; the law knows the stage and P_m"))
    return "hybrid"


def test_a_new_measurement_model_is_one_registry_entry(hybrid):
    """Case 2 keeps the pre-fault network and plant = design, so rebuilding x with the controller's own
    network formulas gives the measured x: the new model must follow 'oracle' (the law sees P_m), not
    'nominal' (same x, nominal P_m) -- derived from the two flags, not from a run of the new model."""
    from smib_analysis.simulate import simulate
    from smib_analysis.spec import LoopSpec
    runs = {m: simulate("2", "backstepping_like", measurement=m, t_end=3.0, dt_out=0.05)
            for m in (hybrid, "oracle", "nominal")}
    assert runs[hybrid].status == "ok" and runs[hybrid].options["measurement"] == hybrid
    d = {m: np.asarray(r.delta) for m, r in runs.items()}
    assert np.max(np.abs(d[hybrid] - d["oracle"])) < 1e-6
    assert np.max(np.abs(d[hybrid] - d["nominal"])) > 1e-4
    loop = LoopSpec("backstepping_like", measurement=hybrid).build()
    assert loop.measurement.x_from == "controller" and loop.measurement.law_sees_stage


def test_the_linearisation_runs_through_a_new_measurement_model(hybrid):
    """At x_e the Jacobian does not depend on who computes x (same network, plant = design); the
    P_m column does: the law sees dP_m under 'oracle' and the new model, not under 'nominal'."""
    from smib_analysis.linear import closed_loop_statespace
    ss = {m: closed_loop_statespace("backstepping_like", _paper(), measurement=m)
          for m in (hybrid, "oracle", "nominal")}
    np.testing.assert_allclose(ss[hybrid].A, ss["nominal"].A, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(ss[hybrid].B, ss["oracle"].B, rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(ss[hybrid].B - ss["nominal"].B)) > 1e-3


def test_a_new_measurement_model_is_offered_on_the_command_line(hybrid, capsys):
    """The CLI's choices and help are generated from the registry when the parser is built."""
    import json

    from tests.helpers import run_cli
    code, out, _ = run_cli(["simulate", "--help"], capsys)
    assert code == 0 and "measured,nominal,oracle,hybrid" in out and "the law knows the stage" in " ".join(out.split())
    code, out, _ = run_cli(["simulate", "--case", "2", "--measurement", hybrid, "--t-end", "3", "--no-explain",
                            "--json"], capsys)
    assert code == 0 and json.loads(out)["status"] == "ok"


def _paper():
    from smib_analysis.parameters import PlantParameters
    return PlantParameters.paper()


def test_the_owning_modules_take_their_keys_from_the_registries():
    from smib_analysis import closedloop, executor, model, parameters, scenarios
    from smib_analysis.engines import METHODS
    assert closedloop.MEASUREMENTS is choices.MEASUREMENTS and parameters.TR_READINGS is choices.TR_READINGS
    assert METHODS == tuple(choices.METHODS) and tuple(executor.EXECUTORS) == tuple(choices.EXECUTORS)
    assert tuple(scenarios.CASES) == tuple(choices.CASES)
    impl = {"lag": model.LAG_VARIANTS, "convention": model.SVC_CONVENTIONS, "e_dynamics": model.E_DYNAMICS}
    assert {k: tuple(v) for k, v in impl.items()} == {k: tuple(v) for k, v in choices.MODEL_OPTIONS.items()}
    from smib_analysis.kernel import ModelOptions
    assert dataclasses.asdict(ModelOptions()) == choices.MODEL_DEFAULTS


def test_described_marks_the_default_and_every_key():
    text = choices.described(choices.TR_READINGS, "second", lambda v: f"{v:g} s")
    assert text == "first (0.2 s), second (0.02 s; default)"


def test_the_catalogues_are_their_registries_and_a_drift_is_refused():
    """The command line's catalogues (no SymPy at start-up) are checked against the heavy registries."""
    from smib_analysis import systems
    from smib_analysis.controllers import OPEN_LOOP, REGISTRY
    from smib_analysis.parameters import PlantParameters
    from smib_analysis.systems import kundur_data
    assert choices.CONTROLLERS == tuple(REGISTRY) and choices.OPEN_LOOP == OPEN_LOOP == "open_loop"
    assert choices.PLANT_PARAMETERS == tuple(f.name for f in dataclasses.fields(PlantParameters))
    assert kundur_data.CASE_SOURCES is systems.CASE_SOURCES
    choices.check_catalogue("x", iter(("a", "b")), ("a", "b"))
    for drifted in (("b", "a"), ("a",), ("a", "b", "c")):
        with pytest.raises(RuntimeError, match=r"x: .* differ from their catalogue"):
            choices.check_catalogue("x", drifted, ("a", "b"))
