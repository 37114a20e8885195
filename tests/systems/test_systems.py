"""The registry of systems (smib_analysis.systems): the CLI's catalogue equals it."""

from smib_analysis.systems import kundur_data as K


def test_system_names_of_the_options_equal_the_registry():
    from smib_analysis.commands import options as O
    from smib_analysis.systems import DEFAULT_SYSTEM, SYSTEMS
    assert O.SYSTEM_NAMES == tuple(SYSTEMS) and O.SYSTEM_NAMES[0] == DEFAULT_SYSTEM
    assert O.CASE_SOURCE_NAMES == K.CASE_SOURCES
