"""A survey's rows as files and text: CSV, JSON, Parquet, and a table for a terminal.

* CSV: a header of :data:`~vibtool.survey.rows.COLUMNS`; floats as ``repr`` (they
  read back as the same float64), an undefined figure as an empty cell, the
  ``warnings`` and ``notes`` joined by :data:`JOIN`, ``config`` as JSON text;
* JSON: an array of one object per row, undefined figures ``null``, ``warnings``
  and ``notes`` arrays, ``config`` an object;
* Parquet: one column per field (strings, float64, int64, lists of strings),
  undefined figures null, ``config`` as JSON text;
* ``table``: the main figures aligned for a person, in the order given.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any, BinaryIO

from ..errors import InputError, cut
from .rows import COLUMNS, SurveyRow

__all__ = ["FORMATS", "JOIN", "SUFFIX_FORMATS", "format_table", "survey_format", "write_rows"]

#: What a survey can be written as (``parquet`` to files only).
FORMATS = ("csv", "json", "parquet", "table")
#: The format of a survey file by its suffix.
SUFFIX_FORMATS = {".csv": "csv", ".json": "json", ".parquet": "parquet", ".pq": "parquet"}
#: Between the messages of one row in a CSV cell.
JOIN = " | "

_LISTS = ("warnings", "notes")
_INTS = ("samples", "spans")
_TEXTS = ("log", "signal", "start_utc", "unit", "error", "unmatched", "config")


def survey_format(path: str | Path) -> str:
    """The format a survey file's suffix names.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    str
        ``csv``, ``json`` or ``parquet``.

    Raises
    ------
    InputError
        For another suffix; the message lists the suffixes.
    """
    from ..outputs.files import format_by_suffix

    return format_by_suffix(path, SUFFIX_FORMATS, "survey", "survey table")


def _csv_cell(name: str, value: Any) -> str:
    if value is None:
        return ""
    if name in _LISTS:
        return JOIN.join(value)
    return repr(value) if isinstance(value, float) else str(value)


def _csv(rows: Sequence[SurveyRow]) -> bytes:
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(COLUMNS)
    for row in rows:
        writer.writerow([_csv_cell(n, getattr(row, n)) for n in COLUMNS])
    # a path that is not UTF-8 keeps its bytes
    return text.getvalue().encode("utf-8", "surrogateescape")


def _json_object(row: SurveyRow) -> dict[str, Any]:
    data: dict[str, Any] = {n: getattr(row, n) for n in COLUMNS}
    for name in _LISTS:
        data[name] = list(data[name])
    data["config"] = json.loads(row.config) if row.config else None
    return data


def _json(rows: Sequence[SurveyRow]) -> bytes:
    # ASCII escapes keep a path that is not UTF-8 (a lone surrogate) valid JSON text
    text = json.dumps([_json_object(r) for r in rows], indent=1, allow_nan=False)
    return (text + "\n").encode("ascii")


def _arrow_text(value: str | None) -> str | None:
    # Parquet strings are UTF-8: a path that is not keeps its bytes as escapes
    return None if value is None else value.encode("utf-8", "backslashreplace").decode("utf-8")


def _parquet(out: BinaryIO, rows: Sequence[SurveyRow]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    arrays, names = [], []
    for name in COLUMNS:
        values = [getattr(r, name) for r in rows]
        if name in _LISTS:
            array = pa.array(
                [[_arrow_text(v) for v in vs] for vs in values], type=pa.list_(pa.string())
            )
        elif name in _TEXTS:
            array = pa.array([_arrow_text(v) for v in values], type=pa.string())
        else:
            array = pa.array(values, type=pa.int64() if name in _INTS else pa.float64())
        arrays.append(array)
        names.append(name)
    pq.write_table(pa.Table.from_arrays(arrays, names=names), out)


def write_rows(out: BinaryIO, fmt: str, rows: Sequence[SurveyRow]) -> None:
    """Write ``rows`` to ``out`` in ``fmt``.

    Parameters
    ----------
    out : binary file
        Where they go (left open, flushed).
    fmt : str
        One of :data:`FORMATS`.
    rows : sequence of SurveyRow
        In the order to write.

    Raises
    ------
    InputError
        For an unknown format.
    """
    if fmt == "parquet":
        _parquet(out, rows)
    elif fmt == "csv":
        out.write(_csv(rows))
    elif fmt == "json":
        out.write(_json(rows))
    elif fmt == "table":
        out.write(format_table(rows).encode("utf-8", "surrogateescape"))
    else:
        raise InputError(f"unknown survey format {fmt!r}; valid: {', '.join(FORMATS)}")
    out.flush()


def _num(value: float | int | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def _remark(row: SurveyRow, width: int = 100) -> str:
    """The error, why nothing matched, or the first warning and how many more, cut to
    ``width`` (files hold them whole); spelled as the command line's messages are."""
    if row.error is not None:
        text = f"Error: {row.error}"
    elif row.unmatched is not None:
        text = f"Note: {row.unmatched}"
    elif row.warnings:
        more = len(row.warnings) - 1
        text = f"Warning: {row.warnings[0]}" + (f" (and {more} more)" if more else "")
    else:
        return ""
    return cut(text, width)


def format_table(rows: Sequence[SurveyRow], *, log_width: int = 40, signal_width: int = 32) -> str:
    """The main figures of ``rows`` aligned for a terminal, one line each, in the order given.

    Parameters
    ----------
    rows : sequence of SurveyRow
        Usually :meth:`~vibtool.survey.rows.SurveyResult.worst_first`.
    log_width, signal_width : int
        Longest log and signal shown; longer ones keep their end, after ``…``.

    Returns
    -------
    str
        A header line and one line per row, each ending in a newline.
    """
    head = ["log", "signal", "peak", "at (s)", "eta_min", "eta<1 (s)", "spans", "recov (s)"]
    head += ["length (s)", "rate (Hz)", ""]
    lines = [head]
    for r in rows:
        lines.append(
            [
                cut(r.log, log_width, keep_end=True),
                cut(r.signal, signal_width, keep_end=True),
                _num(r.peak_index, ".4g"),
                _num(r.peak_time_s, ".3f"),
                _num(r.eta_min, ".3g"),
                _num(r.eta_below_1_s, ".3f"),
                _num(r.spans, "d"),
                _num(r.worst_recovery_s, ".3f"),
                _num(r.duration_s, ".3f"),
                _num(r.rate_hz, ".6g"),
                _remark(r),
            ]
        )
    widths = [max(len(line[i]) for line in lines) for i in range(len(head))]
    text = []
    for line in lines:
        cells = [c.ljust(w) if i < 2 else c.rjust(w) for i, (c, w) in enumerate(zip(line, widths))]
        text.append("  ".join(cells[:-1]) + ("  " + line[-1] if line[-1] else ""))
    return "\n".join(t.rstrip() for t in text) + "\n"
