"""The two-area system (smib_analysis.systems): case data, power flow, model, linearisation, CLI.

Tests marked ``andes`` compare with ANDES 2.0 (extra ``validate``) and are skipped without it.
"""

from smib_analysis.systems import kundur_data as K


def test_system_names_of_the_options_equal_the_registry():
    from smib_analysis.commands import options as O
    from smib_analysis.systems import DEFAULT_SYSTEM, SYSTEMS
    assert O.SYSTEM_NAMES == tuple(SYSTEMS) and O.SYSTEM_NAMES[0] == DEFAULT_SYSTEM
    assert O.CASE_SOURCE_NAMES == K.CASE_SOURCES
