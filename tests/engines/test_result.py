"""The engines' result type (smib_analysis.engines.result): a lane axis, squeezed for one lane."""

import numpy as np

from smib_analysis.closedloop import ClosedLoop
from smib_analysis.engines import integrate


def test_result_has_a_lane_axis_and_squeezes_for_one_lane():
    loop = ClosedLoop("lqr")
    one = integrate(loop, "2", t_end=3.0)
    assert one.n_lanes == 1 and one.t.ndim == 1 and isinstance(one.status, str)
    many = integrate(loop, ["2", "1"], t_end=3.0, engine="events")
    assert many.n_lanes == 2 and many.t.ndim == 2 and list(many.status) == [one.status, many.lane(1).status]
    np.testing.assert_array_equal(many.lane(0).states, one.states)
    assert np.isnan(many.t[0, many.n_samples[0]:]).all()  # padded after its own samples
    assert [ln.scenario for ln in many] == ["2", "1"]
    assert "lane" in many.to_csv().splitlines()[0]
