"""One name per concept in the public API: ``params`` (plant and design alike), ``plant_params`` (the plant),
``design_params`` (the design); the old names warn and name the new one."""

from __future__ import annotations

import warnings

import pytest

from smib_analysis.errors import SmibInputError


@pytest.fixture
def pair():
    from smib_analysis.parameters import PlantParameters
    p = PlantParameters.paper()
    return p, p.replace(H=3.5)


def _no_warning(fn):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return fn()


def test_closed_loop_ctrl_params_is_design_params_with_a_warning(pair):
    from smib_analysis.closedloop import ClosedLoop
    design, plant = pair
    new = _no_warning(lambda: ClosedLoop(None, design_params=design, plant_params=plant))
    with pytest.warns(DeprecationWarning, match="ctrl_params is deprecated, use design_params"):
        old = ClosedLoop(None, ctrl_params=design, plant_params=plant)
    assert old.design_params == new.design_params == design and old.plant_params == plant
    with pytest.warns(DeprecationWarning, match="ClosedLoop.ctrl_params is deprecated, use ClosedLoop.design_params"):
        assert new.ctrl_params is new.design_params
    with pytest.raises(SmibInputError, match="ctrl_params"):
        ClosedLoop(None, design_params=design, ctrl_params=design)


def test_loop_spec_plant_is_plant_params_with_a_warning(pair):
    from smib_analysis.spec import LoopSpec
    design, plant = pair
    new = _no_warning(lambda: LoopSpec("lqr", params=design, plant_params=plant))
    with pytest.warns(DeprecationWarning, match="plant is deprecated, use plant_params"):
        old = LoopSpec("lqr", params=design, plant=plant)
    assert old == new and hash(old) == hash(new)
    with pytest.warns(DeprecationWarning, match="LoopSpec.plant is deprecated, use LoopSpec.plant_params"):
        assert new.plant == plant
    with pytest.raises(SmibInputError, match="plant"):
        LoopSpec("lqr", plant_params=plant, plant=plant)
    loop = _no_warning(new.build)
    assert loop.plant_params == plant and loop.design_params == design


def test_get_controller_design_parameters_is_design_params_with_a_warning(pair):
    from smib_analysis.controllers import get_controller
    design, plant = pair
    new = _no_warning(lambda: get_controller("lqr", design_params=plant))
    with pytest.warns(DeprecationWarning, match="design_parameters is deprecated, use design_params"):
        old = get_controller("lqr", design_parameters=plant)
    assert old.design_parameters == new.design_parameters == plant


def test_the_warning_points_at_the_callers_line(pair):
    from smib_analysis.closedloop import ClosedLoop
    with pytest.warns(DeprecationWarning) as rec:
        ClosedLoop(None, ctrl_params=pair[0])
    assert rec[0].filename == __file__


def test_the_kept_names_mean_the_same_everywhere(pair):
    """``simulate(params, plant_params=)`` and ``closed_loop_statespace(plant, design_params=)`` build the loop of
    ``ClosedLoop(design_params=, plant_params=)``: the same design and plant, no warning on the way."""
    import numpy as np

    from smib_analysis import ClosedLoop, closed_loop_statespace, simulate
    from smib_analysis.linear import statespace
    design, plant = pair
    res = _no_warning(lambda: simulate("2", "lqr", design, plant_params=plant, t_end=3.0))
    loop = ClosedLoop("lqr", "measured", design_params=design, plant_params=plant)
    same = _no_warning(lambda: simulate("2", loop, t_end=3.0))
    assert np.array_equal(res.delta, same.delta)
    ss = _no_warning(lambda: closed_loop_statespace("lqr", plant, design_params=design))
    ref = statespace(loop, loop.equilibrium() + [0.0, plant.omega_s, 0.0, 0.0])
    assert np.allclose(ss.A, ref.A)


def test_no_module_of_the_package_uses_an_old_name():
    """The package itself calls the kept names (an old name in its code would warn at every use)."""
    import pathlib
    import re
    root = pathlib.Path(__file__).resolve().parents[2] / "smib_analysis"
    old = re.compile(r"\.ctrl_params\b|ctrl_params=(?!None)|design_parameters=(?!None|design_params)|"
                     r"LoopSpec\([^)]*\bplant=")
    hits = [f"{p.relative_to(root)}:{i}" for p in root.rglob("*.py")
            for i, line in enumerate(p.read_text().splitlines(), 1)
            if old.search(line) and "deprecated" not in line and "renamed(" not in line]
    # the numeric designs (LQR, ...) keep their own attribute design_parameters (their repr, the cache keys);
    # get_controller passes design_params on to it
    allowed = {"controllers/__init__.py", "controllers/linear.py"}
    assert [h for h in hits if h.split(":")[0] not in allowed] == []
