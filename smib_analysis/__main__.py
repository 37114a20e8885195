"""``python -m smib_analysis``: the same command line as ``smib-analysis`` (see :mod:`smib_analysis.cli`)."""

from .cli import main

raise SystemExit(main())
