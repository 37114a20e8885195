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


# ---------------------------------------------------------------------------------------------------------------
# Round 7: the systematic pass (every mutant of modal.py listed as a diff, function by function).  Each expectation
# is worked out by hand below; benchmarks/mutation_scores.md ("Round 7: modal") names the mutants.

def _blocks(*blocks):
    """Block-diagonal matrix of the given square blocks (the eigenvalues are those of the blocks)."""
    n = sum(len(b) for b in blocks)
    A, k = np.zeros((n, n)), 0
    for b in blocks:
        b = np.asarray(b, float)
        A[k:k + len(b), k:k + len(b)] = b
        k += len(b)
    return A


# the rotation block [[a, b], [-b, a]] has eigenvalues a +- j b, right eigenvectors (1, +-j)/sqrt(2) and left ones
# (1, -+j)/sqrt(2): each of its two states participates 1/2
def _rot(a, b):
    return [[a, b], [-b, a]]


def test_label_adds_the_participation_of_the_states_of_one_label():
    """delta and omega are both electromechanical: 0.3 + 0.3 = 0.6 beats the field state's 0.4, although the
    field state alone has the largest participation."""
    from smib_analysis.modal import _dominant, _label
    assert _label(["delta", "omega", "E"], [0.3, 0.3, 0.4]) == "electromechanical"
    assert _dominant(["delta", "omega", "E"], [0.3, 0.3, 0.4]) == "E"
    assert _label(["E", "delta", "omega"], [0.4, 0.3, 0.3]) == "electromechanical"


def test_label_ties_within_one_millionth_at_small_participations():
    """The tie rule of `_TIE` (within 1e-6 of the largest) at participations of 0.1 and 0.05, not only 0.5."""
    from smib_analysis.modal import _label
    for p in (0.1, 0.05, 0.07):
        assert _label(["E", "B_L"], [p, p - 1e-6]) == "mixed (field, SVC)"
        assert _label(["E", "B_L"], [p, p - 3e-6]) == "field"


def test_clusters_include_a_gap_of_exactly_the_tolerance_and_either_order():
    """|lambda_i - lambda_j| <= tol max(1, |lambda_i|, |lambda_j|): 0 and 1e-6 are exactly 1e-6 apart (one
    eigenvalue); the larger modulus counts whichever comes first."""
    from smib_analysis.modal import _clusters
    assert _clusters(np.array([0.0, 1e-6])) == [[0, 1]]
    assert _clusters(np.array([1e4 - 0.009999995, 1e4])) == [[0, 1]]
    assert _clusters(np.array([1e4 - 0.0100001, 1e4])) == [[0], [1]]
    assert _clusters(np.array([-3.0, -1.0, -3.0 - 1e-7, -1.0])) == [[0, 2], [1, 3]]


def test_projector_of_a_matrix_given_as_nested_lists_of_integers():
    """A = [[-2, 0, 1], [0, -2, 0], [0, 0, -5]]: for -5, v = (1, 0, -3), w = (0, 0, 1), w v = -3, so
    P_-5 = v w^T / (w v) = [[0, 0, -1/3], [0, 0, 0], [0, 0, 1]] and P_-2 = I - P_-5."""
    from smib_analysis.modal import spectral_projector
    A = [[-2, 0, 1], [0, -2, 0], [0, 0, -5]]
    expected = np.array([[1.0, 0.0, 1 / 3], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    np.testing.assert_allclose(spectral_projector(A, [-2, -2, -5], [0, 1]), expected, atol=1e-12)
    np.testing.assert_allclose(spectral_projector(A, [-2, -2, -5], [2]), np.eye(3) - expected, atol=1e-12)


def test_projector_refuses_a_group_whose_disc_holds_another_eigenvalue():
    """diag(-1, -2, -2.5), group {-1, -2}: centre -1.5, spread 0.5, the other eigenvalue 1.0 away, exactly twice
    the spread, so it lies on the (closed) disc of radius max(1.0 / 2, 2 * 0.5) = 1.0: three eigenvalues found."""
    from smib_analysis.modal import spectral_projector
    with pytest.raises(ValueError, match=r"ordered Schur form found 3 eigenvalues near \(-1\.5\+0j\), expected 2"):
        spectral_projector(np.diag([-1.0, -2.0, -2.5]), [-1.0, -2.0, -2.5], [0, 1])
    # just outside the disc: the projector is diag(1, 1, 0) (A is diagonal)
    P = spectral_projector(np.diag([-1.0, -2.0, -2.5 - 1e-9]), [-1.0, -2.0, -2.5 - 1e-9], [0, 1])
    np.testing.assert_allclose(P, np.diag([1.0, 1.0, 0.0]), atol=1e-12)


def test_shape_errors_name_the_shape():
    with pytest.raises(ValueError, match=r"^A must be square, got shape \(2, 3\)$"):
        modal_analysis([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    with pytest.raises(ValueError, match=r"^A must be square, got shape \(2, 2, 2\)$"):
        modal_analysis(np.zeros((2, 2, 2)))
    with pytest.raises(ValueError, match=r"^A must be square, got shape \(2,\)$"):
        modal_analysis([1.0, 2.0])


def test_a_slow_pair_with_a_modulus_below_one():
    """x'' + 0.5 x' + 0.25 x = 0: wn = 0.5 rad/s, 2 zeta wn = 0.5 so zeta = 0.5; lambda = -0.25 +- j sqrt(0.1875)
    (Im < 1), damped frequency sqrt(0.1875) / (2 pi) Hz.  Companion form: right (1, lambda), left (lambda + 0.5, 1),
    |lambda + 0.5| = |lambda| = 0.5, so each state participates 1/2."""
    r = modal_analysis([[0.0, 1.0], [-0.25, -0.5]], states=["delta", "omega"])
    np.testing.assert_allclose(r.eigenvalues, [complex(-0.25, math.sqrt(0.1875)), complex(-0.25, -math.sqrt(0.1875))],
                               atol=1e-12)
    np.testing.assert_allclose(r.wn, [0.5, 0.5], atol=1e-12)
    np.testing.assert_allclose(r.zeta, [0.5, 0.5], atol=1e-12)
    (m,) = r.modes
    assert m.eigenvalue == pytest.approx(complex(-0.25, math.sqrt(0.1875)), abs=1e-12)
    assert m.wn == pytest.approx(0.5, abs=1e-12) and m.zeta == pytest.approx(0.5, abs=1e-12)
    assert m.frequency_hz == pytest.approx(math.sqrt(0.1875) / (2 * math.pi), abs=1e-12)
    np.testing.assert_allclose(r.participation, 0.5, atol=1e-12)


def test_a_real_mode_after_a_pair_is_listed():
    """blockdiag(OSC, [-5]): the pair -1 +- j sqrt(8) (delta, omega, 1/2 each) and the real -5 (E alone)."""
    r = modal_analysis(_blocks(OSC, [[-5.0]]), states=["delta", "omega", "E"])
    assert len(r.modes) == 2
    pair, real = r.modes
    assert pair.indices == (0, 1) and pair.label == "electromechanical" and pair.dominant_state == "delta = omega"
    assert real.indices == (2,) and real.eigenvalue == -5.0 and real.label == "field" and real.dominant_state == "E"
    assert real.wn == 5.0 and real.zeta == 1.0 and real.frequency_hz == 0.0 and not real.oscillatory
    assert r.labels == ("electromechanical", "electromechanical", "field")


def test_two_pairs_with_the_same_real_part_are_paired_with_their_own_conjugates():
    """blockdiag(rot(-1, 2), rot(-1, 1)): eigenvalues sorted -1+2j, -1+1j, -1-1j, -1-2j; -1+2j pairs with -1-2j
    (indices 0 and 3), -1+1j with -1-1j (1 and 2).  wn sqrt(5) and sqrt(2), zeta 1/sqrt(5) and 1/sqrt(2), damped
    frequencies 2 and 1 rad/s.  The first pair is delta's and omega's (1/2 each), the second E's and B_L's (a tie
    of field and SVC)."""
    r = modal_analysis(_blocks(_rot(-1.0, 2.0), _rot(-1.0, 1.0)), states=["delta", "omega", "E", "B_L"])
    np.testing.assert_allclose(r.eigenvalues, [-1 + 2j, -1 + 1j, -1 - 1j, -1 - 2j], atol=1e-12)
    fast, slow = r.modes
    assert fast.indices == (0, 3) and slow.indices == (1, 2)
    assert fast.eigenvalue == pytest.approx(-1 + 2j, abs=1e-12) and slow.eigenvalue == pytest.approx(-1 + 1j, abs=1e-12)
    assert fast.wn == pytest.approx(math.sqrt(5)) and fast.zeta == pytest.approx(1 / math.sqrt(5))
    assert slow.wn == pytest.approx(math.sqrt(2)) and slow.zeta == pytest.approx(1 / math.sqrt(2))
    assert fast.frequency_hz == pytest.approx(2 / (2 * math.pi))
    assert slow.frequency_hz == pytest.approx(1 / (2 * math.pi))
    assert fast.label == "electromechanical" and slow.label == "mixed (field, SVC)"
    assert r.labels == ("electromechanical", "mixed (field, SVC)", "mixed (field, SVC)", "electromechanical")


def test_a_repeated_complex_pair_keeps_its_complex_subspace_participation():
    """blockdiag(OSC, OSC): lambda = -1 + j sqrt(8) twice.  Its projector is blockdiag(P1, P1) with diag P1 =
    phi_k psi_k of one oscillator = ((lambda + 2), lambda) / (2 lambda + 2) = (1/2 - j/(2 sqrt 8), 1/2 + j/(2 sqrt 8));
    the complex participation is P_kk / 2 (multiplicity 2), its conjugate for the conjugate pair; all four
    magnitudes are equal, 1/4 each."""
    r = modal_analysis(_blocks(OSC, OSC), states=["delta", "omega", "E", "B_L"])
    a, b = 0.5 - 0.5j / math.sqrt(8), 0.5 + 0.5j / math.sqrt(8)
    col = np.array([a, b, a, b]) / 2
    for i in (0, 1):
        np.testing.assert_allclose(r.participation_complex[:, i], col, atol=1e-9)
    for i in (2, 3):
        np.testing.assert_allclose(r.participation_complex[:, i], col.conj(), atol=1e-9)
    np.testing.assert_allclose(r.participation_complex.sum(axis=0), 1.0, atol=1e-9)
    np.testing.assert_allclose(r.participation, 0.25, atol=1e-9)
    (m,) = r.modes
    assert m.multiplicity == 2 and m.indices == (0, 1, 2, 3) and m.repeated and m.oscillatory
    assert m.eigenvalue == pytest.approx(complex(-1, math.sqrt(8)), abs=1e-7)
    assert m.wn == pytest.approx(3.0) and m.zeta == pytest.approx(1 / 3)
    assert m.label == "electromechanical" and m.dominant_state == "delta = omega = E = B_L"


def test_complex_participation_of_a_repeated_real_eigenvalue_is_the_projector_diagonal_over_its_multiplicity():
    """[[-2, 0, 1], [0, -2, 0], [0, 0, -5]]: diag P_-2 = (1, 1, 0) (the projector above), multiplicity 2, so the
    complex participation of each copy is (1/2, 1/2, 0); the columns sum to 1 as documented.  Nothing warns."""
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = modal_analysis([[-2.0, 0, 1], [0, -2, 0], [0, 0, -5]], states=["a", "b", "c"])
    (m,) = [m for m in r.modes if m.repeated]
    for i in m.indices:
        np.testing.assert_allclose(r.participation_complex[:, i], [0.5, 0.5, 0.0], atol=1e-12)
    np.testing.assert_allclose(r.participation_complex.sum(axis=0), 1.0, atol=1e-12)


def test_pair_tolerance_is_relative_to_the_modulus_and_inclusive():
    """An eigenvalue with |Im lambda| <= pair_tol max(1, |lambda|) counts as real: listed as its own mode, Im set
    to 0; above that bound it and its conjugate are one mode.  The rotation blocks rot(a, b) have a +- j b."""
    # |Im| = 0.25 = 0.25 * max(1, 0.559): on the bound, real: two modes at -0.5, wn 0.5, zeta 1, no frequency
    r = modal_analysis(_rot(-0.5, 0.25), pair_tol=0.25)
    assert [m.eigenvalue for m in r.modes] == [-0.5, -0.5]
    assert all(m.indices == (i,) and m.frequency_hz == 0.0 and not m.oscillatory for i, m in enumerate(r.modes))
    assert [m.wn for m in r.modes] == [0.5, 0.5] and [m.zeta for m in r.modes] == [1.0, 1.0]
    # |Im| = 0.1 <= 0.1 * |lambda| = 0.2002...: real, although 0.1 exceeds 0.1 / |lambda|
    r = modal_analysis(_rot(-2.0, 0.1), pair_tol=0.1)
    assert [m.eigenvalue for m in r.modes] == [-2.0, -2.0] and [m.indices for m in r.modes] == [(0,), (1,)]
    # |Im| = 0.15 > 0.1 * max(1, 0.52): one pair, although 0.15 is below 0.1 * 2
    r = modal_analysis(_rot(-0.5, 0.15), pair_tol=0.1)
    (m,) = r.modes
    assert m.indices == (0, 1) and m.eigenvalue == pytest.approx(-0.5 + 0.15j, abs=1e-12)
    assert m.frequency_hz == pytest.approx(0.15 / (2 * math.pi), abs=1e-12)


def test_eigenvectors_satisfy_their_definitions():
    """A = [[-1, 2], [0, -3]]: A phi_i = lambda_i phi_i (columns of `right`), psi_i A = lambda_i psi_i (rows of
    `left`), left @ right = I; phi_1 is along (1, 0) and phi_2 along (1, -1), psi_1 along (1, 1), psi_2 along (0, 1)."""
    A = np.array([[-1.0, 2.0], [0.0, -3.0]])
    r = modal_analysis(A)
    lam = np.array([-1.0, -3.0])
    np.testing.assert_allclose(A @ r.right, r.right * lam, atol=1e-12)
    np.testing.assert_allclose(r.left @ A, lam[:, None] * r.left, atol=1e-12)
    np.testing.assert_allclose(r.left @ r.right, np.eye(2), atol=1e-12)
    assert r.right[1, 0] == pytest.approx(0.0, abs=1e-12) and r.right[0, 1] == pytest.approx(-r.right[1, 1], abs=1e-12)
    assert r.left[0, 0] == pytest.approx(r.left[0, 1], abs=1e-12) and r.left[1, 0] == pytest.approx(0.0, abs=1e-12)
    assert abs(r.right[0, 0]) > 0.5 and abs(r.left[1, 1]) > 0.5


def test_the_notebook_view_is_the_modal_table():
    """`ModalResult._repr_html_` is :func:`richdisplay.modal_html` of the result: its title names the count of
    eigenvalues and the states."""
    from smib_analysis.richdisplay import modal_html
    r = modal_analysis(OSC, states=["delta", "omega"])
    html = r._repr_html_()
    assert html == modal_html(r)
    assert "ModalResult: 2 eigenvalues of the states delta, omega" in html


def test_participation_with_a_negative_complex_factor_is_normalised_by_the_magnitudes():
    """x'' + 3 x' + 2 x = 0, lambda = -1, -2.  Companion form: right (1, lambda), left (lambda + 3, 1) / (2 lambda + 3):
    p(-1) = (2, -1), p(-2) = (-1, 2) (each sums to 1); the magnitudes sum to 3, so the reported factors are
    (2/3, 1/3) and (1/3, 2/3)."""
    r = modal_analysis([[0.0, 1.0], [-2.0, -3.0]], states=["delta", "E"])
    np.testing.assert_allclose(r.eigenvalues, [-1.0, -2.0], atol=1e-12)
    np.testing.assert_allclose(r.participation_complex, [[2.0, -1.0], [-1.0, 2.0]], atol=1e-12)
    np.testing.assert_allclose(r.participation, [[2 / 3, 1 / 3], [1 / 3, 2 / 3]], atol=1e-12)
    assert [m.label for m in r.modes] == ["electromechanical", "field"]
    assert [m.dominant_state for m in r.modes] == ["delta", "E"]
