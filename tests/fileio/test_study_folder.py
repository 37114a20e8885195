"""The study-folder guard (smib_analysis.fileio.study_folder): parts are written only into a folder the package
marked."""

from __future__ import annotations

import pytest

from smib_analysis.cli import main as cli_main
from smib_analysis.errors import SmibInputError
from smib_analysis.fileio import STUDY_MARKER
from smib_analysis.studies import robustness as R
from tests.helpers import tree_bytes


# ------------------------------------------------------------------ the folder guard
def test_study_folder_guard(tmp_path, capsys, monkeypatch):
    run = ["sweep", "--n", "2", "--controller", "open_loop", "--quiet", "--executor", "serial", "--out"]
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    assert cli_main(run + [str(mine)]) == 2
    assert cli_main(run + [str(mine), "--resume"]) == 2  # no marker: not ours
    assert tree_bytes(mine) == {"notes.txt": b"keep"}
    assert cli_main(run + [str(tmp_path / "new"), "--resume"]) == 2 and not (tmp_path / "new").exists()
    (tmp_path / "file").write_text("x")
    assert cli_main(run + [str(tmp_path / "file")]) == 2
    monkeypatch.chdir(tmp_path)
    assert cli_main(run + ["."]) == 2
    errs = capsys.readouterr().err.strip().splitlines()
    assert len(errs) == 5 and all(e.startswith("smib-analysis: error: --out = ") for e in errs)
    assert "--force" not in " ".join(errs)
    assert cli_main(run + [str(tmp_path / "empty")]) == 0  # a new folder is created and marked
    assert (tmp_path / "empty" / STUDY_MARKER).is_file()
    assert cli_main(run + [str(tmp_path / "empty")]) == 2  # it now holds a study: --resume or another folder
    with pytest.raises(SmibInputError, match="resume"):
        R.robustness_study(["open_loop"], n=2, resume=True)  # resume needs an output folder
