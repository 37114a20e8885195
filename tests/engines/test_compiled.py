"""The compiled lane (smib_analysis.engines.compiled): a stop inside a step is located where SciPy's root finding
puts it."""

import numpy as np

from smib_analysis.closedloop import ClosedLoop
from smib_analysis.engines import integrate


def test_compiled_and_scipy_locate_the_same_stop():
    """A resonance stop inside a step: the compiled lane interpolates it where LSODA's root finding puts it."""
    loop = ClosedLoop("backstepping_like")
    a = integrate(loop, "1", method="LSODA", rtol=1e-10, atol=1e-12, outputs=False)
    b = integrate(loop, "1", method="DOPRI5", rtol=1e-10, atol=1e-12, outputs=False)
    assert a.status == b.status == "resonance"
    assert abs(a.t_stop - b.t_stop) < 1e-6
    np.testing.assert_allclose(b.final, a.final, rtol=1e-4)
