"""
Robustness study on a SLURM cluster (dask-jobqueue)
===================================================

Not run by the documentation build (it needs a SLURM cluster): a template to copy.
``dask_jobqueue.SLURMCluster`` submits batch jobs that each start Dask workers; the
study's tasks (chunks of draws, parameters only) run on them, and every finished task
is written at once as one CSV part of the study folder, so the study can be resumed
with ``resume=True`` (or ``--resume``) after the allocation ends.

Install on the login node and the compute nodes (a shared environment)::

    pip install "smib-analysis[dask]" dask-jobqueue

Run from the login node (or a small job of its own)::

    python examples/slurm_robustness.py /scratch/$USER/robustness-1e6

The same with the command line, on a scheduler started by the cluster object below or
by ``dask scheduler``::

    smib-analysis sweep --study robustness --n 1000000 --seed 1 --executor dask \\
        --scheduler tcp://HOST:8786 --out /scratch/$USER/robustness-1e6 [--resume]

The work of every Dask script must stay under ``if __name__ == "__main__":``.
"""

import sys

from smib_analysis.executor import Executor
from smib_analysis.studies.robustness import robustness_study


def main(out: str) -> None:
    from dask_jobqueue import SLURMCluster

    # one job = 8 worker processes of 1 thread (the tasks hold the GIL), 16 GB; adapt to your partition
    cluster = SLURMCluster(cores=8, processes=8, memory="16GB", walltime="02:00:00", queue="normal",
                           job_extra_directives=["--output=dask-worker-%j.out"])
    cluster.adapt(minimum_jobs=1, maximum_jobs=20)  # 8 to 160 workers while tasks wait
    try:
        ex = Executor("dask", scheduler=cluster.scheduler_address)
        from smib_analysis.fileio import read_study_marker
        resume = read_study_marker(out) is not None  # continue a study this package started there
        study = robustness_study(None, n=1_000_000, seed=1, executor=ex, out=out, resume=resume, quiet=False)
        print(study.summary["fraction_stable"])
        print(study.timing)
    finally:
        cluster.close()


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "robustness-study")
