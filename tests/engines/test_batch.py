"""The batched engine (smib_analysis.engines.batch): limits and freezing are refused, not ignored."""

import pytest

from smib_analysis.closedloop import ClosedLoop
from smib_analysis.engines import integrate
from smib_analysis.errors import SmibInputError


def test_batch_engine_refuses_limits_and_freeze():
    with pytest.raises(SmibInputError, match="engine"):
        integrate(ClosedLoop("backstepping_like", limits=True), "1", engine="batch")
    with pytest.raises(SmibInputError, match="freeze"):
        integrate(ClosedLoop(None), "1", engine="batch", freeze=(2, 3))
