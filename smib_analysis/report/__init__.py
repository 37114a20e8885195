"""The one-command analysis report (``smib-analysis report``).

:func:`build_report` runs the pipeline once (:mod:`smib_analysis.pipeline`), renders the
sections (:mod:`.sections`: tables from :mod:`.tables`, figures from
:mod:`.plots`, the claims ledger from :mod:`.claims`) and writes the folder
atomically (:mod:`.build`).  Options: :class:`ReportConfig` / :func:`load_config`.
Nothing is computed at import.
"""

from .build import DEFAULT_OUT, BuildInfo, build_report
from ..config import ReportConfig, load_config

__all__ = ["build_report", "BuildInfo", "DEFAULT_OUT", "ReportConfig", "load_config"]
