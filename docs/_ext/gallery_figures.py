"""sphinx-gallery image scraper for explicit :class:`matplotlib.figure.Figure` objects.

The examples follow the project's rule "explicit Figure/Axes, no pyplot state", so
their figures are not registered with pyplot and sphinx-gallery's built-in
matplotlib scraper does not see them.  This scraper finds every ``Figure`` among an
example's global variables that it has not saved yet, in the order the names were
bound, and saves it into the gallery's image path.
"""

from __future__ import annotations

import weakref

__all__ = ["scrape_figures"]

_SEEN: "weakref.WeakSet" = weakref.WeakSet()


def scrape_figures(block, block_vars, gallery_conf, **kwargs):
    """Save the new explicit figures of one code block; returns their reST (sphinx-gallery scraper API)."""
    from matplotlib.figure import Figure
    from sphinx_gallery.scrapers import figure_rst

    paths = []
    it = block_vars["image_path_iterator"]
    for value in list(block_vars["example_globals"].values()):
        if isinstance(value, Figure) and value not in _SEEN:
            _SEEN.add(value)
            path = next(it)
            value.savefig(path, dpi=90)
            paths.append(path)
    return figure_rst(paths, gallery_conf["src_dir"])
