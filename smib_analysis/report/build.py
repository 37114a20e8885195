"""Build the report: judge the output folder, run the pipeline once (:mod:`smib_analysis.pipeline`), render (:mod:`.sections`), write.

Before anything is computed, the output folder is judged and locked by
:class:`smib_analysis.fileio.ReportFolder`: it must not exist, be empty, or be a
previous report whose every file, at any depth, is one the marker
:data:`~smib_analysis.fileio.MARKER` records with the same SHA-256 (an added or edited
file is refused, naming it); never the current directory, its parents, the home folder
or ``/``; a symlink is resolved.  ``force`` also adopts a folder without a valid marker
(or with a marker of the previous format, which records no hashes) if every file in it,
recursively, is one a report writes (:data:`REPORT_FILES`) and this build writes it
again.  A second concurrent build of the same folder fails at once; the marked leftovers
of an interrupted build are removed (look-alikes are left alone, with a warning).

The report is written into a temporary folder beside the target
(``.<name>.tmp-<nonce>``, marked ``.smib-temp``), the marker last, and moved into place
only when every file is written and the target has been judged again: the previous
report is marked ``.smib-aside`` and renamed aside, the new folder renamed onto the
target, and only then the old one deleted.  A failed or interrupted run removes its temporary
folder and leaves the previous report untouched.

Layout of a report folder::

    index.html      self-contained HTML (inline CSS, MathML, no script), images under figures/; each
                    section links its data files (:data:`DATA_HOMES` for those written here)
    report.md       the same content in Markdown
    figures/        every figure as PNG and SVG
    data/           every table (CSV + JSON), every plotted trace (CSV),
                    simulations.json (the variants, options, status, metrics of every run),
                    claims.json (every claim's verdict and its cell under every variant),
                    claims_per_variant.csv, sweep_<parameter>.json, study_<name>.csv/.json (per-point
                    data of the studies)
    config.toml     the exact options and the library versions
    .smib-report    the marker: package version, build identifier, every file above with its size and SHA-256
                    (but data/timings.json)
    .smib-report-volatile   the record of data/timings.json (its size and SHA-256), beside the marker


Reproducible: two builds of the same inputs are byte-identical except :data:`VOLATILE`:
:data:`TIMINGS` (``data/timings.json``: the wall time of every step and run, s -- ``null`` for a run read from the
persistent cache -- and the build's date), the one file
that holds wall-clock quantities, and the record of its SHA-256 beside the marker; no date or wall time is written anywhere else (figures carry no
date or software metadata, SVG ids are salted with a constant).  ``SOURCE_DATE_EPOCH`` (the
reproducible-builds convention, integer seconds since 1970-01-01 UTC) is honoured: when set it is
the build date recorded in :data:`TIMINGS` and every file's modification time; otherwise the
date is the current time and the files keep theirs.  ``reports/default/data/timings.json`` is
therefore not under version control (``.gitignore``), and nothing links to it; it is recorded,
with its SHA-256, in ``.smib-report-volatile`` (not under version control either), not in the marker, so
that the committed marker is the same for the same inputs.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import time
from dataclasses import dataclass

from ..fileio import MARKER, VOLATILE_MARKER, ReportFolder, atomic_write, replace_folder
from ..progress import Progress
from .. import pipeline
from . import sections as _sections
from .prefetch import Prefetch
from ..config import ReportConfig, library_versions, to_toml

__all__ = ["build_report", "build_two_area_report", "BuildInfo", "DEFAULT_OUT", "replace_folder", "REPORT_ENTRIES", "REPORT_FILES",
           "TIMINGS", "VOLATILE", "source_date_epoch"]

#: default output folder, relative to the current directory
DEFAULT_OUT = os.path.join("reports", "default")
#: where ``report --system two-area`` writes when no ``--out`` is given (never over the default report)
DEFAULT_TWO_AREA_OUT = os.path.join("reports", "two-area")
#: the top-level names a report writes (what ``force`` accepts in an unmarked folder)
REPORT_ENTRIES = ("index.html", "report.md", "figures", "data", "config.toml")
#: the relative paths of the files a report writes (what ``force`` accepts in an unmarked folder, at any depth)
REPORT_FILES = re.compile(r"(index\.html|report\.md|config\.toml|figures/[^/]+\.(png|svg)|data/[^/]+\.(csv|json))")


#: the one file of a report that differs between two builds of the same inputs (wall times, the date)
TIMINGS = "data/timings.json"
#: what differs between two builds of the same inputs: :data:`TIMINGS` and the record of its SHA-256
#: (:data:`smib_analysis.fileio.VOLATILE_MARKER`), neither under version control for the default report
VOLATILE = (TIMINGS, VOLATILE_MARKER)


def source_date_epoch():
    """``SOURCE_DATE_EPOCH`` as an int (s since 1970-01-01 UTC), or ``None`` when unset or empty.

    Raises
    ------
    SmibInputError
        When it is set to anything but a non-negative integer (checked before any work).
    """
    from ..errors import SmibInputError

    raw = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    if not raw:
        return None
    if not raw.isdigit():
        raise SmibInputError("SOURCE_DATE_EPOCH", raw, "an integer number of seconds since 1970-01-01 UTC")
    return int(raw)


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
    atomic_write(path, text, fsync=False)  # a new file in the private temporary folder
    return rel


#: data file written by :func:`_write_data` (its prefix) -> (the section that links it, description)
DATA_HOMES = {
    "simulations": ("metrics", "every run: its variant, options, status and metrics"),
    "claims": ("claims", "every claim's verdict and its cell under every variant"),
    "study_": ("studies", ""),
    "sweep_": ("small-signal", "the sweep's eigenvalues per system and point"),
}

_STUDY_WORDS = {"cct": "critical-clearing-time", "region": "region-of-attraction"}


def _link(doc, rel):
    """Attach a data file written here to the section that describes it (:data:`DATA_HOMES`); else the last.

    A document without sections (a stand-in) links nothing.
    """
    sections = getattr(doc, "sections", None) or []
    stem = rel.split("/", 1)[1].rsplit(".", 1)[0]
    home, words = next((v for k, v in DATA_HOMES.items() if stem == k or (k.endswith("_") and stem.startswith(k))),
                       (None, ""))
    sec = next((s for s in sections if s.key == home), sections[-1] if sections else None)
    if sec is not None:
        study = stem.split("_", 1)[-1]
        sec.attach(rel, words or f"per-point data of the {_STUDY_WORDS.get(study, study)} study")
    return rel


def _write_data(folder, data, doc, traces):
    """Write every data file; returns ``(files, {(variant, case, controller): wall time (s)})``."""
    files, walls = [], []
    for t in doc.tables():
        files.append(_write(folder, f"data/{t.key}.csv", t.to_csv()))
        files.append(_write(folder, f"data/{t.key}.json", t.to_json()))
    for key, text in traces.items():
        files.append(_write(folder, f"data/{key}.csv", text))
    runs = []
    for vname, by_case in data.sims.items():
        for case, by in by_case.items():
            for n, r in by.items():
                run = {"variant": vname, "case": case, "controller": n, **r.as_dict(signals=False),
                       "metrics": data.metrics[vname][case][n]}
                opts = run.get("options")
                if isinstance(opts, dict) and "wall_time_s" in opts:  # wall clock: only in TIMINGS
                    opts = run["options"] = dict(opts)
                    walls.append({"variant": vname, "case": case, "controller": n,
                                  "wall_time_s": opts.pop("wall_time_s")})
                runs.append(run)
    variants = {k: (r.as_dict() if hasattr(r, "as_dict") else r) for k, r in data.variants.items()}
    files.append(_link(doc, _write(folder, "data/simulations.json",
                                   _json({"variants": variants, "default_variant": getattr(data, "default_variant", None),
                                          "runs": runs}))))
    files.append(_link(doc, _write(folder, "data/claims.json", _json([c.as_dict() for c in data.claims]))))
    for name, res in (getattr(data, "studies", None) or {}).items():
        files.append(_link(doc, _write(folder, f"data/study_{name}.csv", res.to_csv())))
        files.append(_link(doc, _write(folder, f"data/study_{name}.json", res.to_json())))
    for par, sw in data.sweeps.items():
        files.append(_link(doc, _write(folder, f"data/sweep_{par}.json",
                                       json.dumps(sw.as_dict(), indent=1, default=str))))
    return files, walls


def _timings_json(data, walls, epoch) -> str:
    """The text of :data:`TIMINGS`: the build date, the wall time of every step and of every run (s)."""
    import datetime

    when = epoch if epoch is not None else time.time()
    stamp = datetime.datetime.fromtimestamp(int(when), datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    steps = dict(data.timings)
    return _json({"about": "wall-clock times of this build (s): the one file that differs between two builds "
                           "of the same inputs", "built_at": stamp,
                  "date_source": "SOURCE_DATE_EPOCH" if epoch is not None else "clock",
                  "steps": steps, "total_s": sum(steps.values()), "runs": walls})


def _stamp(folder, epoch) -> None:
    """Set the modification time of every file and folder below ``folder`` to ``epoch`` (s)."""
    for root, dirs, names in os.walk(folder, topdown=False):
        for n in names + dirs:
            os.utime(os.path.join(root, n), (epoch, epoch), follow_symlinks=False)
    os.utime(folder, (epoch, epoch))


def build_report(config: ReportConfig | None = None, out=DEFAULT_OUT, quiet: bool = False,
                 force: bool = False) -> BuildInfo:
    """Compute and write the whole report.

    Parameters
    ----------
    config : ReportConfig, optional
        Options (default: :class:`ReportConfig` defaults).
    out : path
        Target folder (default ``reports/default`` relative to the current directory); see the
        module docstring for the folders accepted.
    quiet : bool
        No progress on stderr.
    force : bool
        Also replace a folder without a valid marker whose every file is one a report writes
        (:data:`REPORT_FILES`) and this build writes again (never the current directory, its
        parents, the home folder or ``/``).

    Returns
    -------
    BuildInfo

    Raises
    ------
    SmibInputError
        Before anything is computed, for an output folder that is refused or locked by another build;
        after the computation, before anything is replaced, for a folder that changed meanwhile.
    """
    t0 = time.perf_counter()
    cfg = (config if config is not None else ReportConfig()).resolved()
    source_date_epoch()  # a bad SOURCE_DATE_EPOCH is refused before any work
    with ReportFolder(out, force=force, legacy_entries=REPORT_ENTRIES, report_files=REPORT_FILES) as folder:
        # the figures whose data a step completes are drawn beside the next steps (report.prefetch)
        prefetch, ok = Prefetch(cfg.workers), False
        try:
            data = pipeline.run_pipeline(cfg, quiet, after=prefetch.after_step)
            prefetch.stop()  # the document draws what the prefetch did not
            files = _render(data, cfg, folder, quiet)
            ok = True
        finally:
            prefetch.close(ok)
    return BuildInfo(folder.target, tuple(files), time.perf_counter() - t0, data)


def build_two_area_report(config: ReportConfig | None = None, out=DEFAULT_TWO_AREA_OUT, quiet: bool = False,
                          force: bool = False) -> BuildInfo:
    """``report --system two-area``: Remark 1 on the two-area system alone
    (:func:`smib_analysis.studies.two_area_remark1.remark1_full_evidence`, the ledger's ``remark1_multimachine``),
    written as :func:`build_report` writes (the same folder rules, marker, ``data/`` of every table)."""
    from types import SimpleNamespace

    from ..claims.structural import remark1_result
    from ..studies.two_area_remark1 import remark1_full_evidence
    t0 = time.perf_counter()
    cfg = (config if config is not None else ReportConfig()).resolved()
    with ReportFolder(out, force=force, legacy_entries=REPORT_ENTRIES, report_files=REPORT_FILES) as folder:
        with Progress(0, "Remark 1 on the two-area system (linear study, proof, tie fault, CCT, robustness)", quiet):
            ev = remark1_full_evidence(workers=cfg.workers)
        data = SimpleNamespace(two_area=ev, claims=[remark1_result(ev)], config=cfg, variants={},
                               default_variant=None, timings={"two_area": time.perf_counter() - t0})
        tmp = folder.new_temp()
        try:
            doc, _ = _sections.two_area_document(data, tmp)
            files = [os.path.join("figures", f) for fig in doc.figures() for f in fig.files.values()]
            for t in doc.tables():
                files.append(_write(tmp, f"data/{t.key}.csv", t.to_csv()))
                files.append(_write(tmp, f"data/{t.key}.json", t.to_json()))
            files.append(_write(tmp, "data/two_area_cct.csv", ev["cct"].to_csv()))
            if ev.get("robustness") is not None:
                files.append(_write(tmp, "data/two_area_robustness.csv", ev["robustness"].to_csv()))
            files.append(_write(tmp, "config.toml", to_toml(cfg, library_versions())))
            files.append(_write(tmp, "report.md", doc.to_markdown()))
            files.append(_write(tmp, "index.html", doc.to_html()))
            folder.write_marker(tmp, volatile=())
            files += [MARKER, VOLATILE_MARKER]
            folder.replace(tmp, mover=replace_folder)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
    return BuildInfo(folder.target, tuple(files), time.perf_counter() - t0, data)


def _render(data, cfg, folder, quiet):
    """Write everything into a new temporary folder, then move it onto the target; returns the files."""
    tmp = folder.new_temp()
    try:
        with Progress(len(_sections.SECTIONS) + 1, "rendering", quiet) as prog:
            t1 = time.perf_counter()
            doc, traces = _sections.make_document(data, tmp, prog, workers=cfg.workers)
            files = [os.path.join("figures", f) for fig in doc.figures() for f in fig.files.values()]
            written, walls = _write_data(tmp, data, doc, traces)
            files += written
            files.append(_write(tmp, "config.toml", to_toml(cfg, library_versions())))
            files.append(_write(tmp, "report.md", doc.to_markdown()))
            files.append(_write(tmp, "index.html", doc.to_html()))
            data.timings["rendering"] = time.perf_counter() - t1
            epoch = source_date_epoch()
            files.append(_write(tmp, TIMINGS, _timings_json(data, walls, epoch)))
            folder.write_marker(tmp, volatile=(TIMINGS,))
            files += [MARKER, VOLATILE_MARKER]
            if epoch is not None:
                _stamp(tmp, epoch)
            prog.step()
        folder.replace(tmp, mover=replace_folder)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return files
