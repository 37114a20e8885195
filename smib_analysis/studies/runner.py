"""Run a study's tasks on an executor, in memory or streamed to a study folder.

A study describes its work as a :class:`Plan`: a list of tasks (parameters only: names,
numbers, parameter dataclasses -- never compiled code), the module-level function that
computes one task, and how a task's result becomes table rows.  :func:`run_plan` runs it
on an :class:`~smib_analysis.executor.Executor`:

* in memory (``out=None``): returns every task's result, in task order; a task computed before
  with the same parameters and controller is read from the persistent cache
  (:func:`smib_analysis.jobcache.cached_map`, namespace ``study.<name>``);
* streamed (``out=FOLDER``): each result becomes one part of a
  :class:`~smib_analysis.studies.store.StudyStore` as it arrives (then dropped), the
  parts already on disk are skipped with ``resume``, and the summary is computed from
  the parts; returns a :class:`StreamedStudy`.

Either way the tasks and their split are fixed by the study's parameters alone (never
by the executor or the number of workers), so the results are the same everywhere.
Before forking local workers the closed loops are compiled once in the parent (the
workers inherit them); a Dask worker compiles each controller once, on its first task
(the kernels are cached per process, :func:`smib_analysis.kernel.kernel_for`).
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field

from .. import bounds
from ..executor import Executor
from ..progress import Progress
from .common import warm
from .store import StudyStore, render_task

__all__ = ["Plan", "StreamedStudy", "run_plan", "check_chunk"]


@dataclass
class Plan:
    """A study's work (see the module docstring).

    Attributes
    ----------
    study : str
        Name, e.g. ``"robustness"``.
    parameters : dict
        What changes the results (JSON-ready; a streamed study's manifest).
    tasks : list
        The tasks, in table order.
    work : callable
        ``work(task) -> result`` (module-level, so that Dask pickles it by reference).
    records : callable
        ``records(task, result) -> list of lists``: the task's rows of the study's table, in
        column order (module-level: a streamed task renders its part in the worker).
    columns : tuple of str
        The table's columns.
    parsers : tuple of callables
        One ``parse(text)`` per column, to read the parts back.
    summarize : callable
        ``summarize(cells) -> dict`` from an iterator over every row's CSV cells (text, in
        column order), read from the parts of a streamed study.
    describe : callable
        ``describe(task) -> str`` (its chunk and parameters, for error messages).
    extra : callable, optional
        ``extra(task, result) -> small JSON-ready data`` kept in the journal (module-level).
    loops : list
        ClosedLoop objects to compile before forking local workers.
    scenarios : int
        Simulations the study runs (for the throughput).
    """

    study: str
    parameters: dict
    tasks: list
    work: object
    records: object
    columns: tuple
    parsers: tuple
    summarize: object
    describe: object = str
    extra: object = None
    loops: list = field(default_factory=list)
    scenarios: int = 0


@dataclass
class StreamedStudy:
    """A study streamed to a folder: its summary (from the parts), parameters and timing.

    Attributes
    ----------
    study : str
    folder : str
        The study folder (``manifest.json``, ``parts.jsonl``, ``parts/``, ``summary.json``).
    parameters : dict
        The study's parameters (the manifest's).
    summary : dict
        Computed from the parts on disk (e.g. ``fraction_stable``, ``area_fraction``).
    timing : dict
        Wall time (s), scenarios per second, tasks computed, skipped (already on disk) and read from the
        persistent cache (in memory: :mod:`smib_analysis.jobcache`), executor.
    """

    study: str
    folder: str
    parameters: dict
    summary: dict
    timing: dict
    _store: StudyStore = field(repr=False, default=None)
    _plan: Plan = field(repr=False, default=None)

    def iter_rows(self):
        """Every row of the study's table as a dict, read part after part (bounded memory)."""
        return self._store.iter_rows(self._plan.parsers)

    def iter_cells(self):
        """Every row of the study's table as its CSV cells (text), part after part (fast, bounded memory)."""
        return self._store.iter_cells()

    def extra(self, task: int):
        """The small data journaled with the part of ``task`` (e.g. a region's equilibrium)."""
        return self._store.extra(task)


def check_chunk(chunk, default: int) -> int:
    """A chunk size (lanes per task) in ``[1, MAX_CHUNK_SIZE]``; ``None`` gives ``default``."""
    return default if chunk is None else bounds.check_count("chunk_size", chunk, "MAX_CHUNK_SIZE")


def _timing(t0, plan, ex, computed, skipped, cached=0) -> dict:
    wall = time.perf_counter() - t0
    sc = plan.scenarios * computed / max(1, len(plan.tasks))
    return {"wall_time_s": wall, "scenarios": int(round(sc)), "scenarios_per_s": sc / wall if wall > 0 else math.inf,
            "tasks": len(plan.tasks), "tasks_computed": computed, "tasks_skipped": skipped, "tasks_cached": cached,
            **ex.describe()}


def run_plan(plan: Plan, ex: Executor, *, out=None, resume: bool = False, quiet: bool = True):
    """Run ``plan`` on ``ex``: ``(results in task order, timing)`` in memory, or a :class:`StreamedStudy`.

    Parameters
    ----------
    out : str or os.PathLike, optional
        Study folder for a streamed run (see :class:`~smib_analysis.fileio.StudyFolder`).
    resume : bool
        Skip the tasks whose part is intact in ``out`` (its parameters must equal this run's).
    quiet : bool
        No progress bar on stderr.
    """
    if resume and out is None:
        from ..errors import SmibInputError
        raise SmibInputError("resume", True, "only with an output folder (out / --out)")
    t0 = time.perf_counter()
    if out is None:
        from ..jobcache import cached_map

        def compute(todo):
            results = [None] * len(todo)
            with ex:
                if ex.forks:
                    warm(plan.loops)
                with Progress(ex.progress_total(todo), _desc(plan, ex), quiet) as prog:
                    for i, res in ex.imap(plan.work, todo, progress=prog, describe=plan.describe):
                        results[i] = res
            return results
        results, computed = cached_map(f"study.{plan.study}", plan.tasks, compute)
        return results, _timing(t0, plan, ex, computed, 0, cached=len(plan.tasks) - computed)
    seeds = [t.seed_identity() if hasattr(t, "seed_identity") else None for t in plan.tasks]
    with StudyStore(out, plan.study, plan.parameters, len(plan.tasks), plan.columns, resume=resume,
                    seeds=seeds) as store:
        done = store.done() if resume else set()
        todo = [k for k in range(len(plan.tasks)) if k not in done]
        if todo:
            with ex:
                if ex.forks:
                    warm(plan.loops)
                tasks = [plan.tasks[k] for k in todo]
                fn = functools.partial(render_task, plan.work, plan.records, plan.extra)
                desc = _desc(plan, ex) + (f", {len(done)} tasks already on disk" if done else "")
                with Progress(ex.progress_total(tasks), desc, quiet) as prog:
                    for j, (text, rows, extra) in ex.imap(fn, tasks, progress=prog, describe=plan.describe):
                        store.write_part(todo[j], text, rows, extra)
        timing = _timing(t0, plan, ex, len(todo), len(done))
        summary = plan.summarize(store.iter_cells())
        store.finish(summary)
    return StreamedStudy(plan.study, store.path, store.parameters, summary, timing, store, plan)


def _desc(plan: Plan, ex: Executor) -> str:
    unit = "tasks" if ex.name == "dask" else "scenarios"
    return f"{plan.study} ({ex.name}, {unit})"
