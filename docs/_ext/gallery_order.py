"""The order of the examples gallery: from the first steps to the studies (sphinx-gallery sort key)."""

from __future__ import annotations

__all__ = ["ORDER", "ExampleOrder"]

#: example file names, in the order the gallery shows them; any other file comes after, by name
ORDER = ("plot_control_interop.py", "plot_custom_scenario.py", "plot_custom_controller.py",
         "plot_robustness.py", "plot_cct_comparison.py")


class ExampleOrder:
    """``within_subsection_order`` key: position in :data:`ORDER`, then the file name."""

    def __init__(self, src_dir):
        self.src_dir = src_dir

    def __call__(self, filename: str):
        return (ORDER.index(filename) if filename in ORDER else len(ORDER), filename)
