"""Tests written for the surviving mutants of ``smib_analysis.claims.criteria`` (tools/mutation.py, issue 27).

``value(ev, name)``: the sensitivity sweep's override in ``ev["criteria"]``, else the documented default (typed
in: TIE_REL 0.01, SETTLE_BAND 0.02, the 2 % band).  benchmarks/mutation_scores.md names the mutants.
"""

from smib_analysis.claims import criteria as K


def test_value_reads_the_override_of_the_evidence():
    assert K.value({"criteria": {"TIE_REL": 0.05}}, "TIE_REL") == 0.05
    assert K.value({"criteria": {"SETTLE_BAND": 0.01}}, "SETTLE_BAND") == 0.01


def test_value_falls_back_to_the_documented_default():
    assert K.value({"criteria": {"SETTLE_BAND": 0.01}}, "TIE_REL") == 0.01   # another parameter overridden
    assert K.value({}, "TIE_REL") == 0.01
    assert K.value({"criteria": None}, "SETTLE_BAND") == 0.02
    assert K.value(None, "SETTLE_BAND") == 0.02                             # evidence without .get
    assert K.value(object(), "TIE_REL") == 0.01


def test_value_of_a_swept_parameter_is_its_documented_scalar():
    """CONVERGENCE_BAND is swept as one number, the band of every signal (1e-3), while the module's constant of
    that name is the per-signal dict: the default must be the parameter's, not the module attribute."""
    assert K.value({}, "CONVERGENCE_BAND") == 1e-3
    assert K.value({"criteria": {"CONVERGENCE_BAND": 2e-3}}, "CONVERGENCE_BAND") == 2e-3


def test_value_of_a_constant_that_is_not_swept():
    """A criterion constant outside the sweep's parameters: the module's value (Section 4's 0.9897 pu)."""
    assert "STATED_VT" not in K.PARAMETERS
    assert K.value({}, "STATED_VT") == 0.9897
