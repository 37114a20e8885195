"""One result-export protocol: rows -> CSV, JSON, pandas; ``to_csv(path)`` / ``to_json(path)`` return the text.

Every result of the package (:class:`~smib_analysis.engines.result.SimulationResult`, the studies'
:class:`~smib_analysis.studies.cct.CCTResult`, :class:`~smib_analysis.studies.robustness.RobustnessResult`,
:class:`~smib_analysis.studies.region.RegionResult`, :class:`~smib_analysis.studies.sweeps.SweepResult`)
mixes in :class:`Exported`: ``to_csv(path=None)`` and ``to_json(path=None)`` return the text and, when
``path`` is given, also write it atomically (:func:`smib_analysis.fileio.atomic_write`); ``to_pandas()``
is a :class:`pandas.DataFrame` of :meth:`Exported.rows` (the optional extra ``smib-analysis[pandas]``).

The default texts are the studies' tables: CSV of the rows in :meth:`Exported.csv_columns` order
(:func:`render_records`: non-finite floats are empty cells, ``"\\n"`` line ends) and JSON
``{"meta", "rows"}`` (non-finite numbers ``null``, indent 1).  A result with another layout (the sampled
signals of a simulation, the poles of a sweep) overrides :meth:`Exported.csv_text` /
:meth:`Exported.json_text` and keeps the same ``to_*`` contract.
"""

from __future__ import annotations

import csv
import io
import json
import math

from .fileio import atomic_write
from .jsonsafe import clean

__all__ = ["Exported", "render_records", "render_rows", "json_table"]


def render_records(records, columns=None) -> str:
    r"""CSV text of ``records`` (lists in column order; a header line first when ``columns`` is given).

    Non-finite floats are empty cells, lines end with ``"\n"``.  The one formatter of the studies'
    tables: ``to_csv`` and the streamed parts (:mod:`smib_analysis.studies.store`) use it, so they agree
    byte for byte.
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    if columns is not None:
        w.writerow(columns)
    w.writerows([("" if isinstance(v, float) and not math.isfinite(v) else v) for v in r] for r in records)
    return buf.getvalue()


def render_rows(rows, columns, header: bool = True) -> str:
    """CSV text of ``rows`` (dicts with the keys ``columns``), as :func:`render_records` formats it."""
    return render_records(([r[k] for k in columns] for r in rows), list(columns) if header else None)


def json_table(rows: list[dict], meta: dict | None = None) -> str:
    """JSON text ``{"meta", "rows"}`` (non-finite numbers ``null``, indent 1)."""
    return json.dumps(clean({"meta": meta or {}, "rows": rows}), allow_nan=False, indent=1)


def _written(text: str, path) -> str:
    if path is not None:
        atomic_write(path, text)
    return text


class Exported:
    """Mixin of the export protocol (module docstring); a result defines :meth:`rows` and its metadata."""

    def rows(self) -> list[dict]:
        """One dict per row of the result's table (units in the result's docstring)."""
        raise NotImplementedError(f"{type(self).__name__}.rows")

    def csv_columns(self) -> list:
        """The CSV columns, in order (default: the keys of the first row)."""
        rows = self.rows()
        return list(rows[0]) if rows else []

    def json_meta(self) -> dict:
        """The ``"meta"`` object of the JSON text (default: the result's ``meta``)."""
        return dict(getattr(self, "meta", {}))

    def pandas_attrs(self) -> dict:
        """``DataFrame.attrs`` of :meth:`to_pandas` (default: the result's ``meta``)."""
        return dict(getattr(self, "meta", {}))

    def csv_text(self) -> str:
        """The CSV text (:func:`render_rows` of :meth:`rows` in :meth:`csv_columns` order)."""
        return render_rows(self.rows(), self.csv_columns())

    def json_text(self) -> str:
        """The JSON text (:func:`json_table` of :meth:`rows` and :meth:`json_meta`)."""
        return json_table(self.rows(), self.json_meta())

    def to_csv(self, path=None) -> str:
        """The CSV text (:meth:`csv_text`); written atomically to ``path`` when given."""
        return _written(self.csv_text(), path)

    def to_json(self, path=None, **options) -> str:
        """The JSON text (:meth:`json_text` with ``options``); written atomically to ``path`` when given."""
        return _written(self.json_text(**options), path)

    def to_pandas(self):
        """:meth:`rows` as a :class:`pandas.DataFrame` with ``attrs`` :meth:`pandas_attrs`.

        Raises
        ------
        SmibInputError
            When pandas is not installed (the message says how to install it).
        """
        from .optional import require
        df = require("pandas", f"{type(self).__name__}.to_pandas()").DataFrame(self.rows())
        df.attrs = self.pandas_attrs()
        return df
