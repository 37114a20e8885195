"""The command line the benchmarks time: the installed ``smib-analysis`` script beside the interpreter, else
``python -m smib_analysis.cli`` (a checkout run with ``PYTHONPATH``, where no script is installed)."""

import sys
from pathlib import Path


def cli() -> list[str]:
    """The ``smib-analysis`` command as an argument list for :func:`subprocess.run`."""
    script = Path(sys.executable).with_name("smib-analysis")
    return [str(script)] if script.exists() else [sys.executable, "-m", "smib_analysis.cli"]
