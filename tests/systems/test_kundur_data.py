"""Kundur's two-area case data (smib_analysis.systems.kundur_data): its shape, the system-base conversion.

Tests marked ``andes`` compare with ANDES 2.0 (extra ``validate``) and are skipped without it."""

import numpy as np
import pytest

from smib_analysis.systems import kundur_data as K
from tests.helpers import andes_kundur


def test_case_has_the_documented_shape():
    c = K.case_data()
    assert len(c.bus_ids) == 10 and len(c.lines) == 15 and len(c.gen_bus) == 4
    assert c.load_bus == (7, 8) and c.slack_bus == 1 and c.pv_bus == (2, 3, 4)
    assert c.toggle == (("Line_8", 2.0),)


def test_machine_data_converted_to_system_base_by_hand():
    # 900 MVA machine, 100 MVA system: x'_d = 0.3 * 100/900, M = 2H = 13 * 900/100 (Kundur, Example 12.6)
    c = K.case_data()
    assert np.allclose(c.gen["xd1"], 0.3 / 9.0, rtol=0, atol=1e-15)
    assert np.allclose(c.gen["xd"], 1.8 / 9.0, rtol=0, atol=1e-15)
    assert np.allclose(c.gen["M"], [117.0, 117.0, 111.15, 111.15], rtol=1e-15)


@pytest.mark.andes
def test_transcription_equals_the_case_read_through_andes():
    assert K.read_andes_tables() == K.TRANSCRIPTION
    ss = andes_kundur()
    assert {n: m.n for n, m in ss.models.items() if m.n} == K.MODEL_COUNTS


@pytest.mark.andes
def test_system_base_conversion_equals_andes():
    ss = andes_kundur()
    c = K.case_data()
    for name in ("ra", "xl", "xd1", "xd", "xq", "xd2", "xq1", "xq2", "M", "D", "Td10"):
        assert np.array_equal(c.gen[name], np.asarray(getattr(ss.GENROU, name).v)), name
    assert ss.config.mva == K.S_BASE
