"""Figures drawn while the pipeline still runs: the figures whose data the simulations step completes.

After the ``simulations`` step of :class:`~smib_analysis.pipeline.Pipeline` the figures of the sections
:data:`.sections.AFTER_SIMULATIONS` (small-signal analysis: poles and sweeps; Figures 3-6 at the default reading; every reading at
a glance; linear versus nonlinear designs) have all their data: the later steps (the studies and the claims)
never change what they draw.  :class:`Prefetch` then forks one process
(:class:`~smib_analysis.executor.Background`) that walks those sections as the document does, inside
:func:`.figcache.planned` (so the same plotting functions, arguments and style, hence the same cache keys, and
the very bytes the document would draw), and draws each figure the cache lacks into the cache, one after another,
while this process computes the studies and the claims.  The document then reads them from the cache
(:mod:`.figcache`) and draws only what is left.

A figure that depends on the claims (the reading closest to the paper's figures) is not known yet and is left
to the document.  Before the document starts, :meth:`Prefetch.stop` asks the process to stop after the figure it
is drawing (the document may draw that one too: the same bytes under the same key, stored atomically), and
:meth:`Prefetch.close` waits for it, or kills it after a failure or an interruption.  Nothing is prefetched with
one worker, with the cache off, or where processes cannot ``fork``: the document then draws every figure, as
before.  The background process draws on one core: the studies' pool holds the others meanwhile, and the
wait for the claims is where a core is otherwise idle.
"""

from __future__ import annotations

__all__ = ["Prefetch", "prefetch_figures", "AFTER_STEP"]

#: the step after which the figures of :data:`.sections.AFTER_SIMULATIONS` have their data (one of
#: :data:`smib_analysis.pipeline.STEPS`)
AFTER_STEP = "simulations"


def prefetch_figures(data, stop=None) -> int:
    """Draw the figures of :data:`.sections.AFTER_SIMULATIONS` for ``data`` that the cache lacks into the cache;
    how many were drawn.

    ``stop``: an event (``is_set()``) read before each figure; once set, no further figure is started.
    """
    from . import figcache
    from .sections import AFTER_SIMULATIONS, figure_tasks
    n = 0
    for task in figure_tasks(data, AFTER_SIMULATIONS):
        if stop is not None and stop.is_set():
            break
        figcache.draw_tasks([task])
        n += 1
    return n


class Prefetch:
    """The background drawing of the figures of :data:`.sections.AFTER_SIMULATIONS` (see the module docstring).

    Parameters
    ----------
    workers : int
        The build's worker processes; with one, nothing is prefetched.
    """

    def __init__(self, workers: int):
        from .. import cache
        from ..executor import Background
        self.active = workers > 1 and cache.enabled() and Background.possible()
        self._proc = self._stop = None

    def after_step(self, step: str, data) -> None:
        """The pipeline's hook (:meth:`Pipeline.run` ``after``): starts the drawing after :data:`AFTER_STEP`."""
        if step != AFTER_STEP or not self.active or self._proc is not None:
            return
        import multiprocessing

        from ..executor import Background
        self._stop = multiprocessing.get_context("fork").Event()
        self._proc = Background(prefetch_figures, data, self._stop)

    def stop(self) -> None:
        """Ask the process to start no further figure (the one it is drawing is finished and stored)."""
        if self._stop is not None:
            self._stop.set()

    def close(self, ok: bool = True) -> None:
        """Wait for the process (``ok``: after :meth:`stop`, at most the figure it is drawing) or kill it (after
        a failure or an interruption)."""
        if self._proc is None:
            return
        proc, self._proc = self._proc, None
        if ok:
            proc.join()
        else:
            proc.stop()
