"""Sub-commands of the ``smib-analysis`` CLI.

Each module named in :data:`COMMAND_MODULES` defines ``register(subparsers)``,
which adds its parser and sets ``func=run``; the options several commands share come
from :mod:`smib_analysis.commands.options`.  Modules import heavy code inside
``run`` so that ``smib-analysis --help`` is fast.
"""

#: module names under smib_analysis.commands, in the order shown by --help
COMMAND_MODULES: tuple[str, ...] = ("list", "simulate", "linear", "powerflow", "verify", "cct", "sweep", "report",
                                     "new_controller", "cache")
