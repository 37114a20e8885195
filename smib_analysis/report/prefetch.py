"""Figures drawn while the pipeline still runs, as soon as the step that completes their data has run.

Each section of :data:`.sections.PREFETCHED` draws only what one step of
:class:`~smib_analysis.pipeline.Pipeline` and the steps before it compute: after ``sweeps`` the small-signal
section (poles and sweeps), after ``simulations`` Figures 3-6 at the default reading, every reading at a glance
and linear versus nonlinear designs; the later steps (the studies, the claims) never change what they draw.
After that step :class:`Prefetch` forks one process (:class:`~smib_analysis.executor.Background`) that walks
those sections as the document does (:func:`.sections.figure_tasks`, inside :func:`.figcache.planned`: the same
plotting functions, arguments and style, hence the same cache keys and the very bytes the document would draw)
and draws each figure the cache lacks into the cache, one after another, while this process goes on with the
next steps.  The document then reads them from the cache (:mod:`.figcache`) and draws only what is left.

A figure that depends on the claims (the reading closest to the paper's figures) is left to the document.
Before the document starts, :meth:`Prefetch.stop` asks the processes to start no further figure (the document
may draw the one a process is drawing too: the same bytes under the same key, stored atomically), and
:meth:`Prefetch.close` waits for them, or kills them after a failure or an interruption.  Nothing is prefetched
with one worker, with the cache off, or where processes cannot ``fork``: the document then draws every figure,
as before.  Each process draws on one core: the steps' pools hold the others meanwhile, and the serial parts of
the steps (the claims, the tail of a study) are where a core is otherwise idle.
"""

from __future__ import annotations

__all__ = ["Prefetch", "prefetch_figures"]


def prefetch_figures(data, sections, stop=None) -> int:
    """Draw the figures of ``sections`` (of :data:`.sections.SECTIONS`) for ``data`` that the cache lacks into the
    cache; how many were drawn.

    ``stop``: an event (``is_set()``) read before each figure; once set, no further figure is started.
    """
    from . import figcache
    from .sections import figure_tasks
    n = 0
    for task in figure_tasks(data, sections):
        if stop is not None and stop.is_set():
            break
        figcache.draw_tasks([task])
        n += 1
    return n


class Prefetch:
    """The background drawing of the figures of :data:`.sections.PREFETCHED` (see the module docstring).

    Parameters
    ----------
    workers : int
        The build's worker processes; with one, nothing is prefetched.
    """

    def __init__(self, workers: int):
        from .. import cache
        from ..executor import Background
        self.active = workers > 1 and cache.enabled() and Background.possible()
        self._procs: list = []
        self._stop = None

    def after_step(self, step: str, data) -> None:
        """The pipeline's hook (:meth:`Pipeline.run` ``after``): draws the sections ``step`` completes."""
        from .sections import PREFETCHED
        if not self.active or step not in PREFETCHED:
            return
        import multiprocessing

        from ..executor import Background
        try:
            if self._stop is None:
                self._stop = multiprocessing.get_context("fork").Event()
            self._procs.append(Background(prefetch_figures, data, PREFETCHED[step], self._stop))
        except OSError:  # no process or semaphore to be had (a limit of the machine): the document draws them
            self.active = False

    def stop(self) -> None:
        """Ask the processes to start no further figure (the one each is drawing is finished and stored)."""
        if self._stop is not None:
            self._stop.set()

    def close(self, ok: bool = True) -> None:
        """Wait for the processes (``ok``: after :meth:`stop`, at most the figure each is drawing) or kill them
        (after a failure or an interruption)."""
        procs, self._procs = self._procs, []
        for proc in procs:
            if ok:
                proc.join()
            else:
                proc.stop()
