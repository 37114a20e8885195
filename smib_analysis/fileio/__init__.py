"""Safe file input and output: every path a user gives is read or written here, and nowhere else.

The package deletes or replaces only what it can prove it wrote.  One module per idea:

* :mod:`.files` -- output files replaced atomically (:func:`atomic_write`, :func:`check_output`),
  bounded UTF-8 input files (:func:`read_text`), journal lines (:func:`append_line`), and
  :func:`check_distinct`: an output is never an input or another output;
* :mod:`.provenance` -- records of what the package wrote (each file's SHA-256) and the
  check that a folder holds nothing else;
* :mod:`.report_folder` -- :class:`ReportFolder`, the guard of a report build (marker
  :data:`MARKER`), :func:`replace_folder`;
* :mod:`.study_folder` -- :class:`StudyFolder`, the guard of a streamed study (marker
  :data:`STUDY_MARKER`);
* :mod:`.lock` -- the build lock ``.NAME.lock`` beside either (it carries its own marker);
* :mod:`.modules` -- :func:`~.modules.import_file`, a Python file imported as a module (generated code,
  a user's controller file).

Every name of the former single module ``smib_analysis.fileio`` is importable from here.
"""

from __future__ import annotations

import tempfile  # noqa: F401 - kept importable as fileio.tempfile

from .files import append_line, atomic_write, check_distinct, check_output, file_kind, read_text
from .report_folder import (ASIDE_MARKER, MARKER, TEMP_MARKER, VOLATILE_MARKER, ReportFolder, read_marker,
                            replace_folder, write_marker)
from .study_folder import STUDY_MARKER, StudyFolder, read_study_marker

__all__ = ["atomic_write", "check_output", "check_distinct", "read_text", "ReportFolder", "replace_folder",
           "write_marker", "read_marker", "MARKER", "TEMP_MARKER", "ASIDE_MARKER", "VOLATILE_MARKER", "file_kind",
           "StudyFolder", "STUDY_MARKER", "read_study_marker", "append_line"]
