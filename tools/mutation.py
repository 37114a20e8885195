"""Mutation testing of the core modules with mutmut 3, one module at a time, with a fast targeted test selection.

Usage (from the repository root of a fresh clone, after ``pip install -e .[mutation]``)::

    python tools/mutation.py                          # every module of MODULES (slow: hours on 2 cores)
    python tools/mutation.py --module metrics          # one module, every mutant
    python tools/mutation.py --module network --sample 40 --seed 1
    python tools/mutation.py --module criteria --mutant 'smib_analysis.claims.criteria.x_tie__mutmut_7'
    python tools/mutation.py --list                    # the modules and their test selections
    python tools/mutation.py --module criteria --sample 8 --seed 1 --min-score 0.75   # CI: fails below 75 %

What it does, per module:

1. copies ``smib_analysis/``, ``tests/``, ``pyproject.toml`` and ``README.md`` into a fresh scratch folder
   (``tempfile.mkdtemp``; removed at the end unless ``--keep``), so the checkout is never touched;
2. writes the module's ``[tool.mutmut]`` section there (the repository's section with ``only_mutate`` set
   to the module and ``pytest_add_cli_args_test_selection`` set to its test files, :data:`MODULES`);
3. runs ``mutmut run`` (all mutants of the module, or a seeded random ``--sample``);
4. prints the counts (killed / survived / timeout / no tests / other), the score
   ``killed + timeout`` over the mutants checked, and the diff of every survivor, and with ``--record
   FILE`` appends one Markdown table row (date, module, command, sample, counts, score) to ``FILE``;
5. with ``--sample``, also the exact (Clopper-Pearson) 95 % interval of the module's score estimated from
   the sample; with ``--min-score S`` it exits with status 1 when a module's score is below ``S``.

Caches.  The package's persistent cache is keyed by the source tree, which is the same for every
mutant (mutmut switches mutants at run time), so for modules whose code feeds the symbolic model or the
generated code (``cache="off"``) it is turned off; for the others the mutants share one warm cache
folder in the scratch folder (their code does not reach what the cache stores).  Workers are started
by mutmut's fork server after importing the package only (no test collected in the server), so no
in-memory ``lru_cache`` filled by one mutant's tests is seen by another.

Limits of mutmut 3 (documented in ``docs/testing.md``): module-level constants and decorated
functions (``lru_cache``, ``cached_property``, ``property``, the persistent cache) are not mutated; the
pinned-value tests and hand-made mutants cover those.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import fnmatch
import json
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Target:
    """One module under mutation: its path, the tests that guard it (fast), and the cache policy."""

    path: str
    tests: tuple
    cache: str = "shared"  # "shared": one warm cache for all mutants; "off": no persistent cache


#: module name -> Target.  The test selection is the module's own test file(s) plus the few files whose
#: tests read its results directly; each selection runs in seconds to about a minute.
_VERDICTS = ("tests/claims/test_verdicts.py", "tests/claims/test_readings.py", "tests/claims/test_closest.py",
             "tests/report/test_verdicts.py", "tests/test_config.py")
_FILEIO = ("tests/fileio/test_files.py", "tests/fileio/test_report_folder.py", "tests/fileio/test_lock.py",
           "tests/test_tomlio.py")
MODULES = {
    "metrics": Target("smib_analysis/metrics.py", ("tests/test_metrics.py", *_VERDICTS)),
    "criteria": Target("smib_analysis/claims/criteria.py",
                       ("tests/claims/test_criteria.py", "tests/claims/test_criteria_mutants.py", "tests/claims/test_ledger.py", *_VERDICTS)),
    "verdicts": Target("smib_analysis/claims/verdicts.py",
                       (*_VERDICTS, "tests/claims/test_ledger.py", "tests/claims/test_criteria.py")),
    "network": Target("smib_analysis/network.py", ("tests/test_network.py", "tests/test_kernel.py")),
    "model": Target("smib_analysis/model.py", ("tests/test_model.py", "tests/test_model_mutants.py", "tests/test_kernel.py"),
                    cache="off"),
    "kernel": Target("smib_analysis/kernel.py",
                     ("tests/test_kernel.py", "tests/test_kernel_mutants.py", "tests/test_closedloop.py"), cache="off"),
    "closedloop": Target("smib_analysis/closedloop.py",
                         ("tests/test_closedloop.py", "tests/test_closedloop_mutants.py", "tests/test_kernel.py")),
    "modal": Target("smib_analysis/modal.py", ("tests/test_modal.py", "tests/test_modal_mutants.py")),
    "cct": Target("smib_analysis/studies/cct.py", ("tests/studies/test_cct.py", "tests/studies/test_cct_mutants.py")),
    "fileio": Target("smib_analysis/fileio/provenance.py",
                     (*_FILEIO, "tests/fileio/test_provenance.py", "tests/concerns/test_atomic_writes.py",
                      "tests/fileio/test_provenance_mutants.py")),
    "report_folder": Target("smib_analysis/fileio/report_folder.py",
                            (*_FILEIO, "tests/fileio/test_provenance.py",
                             "tests/fileio/test_report_folder_mutants.py")),
}

_STATUS = {1: "killed", 3: "killed", 0: "survived", 5: "no tests", 33: "no tests", 34: "skipped",
           36: "timeout", 24: "timeout", -24: "timeout", 152: "timeout", 255: "timeout", None: "not checked"}
_COPY = ("smib_analysis", "tests", "pyproject.toml", "README.md")


def _mutmut_section(target: Target) -> str:
    """The ``[tool.mutmut]`` TOML section of one module's run."""
    sel = ", ".join(json.dumps(t) for t in target.tests)
    return ("[tool.mutmut]\n"
            'source_paths = ["smib_analysis"]\n'
            f"only_mutate = [{json.dumps(target.path)}]\n"
            f"pytest_add_cli_args_test_selection = [{sel}]\n"
            'pytest_add_cli_args = ["-p", "no:cacheprovider", "-p", "no:randomly", "-q"]\n'
            'process_isolation = "forkserver"\n'
            'forkserver_warmup = "import"\n'
            'preload_modules = ["numpy", "scipy", "sympy", "smib_analysis"]\n'
            "timeout_multiplier = 5.0\n"
            "timeout_constant = 10.0\n")


def _replace_section(text: str, section: str) -> str:
    """``text`` (pyproject.toml) with its ``[tool.mutmut]`` table replaced by ``section`` (appended if absent)."""
    pat = re.compile(r"^\[tool\.mutmut\]\n(?:(?!^\[).*\n?)*", re.M)
    return pat.sub(section, text) if pat.search(text) else text.rstrip("\n") + "\n\n" + section


def _scratch(target: Target, keep: bool) -> Path:
    work = Path(tempfile.mkdtemp(prefix="smib-mutation-"))
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".pytest_cache", ".hypothesis")
    for name in _COPY:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, work / name, ignore=ignore)
        else:
            shutil.copy2(src, work / name)
    py = work / "pyproject.toml"
    py.write_text(_replace_section(py.read_text(encoding="utf-8"), _mutmut_section(target)), encoding="utf-8")
    if keep:
        print(f"scratch folder: {work}", file=sys.stderr)
    return work


def _env(work: Path, target: Target) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "MUTANT_UNDER_TEST")}
    env["MPLBACKEND"] = "Agg"
    cache = work / "smib-cache"
    cache.mkdir()
    # tests/conftest.py keeps an existing folder when it sees its owner variable (as for xdist workers)
    env["SMIB_ANALYSIS_CACHE_DIR"] = str(cache)
    env["_SMIB_TEST_CACHE_OWNER"] = "tools/mutation.py"
    if target.cache == "off":
        env["SMIB_ANALYSIS_NO_CACHE"] = "1"
    else:
        env.pop("SMIB_ANALYSIS_NO_CACHE", None)
    return env


def _mutant_names(work: Path, target: Target, env: dict) -> list:
    """Every mutant name of the module (mutmut's own generator, without running anything)."""
    code = ("import json, sys\nfrom pathlib import Path\n"
            "from mutmut.mutation.file_mutation import mutate_file_contents\n"
            "from mutmut.utils.format_utils import get_mutant_name\n"
            f"p = Path({target.path!r})\n"
            "m = mutate_file_contents(str(p), p.read_text(encoding='utf-8'), None, None)\n"
            "print(json.dumps([get_mutant_name(p, n) for n in m.mutant_names]))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=work, env=env, capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(f"mutation.py: listing the mutants needs mutmut >= 3.10 ({out.stderr.strip()[-300:]})")
    return json.loads(out.stdout.strip().splitlines()[-1])


def _results(work: Path, target: Target) -> dict:
    meta = work / "mutants" / (target.path + ".meta")
    data = json.loads(meta.read_text(encoding="utf-8"))
    return {k: _STATUS.get(v, "suspicious") for k, v in data["exit_code_by_key"].items()}


def run_module(name: str, sample: int | None, seed: int, children: int, keep: bool, record: Path | None,
               command: str, only: tuple = ()) -> dict:
    """Run one module; returns ``{"counts", "score", "survivors", ...}``."""
    target = MODULES[name]
    work = _scratch(target, keep)
    try:
        env = _env(work, target)
        argv = [sys.executable, "-m", "mutmut", "run", "--max-children", str(children)]
        names = None
        if sample or only:
            every = _mutant_names(work, target, env)
            if only:  # names or fnmatch patterns (mutmut's own syntax)
                names = sorted(n for n in every if any(fnmatch.fnmatch(n, p) for p in only))
                if not names:
                    raise SystemExit(f"mutation.py: no mutant of {name} matches {' '.join(only)}")
            else:
                names = sorted(random.Random(seed).sample(every, min(sample, len(every))))
            argv += names
        started = _dt.datetime.now(_dt.timezone.utc)
        proc = subprocess.run(argv, cwd=work, env=env, capture_output=True, text=True)
        seconds = (_dt.datetime.now(_dt.timezone.utc) - started).total_seconds()
        if proc.returncode:
            sys.stderr.write(proc.stdout[-3000:] + proc.stderr[-3000:])
            raise SystemExit(f"mutation.py: mutmut failed on {name} (exit {proc.returncode})")
        status = _results(work, target)
        if names is not None:
            status = {k: v for k, v in status.items() if k in set(names)}
        counts = {}
        for v in status.values():
            counts[v] = counts.get(v, 0) + 1
        checked = sum(n for s, n in counts.items() if s not in ("not checked", "skipped"))
        score = (counts.get("killed", 0) + counts.get("timeout", 0)) / checked if checked else float("nan")
        survivors = sorted(k for k, v in status.items() if v in ("survived", "no tests", "suspicious"))
        diffs = {}
        for k in survivors:
            show = subprocess.run([sys.executable, "-m", "mutmut", "show", k], cwd=work, env=env,
                                  capture_output=True, text=True)
            diffs[k] = show.stdout.strip()
        out = {"module": name, "path": target.path, "tests": list(target.tests), "sample": sample,
               "seed": seed if sample else None, "mutants": len(status), "counts": counts, "score": score,
               "seconds": round(seconds, 1), "date": started.strftime("%Y-%m-%d %H:%M UTC"),
               "survivors": survivors, "diffs": diffs, "command": command, "checked": checked,
               "hits": counts.get("killed", 0) + counts.get("timeout", 0)}
        _report(out)
        if record is not None:
            _record(record, out)
        return out
    finally:
        if not keep:
            shutil.rmtree(work, ignore_errors=True)


def score_interval(hits: int, n: int, level: float = 0.95) -> tuple:
    """Exact (Clopper-Pearson) two-sided interval of a binomial proportion ``hits / n``."""
    from scipy.stats import beta
    a = (1 - level) / 2
    lo = 0.0 if hits == 0 else float(beta.ppf(a, hits, n - hits + 1))
    hi = 1.0 if hits == n else float(beta.ppf(1 - a, hits + 1, n - hits))
    return lo, hi


def _report(out: dict) -> None:
    c = out["counts"]
    print(f"{out['module']} ({out['path']}): {out['mutants']} mutants, killed {c.get('killed', 0)}, survived "
          f"{c.get('survived', 0)}, timeout {c.get('timeout', 0)}, no tests {c.get('no tests', 0)}, other "
          f"{sum(n for s, n in c.items() if s not in ('killed', 'survived', 'timeout', 'no tests'))}; "
          f"score {out['score']:.1%} in {out['seconds']:.0f} s")
    if out["sample"] and out["checked"]:
        lo, hi = score_interval(out["hits"], out["checked"])
        print(f"  a sample of {out['checked']} mutants (seed {out['seed']}): 95 % interval of the module's score "
              f"{lo:.1%} - {hi:.1%} (Clopper-Pearson)")
    for k in out["survivors"]:
        print(f"\n--- survivor {k}\n{out['diffs'][k]}")


def _record(path: Path, out: dict) -> None:
    c = out["counts"]
    sample = "all" if not out["sample"] else f"{out['sample']} (seed {out['seed']})"
    if "--mutant" in out["command"]:
        sample = "named"
    row = (f"| {out['date']} | {out['module']} | `{out['command']}` | {sample} | {out['mutants']} | "
           f"{c.get('killed', 0)} | {c.get('survived', 0)} | {c.get('timeout', 0)} | "
           f"{c.get('no tests', 0)} | {out['score']:.1%} | {out['seconds']:.0f} s |\n")
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(row)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--module", action="append", choices=sorted(MODULES),
                    help="module to mutate (repeatable; default: every module)")
    ap.add_argument("--sample", type=int, default=None, help="run a seeded random sample of N mutants per module")
    ap.add_argument("--seed", type=int, default=0, help="seed of --sample (default 0)")
    ap.add_argument("--mutant", action="append", default=[],
                    help="only the mutants with this name or fnmatch pattern (repeatable), e.g. a survivor")
    ap.add_argument("--max-children", type=int, default=1, help="parallel mutmut workers (default 1)")
    ap.add_argument("--record", type=Path, default=None, help="append one Markdown row per module to this file")
    ap.add_argument("--keep", action="store_true", help="keep the scratch folder (its path goes to stderr)")
    ap.add_argument("--list", action="store_true", help="print the modules and their test selections")
    ap.add_argument("--min-score", type=float, default=None,
                    help="exit with status 1 when a module's score is below this fraction (e.g. 0.9; for CI)")
    args = ap.parse_args(argv)
    if args.list:
        for k, t in MODULES.items():
            print(f"{k:11s} {t.path:34s} cache {t.cache:6s} {' '.join(t.tests)}")
        return 0
    if args.sample is not None and args.sample < 1:
        ap.error("--sample must be at least 1")
    if args.max_children < 1:
        ap.error("--max-children must be at least 1")
    command = "python tools/mutation.py " + " ".join(argv if argv is not None else sys.argv[1:])
    low = []
    for m in args.module or list(MODULES):
        out = run_module(m, args.sample, args.seed, args.max_children, args.keep, args.record, command.strip(),
                         tuple(args.mutant))
        if args.min_score is not None and not out["score"] >= args.min_score:
            low.append(f"{m} {out['score']:.1%}")
    if low:
        print(f"mutation.py: score below the minimum {args.min_score:.1%}: {', '.join(low)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
