"""Streamed study results on disk: one CSV part per task, a journal of finished parts, a manifest.

Layout of a study folder (guarded by :class:`smib_analysis.fileio.StudyFolder`: new or
empty folders only, marked ``.smib-study``; ``resume`` needs the marker)::

    .smib-study                 marker: this package wrote the folder; its random study_id
    manifest.json               {"format", "version", "study_id", "study", "parameters", "tasks",
                                 "columns", "complete", "summary", "summaries"}
    parts.jsonl                 a header line {"format", "study_id"}, then one line per finished
                                part: {"task", "file", "rows", "bytes", "sha256", "extra"}
    parts/part-000017.csv       the part of task 17: an identity line
                                ``# smib-analysis part {"study_id", "task", "seed"}``, the
                                table's header line, then the rows
    summary.json                the summary computed from the parts (when complete; its
                                SHA-256 is in the manifest's "summaries")

A part is rendered in the worker that computed it (:func:`render_task`), written atomically (:func:`~smib_analysis.fileio.atomic_write`), then its line is
appended to the journal and flushed to the disk: a part counts as done only when its
journal line names its exact size and SHA-256 *and* its identity line names this study,
the task and the task's seed (the chunk's ``SeedSequence`` entropy and spawn keys, for a
seeded study): a part and journal line copied together from another study or seed are
computed again.  The parts of task ``k`` hold rows in the order of the study's full
table, so the parts concatenated in task order (without their two first lines) are the
study's ``to_csv()`` body, byte for byte.

Resuming (``resume=True``) accepts the folder only if its manifest's study and
parameters (and the package version) equal this run's -- a mismatch is one
:class:`~smib_analysis.errors.SmibInputError` naming the first differing parameter, never
a mixed result -- and skips every task whose part is intact; a part that is missing, cut
short or altered (or written but not yet in the journal) is computed again and replaced.
Before any work, every file the run would replace or append to must be provably this
package's (a marker copied beside a user's files proves nothing): the manifest and the
journal carry the folder's study_id, ``summary.json`` a SHA-256 the manifest records, a
``parts/part-NNNNNN.csv`` an identity line; anything else is refused (exit 2) naming the
file, and left alone.  Nothing is deleted.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import re

from ..errors import SmibInputError
from ..export import render_records, render_rows
from ..fileio import StudyFolder, append_line, atomic_write, file_kind, read_text
from ..jsonsafe import clean

__all__ = ["StudyStore", "render_records", "render_rows", "render_task", "MANIFEST", "JOURNAL", "SUMMARY", "PARTS"]

MANIFEST, JOURNAL, SUMMARY, PARTS = "manifest.json", "parts.jsonl", "summary.json", "parts"
_FORMAT = "smib-analysis study"
_JOURNAL_FORMAT, _PART_PREFIX = "smib-analysis journal", "# smib-analysis part "
_PART_NAME = re.compile(r"part-\d{6}\.csv\Z")
#: largest manifest / journal read back (bytes): the journal of MAX_TASKS parts is about 15 MB
_MAX_META_BYTES = 64 << 20


def render_task(work, records, extra, task):
    """Worker side of a streamed task: ``(csv text of its rows, number of rows, extra data)``.

    ``work(task)`` computes, ``records(task, result)`` gives the rows (lists), ``extra`` (or
    ``None``) the small data journaled with the part; the text is rendered in the worker, so
    the parent only writes it.
    """
    res = work(task)
    recs = records(task, res)
    return render_records(recs), len(recs), (None if extra is None else extra(task, res))


def _read(path: str, what: str, cap: int) -> str:
    """The text of ``path`` (at most ``cap`` bytes; the read buffer is the file's size, not ``cap``)."""
    try:
        size = os.stat(path).st_size
    except OSError as exc:
        raise SmibInputError(what, path, f"a readable file ({exc.strerror})") from None
    return read_text(path, what, limit=min(cap, max(1, size)))


def _canonical(obj) -> str:
    return json.dumps(clean(obj), sort_keys=True, allow_nan=False)


class StudyStore:
    """The parts, journal and manifest of one streamed study (see the module docstring).

    Parameters
    ----------
    out : str or os.PathLike
        The study folder.
    study : str
        The study's name (``"robustness"``, ``"region"``, ``"cct"``).
    parameters : dict
        Everything that changes the results (JSON-ready); compared on resume.
    tasks : int
        Number of tasks (parts) of the study.
    columns : sequence of str
        The table's columns.
    resume : bool
        Continue a study in a folder this package marked.
    seeds : sequence, optional
        The seed identity of each task (JSON-ready, e.g. ``{"entropy", "spawn_keys"}``), written
        into its part and compared on resume; ``None``: the tasks are not seeded.
    """

    def __init__(self, out, study: str, parameters: dict, tasks: int, columns, *, resume: bool = False,
                 seeds=None):
        from .. import __version__
        self.folder = StudyFolder(out, resume=resume)
        self.study, self.tasks, self.columns = study, int(tasks), tuple(columns)
        self.parameters = json.loads(_canonical(parameters))
        self.seeds = [None] * self.tasks if seeds is None else [json.loads(_canonical(x)) for x in seeds]
        self.version = __version__
        self.journal: dict = {}
        self.summaries: list = []

    # ------------------------------------------------------------------ paths
    @property
    def path(self) -> str:
        """The real path of the study folder."""
        return self.folder.target

    def part_file(self, task: int) -> str:
        """Relative path of the part of ``task``."""
        return f"{PARTS}/part-{task:06d}.csv"

    # ------------------------------------------------------------------ open / close
    def __enter__(self) -> "StudyStore":
        self.folder.__enter__()
        try:
            self._open()
        except BaseException:
            self.folder.__exit__(None, None, None)
            raise
        return self

    def __exit__(self, *exc) -> bool:
        return self.folder.__exit__(*exc)

    def _manifest(self, complete: bool, summary=None) -> dict:
        return {"format": _FORMAT, "version": self.version, "study_id": self.folder.study_id, "study": self.study,
                "parameters": self.parameters, "tasks": self.tasks, "columns": list(self.columns),
                "complete": complete, "summary": summary, "summaries": self.summaries[-2:]}

    def _open(self) -> None:
        old = self._read_json(MANIFEST)
        if self.folder.resume:
            self._check_files(old)
        if self.folder.resume and old is not None:
            self._check_same(old)
            self.summaries = [h for h in old.get("summaries") or () if isinstance(h, str)][-2:]
        elif self.folder.resume and os.path.lexists(os.path.join(self.path, JOURNAL)):
            raise SmibInputError("resume", self.path, f"a study folder with its {MANIFEST} (it is missing)")
        os.makedirs(os.path.join(self.path, PARTS), exist_ok=True)
        if old is None or old.get("complete"):
            atomic_write(os.path.join(self.path, MANIFEST), json.dumps(self._manifest(False), indent=1) + "\n",
                         what="study manifest")
        self.journal = self._read_journal() if self.folder.resume else {}

    def _not_ours(self, rel: str, why: str):
        raise SmibInputError("out", self.path, f"a study folder whose files are all this study's ({rel!r} {why}; "
                                               "nothing was computed and it is left alone)")

    def _check_files(self, manifest) -> None:
        """Every file a resumed run would replace or append to is provably this study's (see the module docstring)."""
        sid = self.folder.study_id
        for name in (MANIFEST, JOURNAL, SUMMARY, PARTS):
            p = os.path.join(self.path, name)
            if os.path.lexists(p):
                kind = file_kind(os.lstat(p).st_mode)
                if kind != ("folder" if name == PARTS else "regular file"):
                    self._not_ours(name, f"is a {kind}")
        if os.path.lexists(os.path.join(self.path, MANIFEST)) and (manifest is None or manifest.get("study_id") != sid):
            self._not_ours(MANIFEST, "does not carry the study identifier of the folder's marker")
        if os.path.lexists(os.path.join(self.path, JOURNAL)):
            head = _first_line(os.path.join(self.path, JOURNAL))
            if head != {"format": _JOURNAL_FORMAT, "study_id": sid}:
                self._not_ours(JOURNAL, "does not start with this study's journal header")
        if os.path.lexists(os.path.join(self.path, SUMMARY)):
            with open(os.path.join(self.path, SUMMARY), "rb") as fh:
                digest = hashlib.sha256(fh.read(_MAX_META_BYTES + 1)).hexdigest()
            if manifest is None or digest not in (manifest.get("summaries") or ()):
                self._not_ours(SUMMARY, "is not a summary the manifest records")
        parts = os.path.join(self.path, PARTS)
        for name in sorted(os.listdir(parts)) if os.path.isdir(parts) else ():
            if _PART_NAME.match(name):
                p = os.path.join(parts, name)
                if not os.path.isfile(p) or os.path.islink(p) or _part_identity(p) is None:
                    self._not_ours(f"{PARTS}/{name}", "is not a part the package wrote (no identity line)")

    def _check_same(self, old: dict) -> None:
        mine = self._manifest(False)
        for key in ("format", "study", "version"):
            if old.get(key) != mine[key]:
                self._mismatch(key, old.get(key), mine[key])
        theirs = old.get("parameters") if isinstance(old.get("parameters"), dict) else {}
        for key in sorted(set(theirs) | set(self.parameters)):
            if _canonical(theirs.get(key)) != _canonical(self.parameters.get(key)):
                self._mismatch(f"parameter {key!r}", theirs.get(key), self.parameters.get(key))
        for key in ("tasks", "columns"):  # follow from the parameters
            if old.get(key) != mine[key]:
                self._mismatch(key, old.get(key), mine[key])

    def _mismatch(self, what, theirs, mine):
        def short(v):
            t = json.dumps(v, sort_keys=True, default=str)
            return t if len(t) <= 60 else t[:56] + " ..."
        raise SmibInputError("resume", self.path, f"a study with the same parameters ({what} is {short(theirs)} "
                                                   f"on disk, {short(mine)} in this run; nothing was mixed)")

    def _read_json(self, name):
        path = os.path.join(self.path, name)
        if not os.path.lexists(path):
            return None
        try:
            data = json.loads(_read(path, f"study {name}", _MAX_META_BYTES))
        except (SmibInputError, ValueError, RecursionError):
            raise SmibInputError("resume", self.path, f"a study folder with a readable {name}") from None
        return data if isinstance(data, dict) else None

    def _read_journal(self) -> dict:
        path = os.path.join(self.path, JOURNAL)
        if not os.path.lexists(path):
            return {}
        out = {}
        for line in _read(path, "study journal", _MAX_META_BYTES).splitlines():
            try:
                e = json.loads(line)
                k = int(e["task"])
            except (ValueError, KeyError, TypeError):  # the header, or a line cut by a crash
                continue
            if 0 <= k < self.tasks and e.get("file") == self.part_file(k):
                out[k] = e
        return out

    # ------------------------------------------------------------------ parts
    def _identity(self, task: int) -> dict:
        return {"study_id": self.folder.study_id, "task": task, "seed": self.seeds[task]}

    def done(self) -> set:
        """Tasks whose part is on disk, intact (size and SHA-256 as journaled) and this study's (its identity line)."""
        ok = set()
        for k, e in self.journal.items():
            path = os.path.join(self.path, e["file"])
            try:
                if os.path.islink(path) or os.path.getsize(path) != e.get("bytes"):
                    continue
                with open(path, "rb") as fh:
                    data = fh.read()
            except OSError:
                continue
            if hashlib.sha256(data).hexdigest() == e.get("sha256") and _identity_of(data) == self._identity(k):
                ok.add(k)
        return ok

    def write_part(self, task: int, text: str, rows: int, extra=None) -> None:
        """Write the part of ``task`` (its rows' CSV text, without header) and journal it.

        ``extra``: small JSON-ready data kept with the part (e.g. a region's equilibrium).
        """
        head = _PART_PREFIX + json.dumps(self._identity(task), sort_keys=True, allow_nan=False) + "\n"
        data = (head + render_records((), self.columns) + text).encode("utf-8")
        rel = self.part_file(task)
        path = os.path.join(self.path, rel)
        if os.path.lexists(path) and (os.path.islink(path) or _part_identity(path) is None):
            self._not_ours(rel, "is not a part the package wrote (no identity line)")  # appeared during the run
        atomic_write(path, data, what="study part")
        entry = {"task": task, "file": rel, "rows": int(rows), "bytes": len(data),
                 "sha256": hashlib.sha256(data).hexdigest(), "extra": clean(extra)}
        journal = os.path.join(self.path, JOURNAL)
        if not os.path.lexists(journal):
            append_line(journal, json.dumps({"format": _JOURNAL_FORMAT, "study_id": self.folder.study_id}),
                        what="study journal")
        append_line(journal, json.dumps(entry, allow_nan=False), what="study journal")
        self.journal[task] = entry

    def extra(self, task: int):
        """The ``extra`` data journaled with the part of ``task``."""
        return self.journal[task].get("extra")

    def iter_cells(self):
        """Every row of the study as a list of its CSV cells (text), part after part in task order.

        One part is in memory at a time; each part is read with the size its journal line gives.
        """
        for k in range(self.tasks):
            e = self.journal[k]
            text = _read(os.path.join(self.path, e["file"]), "study part", e["bytes"])
            lines = csv.reader(io.StringIO(text.split("\n", 1)[1] if text.startswith(_PART_PREFIX) else text))
            next(lines, None)
            yield from lines

    def iter_rows(self, parsers):
        """Every row as a dict, each cell parsed by ``parsers`` (one per column, in column order)."""
        for cells in self.iter_cells():
            yield {c: f(v) for c, f, v in zip(self.columns, parsers, cells)}

    def finish(self, summary: dict) -> None:
        """Write ``summary.json`` and mark the manifest complete (after every part is on disk)."""
        text = json.dumps(clean(summary), allow_nan=False, indent=1) + "\n"
        self.summaries = (self.summaries + [hashlib.sha256(text.encode("utf-8")).hexdigest()])[-2:]
        atomic_write(os.path.join(self.path, MANIFEST), json.dumps(clean(self._manifest(False)), allow_nan=False,
                                                                    indent=1) + "\n", what="study manifest")
        atomic_write(os.path.join(self.path, SUMMARY), text, what="study summary")
        atomic_write(os.path.join(self.path, MANIFEST), json.dumps(clean(self._manifest(True, summary)),
                                                                    allow_nan=False, indent=1) + "\n",
                     what="study manifest")


def _first_line(path: str):
    """The JSON value of the first line of ``path`` (``None`` if it is not JSON)."""
    try:
        with open(path, "rb") as fh:
            return json.loads(fh.readline(4096).decode("utf-8"))
    except (OSError, ValueError, RecursionError):
        return None


def _identity_of(data: bytes):
    """The identity (a dict) of a part's bytes, from its first line; ``None`` without a valid one."""
    line = data.split(b"\n", 1)[0].decode("utf-8", "replace")
    if not line.startswith(_PART_PREFIX):
        return None
    try:
        d = json.loads(line[len(_PART_PREFIX):])
    except (ValueError, RecursionError):
        return None
    return d if isinstance(d, dict) and set(d) == {"study_id", "task", "seed"} else None


def _part_identity(path: str):
    """The identity of the part file ``path`` (its first line), or ``None``."""
    try:
        with open(path, "rb") as fh:
            return _identity_of(fh.readline(4096))
    except OSError:
        return None
