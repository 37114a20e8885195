"""Tests written for the surviving mutants of ``smib_analysis.modal`` (tools/mutation.py, issue 27).

Every expected number is derived by hand from a 2x2 or 3x3 example (characteristic polynomial, eigenvectors
written out), never printed by the code.  benchmarks/mutation_scores.md names the mutants.
"""

import math

import numpy as np
import pytest

from smib_analysis.modal import modal_analysis

# x'' + 2 x' + 9 x = 0: lambda = -1 +- j sqrt(8), |lambda| = 3, zeta = 1/3, damped frequency sqrt(8)/(2 pi) Hz;
# right eigenvector (1, lambda), left (lambda + 2, 1)/(2 lambda + 2): phi_k psi_k = (lambda + 2, lambda)/(2 lambda + 2),
# |lambda + 2| = |lambda| = 3, so each state participates 1/2
OSC = [[0.0, 1.0], [-9.0, -2.0]]


def test_an_oscillatory_pair_is_one_mode_with_hand_derived_numbers():
    r = modal_analysis(OSC, states=["delta", "omega"])
    assert r.eigenvalues[0] == pytest.approx(complex(-1, math.sqrt(8)), abs=1e-12)
    assert r.eigenvalues[1] == pytest.approx(complex(-1, -math.sqrt(8)), abs=1e-12)  # Im > 0 first
    assert np.allclose(r.wn, [3.0, 3.0], atol=1e-12) and np.allclose(r.zeta, [1 / 3, 1 / 3], atol=1e-12)
    (m,) = r.modes
    assert m.eigenvalue == pytest.approx(complex(-1, math.sqrt(8)), abs=1e-12) and m.eigenvalue.imag > 0
    assert m.wn == pytest.approx(3.0, abs=1e-12) and m.zeta == pytest.approx(1 / 3, abs=1e-12)
    assert m.frequency_hz == pytest.approx(math.sqrt(8) / (2 * math.pi), abs=1e-12)
    assert m.indices == (0, 1) and m.multiplicity == 1 and m.oscillatory and not m.repeated
    assert m.label == "electromechanical" and m.dominant_state == "delta = omega"
    assert r.labels == ("electromechanical", "electromechanical")
    pc = r.participation_complex[:, 0]
    lam = complex(-1, math.sqrt(8))
    assert np.allclose(pc, [(lam + 2) / (2 * lam + 2), lam / (2 * lam + 2)], atol=1e-12)
    d = m.as_dict()
    assert d == {"label": "electromechanical", "eigenvalue": [pytest.approx(-1.0), pytest.approx(math.sqrt(8))],
                 "wn": pytest.approx(3.0), "zeta": pytest.approx(1 / 3), "frequency_hz": pytest.approx(m.frequency_hz),
                 "dominant_state": "delta = omega", "indices": [0, 1], "multiplicity": 1}


def test_labels_of_real_modes_unknown_states_and_ties():
    # diagonal: each mode is one state's own; "E" is a field state, "q" is not in STATE_LABELS
    r = modal_analysis([[-2.0, 0.0], [0.0, -5.0]], states=["E", "q"])
    assert [m.eigenvalue for m in r.modes] == [-2.0, -5.0]
    assert [m.label for m in r.modes] == ["field", "unlabelled"]
    assert [m.dominant_state for m in r.modes] == ["E", "q"]
    assert all(not m.oscillatory and m.zeta == 1.0 and m.frequency_hz == 0.0 for m in r.modes)
    # the oscillator with a field and an SVC state: 1/2 each, a tie of two labels
    r = modal_analysis(OSC, states=["E", "B_L"])
    assert r.modes[0].label == "mixed (field, SVC)" and r.modes[0].dominant_state == "E = B_L"


def test_default_state_names_and_the_result_as_dict():
    r = modal_analysis([[-1.0, 5.0], [0.0, -3.0]])
    assert r.states == ("x0", "x1")
    d = r.as_dict()
    assert d["states"] == ["x0", "x1"]
    assert d["eigenvalues"] == [[-1.0, 0.0], [-3.0, 0.0]]
    assert d["damping"] == [1.0, 1.0] and d["wn"] == [1.0, 3.0]
    assert np.allclose(d["participation"], np.eye(2), atol=1e-12)
    assert d["labels"] == ["unlabelled", "electromechanical"]  # x0 is no state name; x1 is the paper's
    assert [m["eigenvalue"] for m in d["modes"]] == [[-1.0, 0.0], [-3.0, 0.0]]


def test_bad_shapes_and_names_are_refused():
    with pytest.raises(ValueError, match="square"):
        modal_analysis([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    with pytest.raises(ValueError, match="square"):
        modal_analysis([1.0, 2.0])
    with pytest.raises(ValueError, match="2 state names for 3 states"):
        modal_analysis(np.eye(3), states=["a", "b"])


def test_ties_are_within_one_millionth():
    """The documented tie: participations within 1e-6 of the largest are named together (typed-in columns)."""
    from smib_analysis.modal import _dominant, _label
    assert _label(["E", "B_L"], [0.5, 0.5 - 1e-6]) == "mixed (field, SVC)"
    assert _label(["E", "B_L"], [0.5, 0.5 - 2e-6]) == "field"
    assert _dominant(["a", "b"], [0.5, 0.5 - 1e-6]) == "a = b"
    assert _dominant(["a", "b"], [0.5 - 2e-6, 0.5]) == "b"


def test_repeated_tolerance_is_relative_to_the_larger_modulus():
    """|lambda_i - lambda_j| <= 1e-6 max(1, |lambda_i|, |lambda_j|): 1e4 and 1e4 - 0.009999995 are one eigenvalue
    (0.009999995 <= 0.01), although the gap exceeds 1e-6 times the smaller modulus (0.00999999...)."""
    from smib_analysis.modal import _clusters
    assert _clusters(np.array([1e4, 1e4 - 0.009999995])) == [[0, 1]]
    assert _clusters(np.array([1e4, 1e4 - 0.0100001])) == [[0], [1]]
    assert _clusters(np.array([-0.5, -0.5 - 0.9e-6])) == [[0, 1]]      # below 1: the absolute 1e-6
    assert _clusters(np.array([0.1, 0.1 + 1.1e-6])) == [[0], [1]]


def test_projector_of_a_group_with_a_neighbour_between_two_and_three_spreads():
    """A = diag(-1, -1.2, -1.35): the group {-1, -1.2} has centre -1.1 and spread 0.1; -1.35 lies 0.25 from the
    centre, outside a circle of twice the spread.  Its projector is diag(1, 1, 0) (by hand, A is diagonal)."""
    from smib_analysis.modal import spectral_projector
    A = np.diag([-1.0, -1.2, -1.35])
    P = spectral_projector(A, [-1.0, -1.2, -1.35], [0, 1])
    np.testing.assert_allclose(P, np.diag([1.0, 1.0, 0.0]), atol=1e-12)


def test_a_state_space_model_gives_its_a_matrix_and_its_state_names():
    """The documented input ``control.StateSpace``: ``A`` is read from it, the names from its ``state_labels``.
    A = [[-1, 2], [0, -3]] is triangular, so its eigenvalues are the diagonal; the right eigenvectors (1, 0) and
    (1, -1) with left ones (1, 1) and (0, -1) give p = phi_k psi_k = identity (the docstring example)."""
    control = pytest.importorskip("control")
    s = control.ss([[-1.0, 2.0], [0.0, -3.0]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]], states=["p", "q"])
    r = modal_analysis(s)
    assert r.states == ("p", "q")
    np.testing.assert_allclose(r.eigenvalues, [-1.0, -3.0], atol=1e-12)
    np.testing.assert_allclose(r.participation, np.eye(2), atol=1e-12)
    assert [m.dominant_state for m in r.modes] == ["p", "q"]


def test_a_zero_eigenvalue_has_the_documented_damping_ratio_minus_one():
    """diag(0, -2): wn = 0 and zeta = -1 (the convention in the module docstring) for the zero eigenvalue, in the
    array and in its Mode; the other mode is real and stable, zeta = 1."""
    r = modal_analysis([[0.0, 0.0], [0.0, -2.0]], states=["a", "b"])
    np.testing.assert_array_equal(r.eigenvalues, [0.0, -2.0])
    assert r.wn.tolist() == [0.0, 2.0] and r.zeta.tolist() == [-1.0, 1.0]
    zero, stable = r.modes
    assert zero.eigenvalue == 0 and zero.wn == 0.0 and zero.zeta == -1.0 and zero.frequency_hz == 0.0
    assert stable.zeta == 1.0 and stable.wn == 2.0
