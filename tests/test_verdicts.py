"""The verdict framework and the readings: cells on every variant, 'depends on <axes>', coverage, the product
of the readings, the closest reading, the settling band's absolute floor."""

import math

import numpy as np
import pytest

from smib_analysis.claims import Claim, MissingEvidence, Reading, closest_reading, evaluate_claims, product
from smib_analysis.claims import criteria as K
from smib_analysis.claims.evidence import settle_time
from smib_analysis.claims.readings import AXIS_ORDER, model_defaults
from smib_analysis.claims.verdicts import NOT_MEASURABLE, dependence
from smib_analysis.config import ReportConfig

VARIANTS = {r.key: r for r in product({"tr_reading": ("second", "first"), "measurement": ("measured", "nominal",
                                                                                          "oracle"),
                                       "limits": ("off", "on")})}


def _claim(fn, key="c"):
    return Claim(key, "src", "quote", "criterion", fn)


def _judge(fn, variants=VARIANTS):
    ev = {k: {"r": r} for k, r in variants.items()}
    return evaluate_claims(ev, variants, claims=[_claim(fn)])[0]


def test_uniform_outcome_is_supported_or_not():
    assert _judge(lambda ev: ("t", True)).verdict == "supported"
    assert _judge(lambda ev: ("t", False)).verdict == "not supported"
    assert _judge(lambda ev: ("t", NOT_MEASURABLE)).verdict == "not measurable"


def test_depends_names_the_single_axis_that_decides():
    r = _judge(lambda ev: ("t", ev["r"].tr_reading == "first"))
    assert r.verdict == "depends on T_r reading" and r.depends_on == ("tr_reading",)
    assert dict(r.by_reading) == {("second",): "fails", ("first",): "holds"}


def test_depends_names_an_interaction_of_two_axes():
    r = _judge(lambda ev: ("t", not (ev["r"].tr_reading == "second" and ev["r"].measurement == "measured")))
    assert r.depends_on == ("tr_reading", "measurement")
    assert r.verdict == "depends on T_r reading and measurement model"
    assert dict(r.by_reading)[("second", "measured")] == "fails"
    assert sum(o == "holds" for _, o in r.by_reading) == 5


def test_smallest_set_of_axes_is_found():
    outcomes = {k: ("holds" if r.limits == "off" else "fails") for k, r in VARIANTS.items()}
    assert dependence(outcomes, VARIANTS) == ("limits",)
    assert dependence({k: "holds" for k in VARIANTS}, VARIANTS) == ()


def test_a_variant_without_evidence_is_a_not_evaluated_cell():
    def check(ev):
        if ev["r"].limits == "on":
            raise MissingEvidence("no CCT with limits")
        return "t", True
    r = _judge(check)
    assert r.verdict == "supported where evaluated" and r.coverage == (6, 12)
    assert len(r.cells) == 12 and sum(c.outcome == "not evaluated" for c in r.cells.values()) == 6
    assert all("no CCT with limits" in c.text for c in r.cells.values() if c.outcome == "not evaluated")

    def never(ev):
        raise MissingEvidence("nothing")
    assert _judge(never).verdict == "not evaluated"


def test_not_evaluated_cells_do_not_make_a_dependence():
    def check(ev):
        if ev["r"].measurement == "oracle":
            raise MissingEvidence("x")
        return "t", ev["r"].limits == "off"
    r = _judge(check)
    assert r.depends_on == ("limits",)
    assert r.coverage == (8, 12)


def test_the_verdict_matrix_covers_every_variant():
    from smib_analysis.report.tables import verdict_matrix

    claims = [_claim(lambda ev: ("t", ev["r"].limits == "off"), "a"), _claim(lambda ev: ("t", True), "b")]
    res = evaluate_claims({k: {"r": r} for k, r in VARIANTS.items()}, VARIANTS, claims=claims)
    t = verdict_matrix(res, VARIANTS)
    assert len(t.columns) == len(VARIANTS) + 5 and len(t.rows) == 2      # claim, kind, quote, cells, verdict, criterion
    for v, r in VARIANTS.items():
        col = t.column(r.short)
        assert col == ["✓" if r.limits == "off" else "✗", "✓"]


def test_product_order_and_names():
    rs = product({"tr_reading": ("second", "first"), "measurement": ("measured", "oracle")})
    assert [r.key for r in rs] == ["tr-second_measured_lim-off", "tr-second_oracle_lim-off",
                                   "tr-first_measured_lim-off", "tr-first_oracle_lim-off"]
    assert rs[2].label == "T_r = 0.2 s, measured, no limits"
    assert Reading(lag="printed").key.endswith("_lag-printed")
    assert Reading().as_dict() == model_defaults()


def test_config_readings_default_and_extra_axes():
    cfg = ReportConfig()
    rs = cfg.readings()
    assert len(rs) == 2 * 3 * 2 and rs[0] == Reading()
    assert len({r.key for r in rs}) == len(rs)
    more = ReportConfig(compare_lag="all", compare_tr_readings=[], limits="off").readings()
    assert len(more) == 3 * 2 and {r.lag for r in more} == {"corrected", "printed"}
    first = ReportConfig(tr_reading="first").readings()
    assert first[0].tr_reading == "first" and {r.tr_reading for r in first} == {"first", "second"}
    assert set(AXIS_ORDER) == set(cfg.axis_values())


@pytest.mark.parametrize("data", [{"compare_tr_readings": ["third"]}, {"lag": "sideways"},
                                  {"compare_convention": "tcr_magnitudes"}, {"figure_horizon": 2.0},
                                  {"figure_horizon": 12.0}, {"compare_e_dynamics": ["network", "network"]}])
def test_bad_reading_options_raise_input_error(data):
    from smib_analysis import SmibInputError
    from smib_analysis.config import config_from_dict
    with pytest.raises(SmibInputError):
        config_from_dict(data)


def test_closest_reading_is_decided_by_the_figure_claims():
    def fig(ev):
        r = ev["r"]
        return "t", r.tr_reading == "first" and r.measurement == "measured"
    res = evaluate_claims({k: {"r": r} for k, r in VARIANTS.items()}, VARIANTS,
                          claims=[_claim(fig, "case1_return"), _claim(lambda ev: ("t", True), "other")])
    c = closest_reading(res, VARIANTS)
    assert VARIANTS[c.variant] == Reading(tr_reading="first")
    # a variant with limits is never a candidate, even if it scores more
    res = evaluate_claims({k: {"r": r} for k, r in VARIANTS.items()}, VARIANTS,
                          claims=[_claim(lambda ev: ("t", ev["r"].limits == "on"), "case1_return")])
    c = closest_reading(res, VARIANTS)
    assert VARIANTS[c.variant].limits == "off" and c.variant == next(iter(VARIANTS))  # tie -> the default


def test_settling_floor_keeps_round_off_from_deciding():
    t = np.arange(0.0, 5.0 + 1e-9, 0.01)
    rng = np.random.default_rng(0)
    y = 0.99 + 1e-12 * rng.standard_normal(t.size)        # V_t regulated exactly: round-off only
    assert settle_time(t, y, 0.99, 0.5, 5.0, floor=K.TOL_FINAL) == 0.0
    assert math.isinf(settle_time(t, y, 0.99, 0.5, 5.0, floor=0.0))  # without the floor: judged on noise
    # a real decay exp(-(t - 0.5)) of amplitude 0.5: settles into max(2 % A, floor) = 0.01 at ln(50)
    z = np.where(t < 0.5, 0.0, 0.5 * np.exp(-(t - 0.5)))
    assert settle_time(t, z, 0.0, 0.5, 5.0, floor=K.TOL_FINAL) == pytest.approx(math.log(50), abs=2e-3)
    # not settled within the window
    assert math.isinf(settle_time(t, z, 0.0, 0.5, 3.0, floor=1e-6))
    # a run that stopped before the horizon never settles
    assert math.isinf(settle_time(t, z, 0.0, 0.5, 5.0, floor=K.TOL_FINAL, stopped=True))


def test_ties_and_better():
    assert K.tie(5.054627435, 5.054627399) and not K.better(5.054627399, 5.054627435)
    assert K.better(1.0, 1.0 / (1 - 2 * K.TIE_REL)) and not K.better(1.0, 1.005)
    assert K.better(3.0, math.inf) and not K.better(math.inf, math.inf) and not K.better(math.inf, 3.0)


def test_bottom_line_says_what_holds_what_fails_and_the_first_finding():
    from smib_analysis.report.verdicts import bottom_line

    claims = [Claim("ok", "Sec. 1", "it is fine", "c", lambda ev: ("fine", True), kind="structural"),
              Claim("lim", "Thm. 3", "x tends to x_e", "c",
                    lambda ev: ("stopped at 1.3 s", ev["r"].measurement != "measured"), kind="asymptotic"),
              Claim("rec", "Sec. 4", "like I&I", "c", lambda ev: ("t", False), kind="comparative",
                    reconstruction=True)]
    res = evaluate_claims({k: {"r": r} for k, r in VARIANTS.items()}, VARIANTS, claims=claims,
                          default=next(iter(VARIANTS)))
    text = bottom_line(res)
    assert text.startswith("Bottom line: of the 2 claims on what the paper itself gives, 1 hold under every "
                           "reading (ok), 1 hold or fail with the reading (lim fails under measured)")
    assert "I&I law of [15] (not printed in the paper, so never a verdict on that law): not supported: 1" in text
    assert ("The one finding to know first: 'x tends to x_e' (lim, Thm. 3) has the verdict 'depends on measurement "
            "model': it fails under measured") in text
    assert "At the default reading: stopped at 1.3 s" in text
