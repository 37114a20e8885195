"""The build lock beside a report folder (smib_analysis.fileio.lock): a second build fails fast, the lock goes
with the first."""

import os
import time

import pytest

from smib_analysis.errors import SmibInputError
from smib_analysis.fileio import ReportFolder
from smib_analysis.report import build as B


def test_second_concurrent_build_fails_fast(tmp_path, fake_build):
    with ReportFolder(tmp_path / "rep"):
        t0 = time.perf_counter()
        with pytest.raises(SmibInputError, match="another smib-analysis report holds"):
            B.build_report(None, tmp_path / "rep", quiet=True)
        assert fake_build["computed"] == 0  # refused before any computation
        assert time.perf_counter() - t0 < 1.0
    B.build_report(None, tmp_path / "rep", quiet=True)  # the lock is released with the first
    assert sorted(os.listdir(tmp_path)) == ["rep"]  # and its lock file removed
