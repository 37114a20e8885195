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
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

from ..cache.content import VOLATILE, Unknown, content_digest

__all__ = ["RenderedFigure", "render", "table", "content_digest", "DPI", "VOLATILE"]

#: resolution of the report's PNG files (dots per inch)
DPI = 110
_NAMESPACE = "figures"
_SKIP_RC = ("backend", "backend_fallback", "interactive", "webagg.", "savefig.directory")


@dataclass(frozen=True)
class RenderedFigure:
    """A figure as the bytes of its files: ``png`` and ``svg``."""

    png: bytes
    svg: bytes


def _style() -> str:
    import matplotlib

    items = [(k, v) for k, v in sorted(matplotlib.rcParams.items()) if not k.startswith(_SKIP_RC)]
    return hashlib.sha256(repr(items).encode()).hexdigest()


def _draw(fn, args, kwargs) -> RenderedFigure:
    from ..plotting import figure_bytes

    fig = fn(*args, **kwargs)
    return RenderedFigure(figure_bytes(fig, "png", DPI), figure_bytes(fig, "svg", DPI))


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

    lists = [(i, a) for i, a in enumerate(args) if isinstance(a, list)]
    lists += [(k, a) for k, a in kwargs.items() if isinstance(a, list)]
    try:
        key = {"figure": f"{fn.__module__}.{fn.__qualname__}", "args": content_digest(fn, args, kwargs),
               "style": _style(), "dpi": DPI}
    except Unknown:
        return _draw(fn, args, kwargs)
    hit = cache.load(_NAMESPACE, key, versions=("matplotlib", "numpy"))
    if hit is not cache.MISS:
        png, svg, filled = hit
        for (_, a), content in zip(lists, filled):
            a[:] = content
        return RenderedFigure(png, svg)
    out = _draw(fn, args, kwargs)
    cache.store(_NAMESPACE, key, (out.png, out.svg, [list(a) for _, a in lists]), versions=("matplotlib", "numpy"))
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
