"""The readings (smib_analysis.claims.readings): the product's order, keys and labels, the defaults."""

from smib_analysis.claims import Reading, product
from smib_analysis.claims.readings import model_defaults


def test_product_order_and_names():
    rs = product({"tr_reading": ("second", "first"), "measurement": ("measured", "oracle")})
    assert [r.key for r in rs] == ["tr-second_measured_lim-off", "tr-second_oracle_lim-off",
                                   "tr-first_measured_lim-off", "tr-first_oracle_lim-off"]
    assert rs[2].label == "T_r = 0.2 s, measured, no limits"
    assert Reading(lag="printed").key.endswith("_lag-printed")
    assert Reading().as_dict() == model_defaults()
