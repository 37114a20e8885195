"""The studies of the report (smib_analysis.studies.summary) run on the executor they are given."""

from __future__ import annotations

import pytest

from smib_analysis.errors import SmibInputError


def test_summary_runs_every_study_on_the_executor_it_is_given():
    from smib_analysis.executor import Executor
    from smib_analysis.studies.summary import summary
    ex = Executor("serial")
    res = summary(controllers=["open_loop"], n_draws=2, grid=2, executor=ex)
    assert {k: r.timing["executor"] for k, r in res.items()} == {"cct": "serial", "robustness": "serial",
                                                                    "region": "serial"}
    local = summary(controllers=["open_loop"], n_draws=2, grid=2, workers=2)
    assert res["robustness"].timing["tasks"] == 2 and local["robustness"].timing["executor"] == "processes"
    for k in res:
        assert res[k].to_csv() == local[k].to_csv()
    with pytest.raises(SmibInputError, match="executor"):
        summary(controllers=["open_loop"], executor="threads")
