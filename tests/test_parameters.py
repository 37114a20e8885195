"""Parameters, derived quantities and the equilibrium."""

import math

import pytest

from smib_analysis import PlantParameters, SmibInputError, TR_READINGS


def test_paper_defaults_and_derived_quantities():
    p = PlantParameters()
    assert p.omega_s == pytest.approx(2 * math.pi * 60)
    assert p.M == pytest.approx(10 / (2 * math.pi * 60))
    assert p.X_dS_prime == pytest.approx(0.5) and p.X_dS == pytest.approx(1.4)
    assert p.a == pytest.approx(1.4 / (0.5 * 4))
    assert p.b == pytest.approx(0.9 / (0.5 * 4))


def test_both_tr_readings_available():
    assert PlantParameters.paper("first").T_r == 0.2
    assert PlantParameters.paper("second").T_r == 0.02
    assert set(TR_READINGS) == {"first", "second"}
    assert PlantParameters.paper("first").tr_reading == "first"


def test_equilibrium_terminal_voltage_matches_hand_phasor():
    # independent hand computation of the SVC-bus voltage: a voltage divider on X1 + X2
    p = PlantParameters()
    eq = p.equilibrium()
    E0 = 1.0 * 0.5 / math.sin(0.4964)
    re = (E0 * 0.2 * math.cos(0.4964) + 0.3) / 0.5
    im = E0 * 0.2 * math.sin(0.4964) / 0.5
    assert eq.E == pytest.approx(E0)
    assert eq.V_t == pytest.approx(math.hypot(re, im), rel=1e-12)


@pytest.mark.parametrize("field, value", [
    ("H", 0.0), ("H", -1.0), ("X_d_prime", -0.2), ("X_L", 0.0), ("T_d0", 0.0),
    ("delta_e", 0.0), ("delta_e", 1.6), ("P_m", 0.0), ("D", -0.1), ("X_d", 0.1),
    ("V_inf", float("nan")), ("T_r", float("inf")), ("H", "5"),
])
def test_bad_parameter_raises_named_error(field, value):
    with pytest.raises(SmibInputError) as err:
        PlantParameters(**{field: value})
    assert field in str(err.value)
