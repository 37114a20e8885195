"""The report's figures, rendered once per content: PNG and SVG bytes cached under the hash of what they draw.

:func:`render` calls a plotting function of :mod:`.plots` or :mod:`.study_plots` only when the
persistent cache (:mod:`smib_analysis.cache`, namespace ``figures``) has no entry for the key

* the function (module and qualified name),
* :func:`~smib_analysis.cache.content.content_digest` of the function and its arguments: every
  number, string and array of the results it is given (wall-clock fields left out: they are never
  drawn),
* the style: every Matplotlib ``rcParams`` value that can change a drawing (the backend names
  excluded), the resolution (dpi) and Matplotlib's and NumPy's versions,
* and, as for every cache entry, the fingerprint of the package's source tree (editing any
  plotting code starts fresh entries).

A list argument the function fills (the clipped-curve notes of :func:`.plots.fig_states`) is stored
with the bytes and filled the same way on a hit.  An argument of a type the digest does not know
is never guessed at: the figure is then drawn and rendered without the cache.  A hit gives the very
bytes a drawing gives (:func:`smib_analysis.plotting.figure_bytes`: no date, no software stamp, SVG
ids salted with a constant), so a warm build writes the files a cold one writes.

:func:`table` does the same for a table whose cells are printed from symbolic records (the errata:
SymPy's printers and the MathML of every expression), keyed by the pickled bytes of the records
(a SymPy expression has no content digest; equal pickles are equal records, and unequal pickles of
equal records only miss).

Drawing on several cores (:func:`planned`, :func:`draw_planned`): a first pass of the document collects the
figures the cache lacks (each :func:`render` of a miss returns an empty placeholder), a pool of forked
worker processes draws them (each figure wholly in one worker: the same function, arguments and style,
so the same bytes as a drawing in this process), and a second pass reads every figure from the plan's
results.  Every figure is drawn once, cache on or off.
"""

from __future__ import annotations

import contextlib
import hashlib
from dataclasses import dataclass, field

from ..cache.content import VOLATILE, Unknown, content_digest

__all__ = ["RenderedFigure", "render", "table", "content_digest", "DPI", "VOLATILE", "Plan", "planned", "draw_planned",
           "draw_tasks"]

#: resolution of the report's PNG files (dots per inch)
DPI = 110
_NAMESPACE = "figures"
#: the libraries whose versions key a figure's cache entry
_VERSIONS = ("matplotlib", "numpy")
_SKIP_RC = ("backend", "backend_fallback", "interactive", "webagg.", "savefig.directory")


@dataclass(frozen=True)
class RenderedFigure:
    """A figure as the bytes of its files: ``png`` and ``svg``."""

    png: bytes
    svg: bytes


@dataclass
class Plan:
    """The figures of one document pass (:func:`planned`).

    ``collect``: the pass collects the misses (``tasks``: ``(memo key, cache key, fn, args, kwargs)``)
    and returns placeholders for them; ``done``: memo key -> ``(png, svg, filled lists)`` of every
    figure drawn or read so far; ``placeholders``: how many placeholders the pass returned (an
    uncacheable figure is one too, drawn by the second pass).
    """

    collect: bool = True
    tasks: list = field(default_factory=list)
    done: dict = field(default_factory=dict)
    placeholders: int = 0


_PLAN: list = []  # the plan of the pass in progress (at most one)
_PLACEHOLDER = RenderedFigure(b"", b"")


@contextlib.contextmanager
def planned(plan: Plan):
    """Within the block every :func:`render` goes through ``plan`` (see the module notes)."""
    _PLAN.append(plan)
    try:
        yield plan
    finally:
        _PLAN.remove(plan)


def _draw_task(task) -> tuple:
    """``(png, svg, filled lists)`` of one planned figure (in a worker)."""
    _, _, fn, args, kwargs = task
    out = _draw(fn, args, kwargs)
    return out.png, out.svg, [list(a) for a in _lists(args, kwargs)]


def draw_tasks(tasks, workers: int = 1) -> list:
    """Draw planned figure tasks (:attr:`Plan.tasks`) on up to ``workers`` forked processes (1: in this one) and
    store each in the cache; their results ``(png, svg, filled lists)``, in order."""
    import multiprocessing

    from .. import cache
    from ..executor import parallel_map

    if "fork" not in multiprocessing.get_all_start_methods():
        workers = 1  # a figure's arguments (lambdas among them) reach a worker only by fork
    results = parallel_map(_draw_task, tasks, workers=workers)
    for task, got in zip(tasks, results):
        cache.store(_NAMESPACE, task[1], got, versions=_VERSIONS)
    return results


def draw_planned(plan: Plan, workers: int) -> None:
    """Draw the figures ``plan`` collected on up to ``workers`` forked processes; store them (cache and plan)."""
    tasks, plan.tasks = plan.tasks, []
    for task, got in zip(tasks, draw_tasks(tasks, workers)):
        plan.done[task[0]] = got


def _lists(args, kwargs) -> list:
    return [a for a in args if isinstance(a, list)] + [a for a in kwargs.values() if isinstance(a, list)]


def _style() -> str:
    import matplotlib

    items = [(k, v) for k, v in sorted(matplotlib.rcParams.items()) if not k.startswith(_SKIP_RC)]
    return hashlib.sha256(repr(items).encode()).hexdigest()


def _draw(fn, args, kwargs) -> RenderedFigure:
    from ..plotting import figure_formats

    drawn = figure_formats(fn(*args, **kwargs), DPI)
    return RenderedFigure(drawn["png"], drawn["svg"])


def render(fn, *args, **kwargs) -> RenderedFigure:
    """``fn(*args, **kwargs)`` (a function returning a Matplotlib ``Figure``) as PNG and SVG bytes, cached.

    Parameters
    ----------
    fn : callable
        A plotting function of the report (it must not draw anything but what its arguments hold).
    *args, **kwargs
        Its arguments; a list among them that ``fn`` fills is filled on a cache hit too.

    Returns
    -------
    RenderedFigure
    """
    from .. import cache

    lists = _lists(args, kwargs)
    plan = _PLAN[-1] if _PLAN else None
    try:
        key = {"figure": f"{fn.__module__}.{fn.__qualname__}", "args": content_digest(fn, args, kwargs),
               "style": _style(), "dpi": DPI}
    except Unknown:
        if plan is not None and plan.collect:
            plan.placeholders += 1  # drawn by the second pass, in this process
            return _PLACEHOLDER
        return _draw(fn, args, kwargs)
    memo = tuple(sorted(key.items()))
    hit = plan.done.get(memo, cache.MISS) if plan is not None else cache.MISS
    if hit is cache.MISS:
        hit = cache.load(_NAMESPACE, key, versions=_VERSIONS)
    if hit is not cache.MISS:
        png, svg, filled = hit
        if plan is not None:
            plan.done[memo] = hit
        for a, content in zip(lists, filled):
            a[:] = content
        return RenderedFigure(png, svg)
    if plan is not None and plan.collect:
        if all(t[0] != memo for t in plan.tasks):
            plan.tasks.append((memo, key, fn, args, kwargs))
        plan.placeholders += 1
        return _PLACEHOLDER
    out = _draw(fn, args, kwargs)
    got = (out.png, out.svg, [list(a) for a in lists])
    if plan is not None:
        plan.done[memo] = got
    cache.store(_NAMESPACE, key, got, versions=_VERSIONS)
    return out


def table(fn, *args):
    """``fn(*args)`` (a picklable table, e.g. :func:`.tables.errata_table`), cached under its arguments' pickle.

    Computed (and not kept) when an argument does not pickle.
    """
    import pickle

    from .. import cache

    try:
        digest = hashlib.sha256(pickle.dumps(args, protocol=4)).hexdigest()
    except (pickle.PicklingError, TypeError, AttributeError):
        return fn(*args)
    key = {"table": f"{fn.__module__}.{fn.__qualname__}", "args": digest}
    return cache.get_or_compute("tables", key, lambda: fn(*args))
