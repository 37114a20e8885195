"""LoopSpec: a frozen, hashable, picklable value whose build() is the one construction of a ClosedLoop."""

import pickle

import numpy as np
import pytest

from smib_analysis.closedloop import ClosedLoop
from smib_analysis.controllers import BacksteppingLikeGains
from smib_analysis.errors import SmibInputError
from smib_analysis.kernel import ModelOptions
from smib_analysis.parameters import PlantParameters
from smib_analysis.saturation import Limits
from smib_analysis.spec import LoopSpec


def test_spec_is_frozen_hashable_and_pickles_to_an_equal_value():
    s = LoopSpec("backstepping_like", BacksteppingLikeGains(c1=5.0), tr_reading="first", measurement="oracle",
                 limits={"uf_min": 0.0, "uf_max": 9.0, "bl_min": 0.0, "bl_max": 0.5},
                 options=ModelOptions("printed", "printed", "network"))
    assert pickle.loads(pickle.dumps(s)) == s
    assert hash(pickle.loads(pickle.dumps(s))) == hash(s)
    assert {s: 1}[LoopSpec(**{f: getattr(s, f) for f in s.__dataclass_fields__})] == 1
    with pytest.raises(AttributeError):
        s.measurement = "nominal"


def test_spec_normalises_the_spellings_of_limits_and_the_open_loop():
    assert LoopSpec(limits=None) == LoopSpec(limits=False) == LoopSpec(limits="off") == LoopSpec()
    assert LoopSpec(limits=True).limits == "default"
    assert LoopSpec("open_loop") == LoopSpec(None)
    assert LoopSpec().name == "open_loop" and LoopSpec("lqr").name == "lqr"
    with pytest.raises(SmibInputError, match="limits"):
        LoopSpec(limits="on")


@pytest.mark.parametrize("bad", [dict(measurement="guess"), dict(tr_reading="third"), dict(system="kundur"),
                                 dict(params="paper"), dict(options=("corrected",))])
def test_spec_refuses_a_bad_choice_before_building(bad):
    with pytest.raises(SmibInputError):
        LoopSpec("backstepping_like", **bad)


def test_build_reads_the_tr_reading_limits_and_options_as_the_loop_constructor_does():
    spec = LoopSpec("backstepping_like", tr_reading="first", measurement="nominal", limits="default",
                    options=ModelOptions("printed", "tcr_magnitudes", "paper"))
    loop = spec.build()
    p = PlantParameters(T_r=0.2)  # the first printed reading, written out independently of TR_READINGS
    ref = ClosedLoop("backstepping_like", "nominal", p, limits=True, lag="printed", convention="tcr_magnitudes")
    assert loop.plant_params == p and loop.design_params == p
    assert loop.limits == ref.limits == Limits.default(p)
    assert loop.options == ref.options and loop.measurement is ref.measurement
    y = ref.equilibrium() + [1e-2, 0.1, 0.0, 0.0]
    np.testing.assert_array_equal(loop.rhs(y), ref.rhs(y))


def test_build_keeps_a_separate_plant_and_designs_numeric_laws_at_the_design():
    design, plant = PlantParameters.paper(), PlantParameters.paper().replace(P_m=0.9)
    loop = LoopSpec("lqr", params=design, plant_params=plant).build()
    assert loop.plant_params == plant and loop.design_params == design
    assert loop.controller.design_parameters == design  # the LQR is designed at the design point
    assert LoopSpec("lqr", params=plant).build().controller.design_parameters == plant


def test_build_refuses_gains_for_the_open_loop_and_limits_without_the_equilibrium():
    with pytest.raises(SmibInputError, match="gains"):
        LoopSpec(None, BacksteppingLikeGains()).build()
    with pytest.raises(SmibInputError, match="limits"):
        LoopSpec("backstepping_like", limits=Limits(0.0, 1e-3, 0.0, 1e-3)).build()


def test_a_reading_of_the_claims_is_built_on_the_spec():
    from smib_analysis.claims.readings import Reading
    on = Reading(tr_reading="first", measurement="oracle", limits="on", lag="printed")
    assert on.spec("lqr", "default") == LoopSpec("lqr", tr_reading="first", measurement="oracle", limits="default",
                                                 options=ModelOptions(lag="printed"))
    assert Reading().spec("lqr", "default") == LoopSpec("lqr")  # the default reading has no limits
