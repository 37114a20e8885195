"""Build the report: compute once (:mod:`.compute`), render (:mod:`.sections`), write atomically.

The report is written into a temporary folder beside the target
(``.<name>.tmp-XXXX``) and moved into place only when every file is written: the
previous report is renamed aside, the new folder renamed onto the target, and
only then the old one deleted.  A failed or interrupted run removes its temporary
folder and leaves the previous report untouched.

Layout of a report folder::

    index.html      self-contained HTML (inline CSS), images under figures/
    report.md       the same content in Markdown
    figures/        every figure as PNG and SVG
    data/           every table (CSV + JSON), every plotted trace (CSV),
                    simulations.json (options, status, metrics of every run),
                    claims.json, sweep_<parameter>.json, study_<name>.csv/.json (per-point
                    data of the studies)
    config.toml     the exact options and the library versions
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from dataclasses import dataclass

from ..errors import SmibInputError
from ..progress import Progress
from . import compute as _compute
from . import sections as _sections
from .config import ReportConfig, library_versions, to_toml

__all__ = ["build_report", "BuildInfo", "DEFAULT_OUT", "replace_folder"]

#: default output folder, relative to the current directory
DEFAULT_OUT = os.path.join("reports", "default")


@dataclass(frozen=True)
class BuildInfo:
    """What :func:`build_report` wrote: the folder, the files, the wall time (s) and the data."""

    folder: str
    files: tuple
    seconds: float
    data: object


def _json(obj) -> str:
    from ..jsonsafe import clean

    return json.dumps(clean(obj), indent=1, allow_nan=False, default=str)


def _write(folder, rel, text):
    path = os.path.join(folder, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8", newline="") as fh:
        fh.write(text)
    return rel


def replace_folder(tmp: str, target: str) -> None:
    """Move the complete folder ``tmp`` onto ``target``, keeping the old ``target`` until the move succeeded."""
    backup = None
    if os.path.lexists(target):
        backup = tempfile.mkdtemp(prefix=f".{os.path.basename(target)}.old-", dir=os.path.dirname(target))
        os.rmdir(backup)
        os.rename(target, backup)
    try:
        os.rename(tmp, target)
    except BaseException:
        if backup is not None:
            os.rename(backup, target)
        raise
    if backup is not None:
        shutil.rmtree(backup, ignore_errors=True)


def _write_data(folder, data, doc, traces):
    files = []
    for t in doc.tables():
        files.append(_write(folder, f"data/{t.key}.csv", t.to_csv()))
        files.append(_write(folder, f"data/{t.key}.json", t.to_json()))
    for key, text in traces.items():
        files.append(_write(folder, f"data/{key}.csv", text))
    runs = []
    for vname, by_case in data.sims.items():
        for case, by in by_case.items():
            for n, r in by.items():
                runs.append({"variant": vname, "case": case, "controller": n, **r.as_dict(signals=False),
                             "metrics": data.metrics[vname][case][n]})
    files.append(_write(folder, "data/simulations.json", _json({"variants": data.variants, "runs": runs})))
    files.append(_write(folder, "data/claims.json", _json([c.as_dict() for c in data.claims])))
    for name, res in (getattr(data, "studies", None) or {}).items():
        files.append(_write(folder, f"data/study_{name}.csv", res.to_csv()))
        files.append(_write(folder, f"data/study_{name}.json", res.to_json()))
    for par, sw in data.sweeps.items():
        files.append(_write(folder, f"data/sweep_{par}.json", json.dumps(sw.as_dict(), indent=1, default=str)))
    return files


def build_report(config: ReportConfig | None = None, out=DEFAULT_OUT, quiet: bool = False) -> BuildInfo:
    """Compute and write the whole report.

    Parameters
    ----------
    config : ReportConfig, optional
        Options (default: :class:`ReportConfig` defaults).
    out : path
        Target folder (default ``reports/default`` relative to the current directory).
    quiet : bool
        No progress on stderr.

    Returns
    -------
    BuildInfo
    """
    t0 = time.perf_counter()
    cfg = (config if config is not None else ReportConfig()).resolved()
    target = os.path.abspath(os.fspath(out))
    parent = os.path.dirname(target)
    try:  # fail before the long computation if the output folder cannot be written
        os.makedirs(parent, exist_ok=True)
        tempfile.TemporaryDirectory(prefix=".write-test-", dir=parent).cleanup()
    except OSError as exc:
        raise SmibInputError("out", os.fspath(out), f"a folder that can be created and written ({exc.strerror})") from None
    data = _compute.compute(cfg, quiet)
    tmp = tempfile.mkdtemp(prefix=f".{os.path.basename(target)}.tmp-", dir=parent)
    # mkdtemp makes the folder private (0700); a report is a normal folder (0777 less the umask)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o777 & ~umask)
    try:
        with Progress(len(_sections.SECTIONS) + 1, "rendering", quiet) as prog:
            t1 = time.perf_counter()
            doc, traces = _sections.make_document(data, tmp, prog)
            files = [os.path.join("figures", f) for fig in doc.figures() for f in fig.files.values()]
            files += _write_data(tmp, data, doc, traces)
            data.timings["rendering"] = time.perf_counter() - t1
            files.append(_write(tmp, "config.toml", to_toml(cfg, library_versions())))
            files.append(_write(tmp, "report.md", doc.to_markdown()))
            files.append(_write(tmp, "index.html", doc.to_html()))
            prog.step()
        replace_folder(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return BuildInfo(target, tuple(files), time.perf_counter() - t0, data)
