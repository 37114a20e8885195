"""How the report's simulations are split into worker tasks (smib_analysis.pipeline): one task per generated code."""

from smib_analysis.config import ReportConfig
from smib_analysis.pipeline import Pipeline, _code_key
from smib_analysis.pipeline_jobs import group_jobs


def _jobs():
    p = Pipeline(ReportConfig().resolved(), quiet=True)
    p.parameters()
    return p.jobs() + p.long_jobs()


def test_one_task_per_kernel_so_each_worker_compiles_a_loop_once():
    jobs = _jobs()
    groups = group_jobs(jobs, key=_code_key)
    kernels = [{id(j.spec.build().kernel) for j in g.jobs} for g in groups]
    assert all(len(k) == 1 for k in kernels)  # a task shares one generated code ...
    assert len({k.pop() for k in kernels}) == len(groups)  # ... and no two tasks share one
    assert sum(g.size for g in groups) == len(jobs)


def test_the_paper_laws_are_split_so_both_workers_stay_busy():
    groups = group_jobs(_jobs(), key=_code_key)
    by_law = {}
    for g in groups:
        by_law.setdefault(g.jobs[0].controller, []).append(g.size)
    # the paper's laws: every reading (2 T_r x 3 measurements x 2 limits), measured and oracle read x from the plant
    for law in ("backstepping_like", "backstepping", "immersion_invariance"):
        assert sorted(by_law[law]) == [20, 40]
    assert max(g.size for g in groups) < len(_jobs()) / 3
