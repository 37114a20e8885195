"""The study-folder guard: the streamed parts of a study are written only into a folder the package marked.

A study folder is written only if new or empty (it is then created and marked with
:data:`STUDY_MARKER`: format, version, build identifier and a random study identifier),
or -- to resume -- if it carries that marker with a study identifier.  The identifier is
written into every file the study writes (manifest, journal header, part headers), so
that a marker copied beside a user's files proves nothing about them
(:class:`smib_analysis.studies.store.StudyStore` checks each file it would replace
against it, before any work).  Nothing in a study folder is ever deleted; the lock
``.NAME.lock`` and the protected folders are a report's (:mod:`.report_folder`).
"""

from __future__ import annotations

import json
import os
import re

from .files import atomic_write, file_kind
from .provenance import new_nonce, read_json
from .report_folder import ReportFolder, protected

__all__ = ["STUDY_MARKER", "StudyFolder", "read_study_marker"]

#: name of the marker file of a study folder (:class:`StudyFolder`)
STUDY_MARKER = ".smib-study"
_STUDY_FORMAT = "smib-analysis study"
_ID = re.compile(r"[0-9a-f]{16}\Z")


def read_study_marker(folder) -> dict | None:
    """The :data:`STUDY_MARKER` of ``folder`` as a dict (``format``, ``version``, ``study_id``), or ``None``.

    ``None`` when absent or invalid; a marker of the previous format (no ``study_id``) is
    returned as it is (resuming it is refused: it proves nothing about the folder's files).
    """
    data = read_json(os.path.join(os.fspath(folder), STUDY_MARKER))
    return data if isinstance(data, dict) and data.get("format") == _STUDY_FORMAT else None


class StudyFolder(ReportFolder):
    """The guard of a streamed study's output folder: ``with StudyFolder(out, resume=False) as sf: ...``.

    The package writes into a folder only if it does not exist or is empty (it is then
    created and marked with :data:`STUDY_MARKER`), or -- with ``resume`` -- if it carries
    that marker with a study identifier (:attr:`study_id`).  ``resume`` requires the marker:
    a new, empty or unmarked folder is refused, and so is a marked folder without ``resume``
    (it holds a study: continue it or choose another folder).  Never the current directory,
    its parents, the home folder or ``/``.  Nothing in the folder is deleted.  A lock file
    ``.NAME.lock`` beside it makes a second concurrent run into the same folder fail at once.

    Parameters
    ----------
    out : str or os.PathLike
        The folder.
    resume : bool
        Continue the study in a marked folder.
    what : str
        How error messages name the folder (the CLI option).
    """

    def __init__(self, out, *, resume: bool = False, what: str = "out"):
        super().__init__(out, what=what)
        self.resume = bool(resume)
        self.study_id = None

    def __enter__(self) -> "StudyFolder":
        if self.target in protected():
            self._refuse(f"a folder other than the current directory, its parents, the home folder and / "
                         f"(it is {self.target!r})")
        super().__enter__()
        try:
            if not os.path.isdir(self.target):
                os.mkdir(self.target)
            marker = read_study_marker(self.target)
            if marker is None:
                from .. import __version__
                marker = {"format": _STUDY_FORMAT, "version": __version__, "build": self.build,
                          "study_id": new_nonce()}
                atomic_write(os.path.join(self.target, STUDY_MARKER), json.dumps(marker) + "\n",
                             what="study marker", fsync=False)
            self.study_id = marker["study_id"]
        except OSError as exc:
            self._unlock()
            self._refuse(f"a folder that can be created and written ({exc.strerror})")
        except BaseException:
            self._unlock()
            raise
        return self

    def _leftovers(self):  # a study folder has no temporary siblings
        return [], []

    def _restore_set_aside(self, ours) -> None:
        return None

    def _judge(self) -> None:
        exists = os.path.lexists(self.target)
        kind = file_kind(os.lstat(self.target).st_mode) if exists else "new"
        if kind not in ("new", "folder"):
            self._refuse(f"a folder (it is a {kind}; it is not replaced)")
        marker = read_study_marker(self.target) if kind == "folder" else None
        marked = marker is not None
        if self.resume and not marked:
            state = "does not exist" if kind == "new" else f"has no {STUDY_MARKER} marker"
            self._refuse(f"with --resume, a study folder this package wrote (it {state})")
        if marked and not self.resume:
            self._refuse("a new or empty folder (it holds a study: --resume continues it, or choose another folder)")
        if marked and not (isinstance(marker.get("study_id"), str) and _ID.match(marker["study_id"])):
            self._refuse(f"with --resume, a study folder of this version (its {STUDY_MARKER} marker has no study "
                         "identifier, so nothing proves which files in it the package wrote; start a new folder)")
        if kind == "folder" and not marked and os.listdir(self.target):
            self._refuse(f"a new or empty folder (it holds {len(os.listdir(self.target))} entries and no "
                         f"{STUDY_MARKER} marker; nothing in it is replaced)")
