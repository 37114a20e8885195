"""Compare the data of two report folders number by number (a refactoring must not change results).

    python tools/compare_reports.py OLD_REPORT NEW_REPORT [--tol 1e-6] [--skip timings]

Every ``data/*.csv`` and ``data/*.json`` present in both folders is read; numbers are compared
cell by cell (relative difference ``|a - b| / max(1, |a|, |b|)``), everything else as text.
Prints one line per file (largest difference, where, and how many cells differ beyond ``--tol``),
then the files found in only one folder.  Exit code 1 when a shared file differs beyond ``--tol``.
Files whose name contains a ``--skip`` word (default: ``timings``, wall times) are listed but
not compared.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys


def _num(v):
    """A float or complex number, or None for anything else."""
    if isinstance(v, bool) or v is None:
        return None
    if isinstance(v, (int, float)):
        return float(v)
    for kind in (float, complex):
        try:
            return kind(v)
        except (TypeError, ValueError):
            continue
    return None


def _walk(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append((math.inf, f"{path}/{k} only in {'new' if k not in a else 'old'}"))
            else:
                _walk(a[k], b[k], f"{path}/{k}", out)
        return
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append((math.inf, f"{path}: {len(a)} vs {len(b)} items"))
        for i, (x, y) in enumerate(zip(a, b)):
            _walk(x, y, f"{path}[{i}]", out)
        return
    x, y = _num(a), _num(b)
    if x is not None and y is not None:
        if all(math.isfinite(abs(v)) for v in (x, y)):
            d = abs(x - y) / max(1.0, abs(x), abs(y))
        else:
            d = 0.0 if (x == y or (x != x and y != y)) else math.inf
        out.append((d, f"{path}: {a!r} vs {b!r}"))
    elif a != b:
        out.append((math.inf, f"{path}: {str(a)[:60]!r} vs {str(b)[:60]!r}"))


def _read(path):
    if path.endswith(".json"):
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.reader(fh))


def compare(old, new, tol=1e-6, skip=("timings",)):
    """``(lines, failed)``: one summary line per data file."""
    od, nd = os.path.join(old, "data"), os.path.join(new, "data")
    names_o, names_n = set(os.listdir(od)), set(os.listdir(nd))
    lines, failed = [], False
    for name in sorted(names_o & names_n):
        if any(s in name for s in skip):
            lines.append(f"skipped   {name}")
            continue
        diffs = []
        _walk(_read(os.path.join(od, name)), _read(os.path.join(nd, name)), name, diffs)
        bad = [d for d in diffs if d[0] > tol]
        worst = max(diffs, default=(0.0, ""))
        failed |= bool(bad)
        lines.append(f"{'DIFFERS' if bad else 'same':9s} {name}: max {worst[0]:.2e}"
                     + (f", {len(bad)} cells > {tol:g}; worst {worst[1]}" if bad else ""))
    for name in sorted(names_o - names_n):
        lines.append(f"only old  {name}")
    for name in sorted(names_n - names_o):
        lines.append(f"only new  {name}")
    return lines, failed


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--tol", type=float, default=1e-6)
    ap.add_argument("--skip", action="append", default=None)
    args = ap.parse_args(argv)
    lines, failed = compare(args.old, args.new, args.tol, tuple(args.skip or ("timings",)))
    print("\n".join(lines))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
