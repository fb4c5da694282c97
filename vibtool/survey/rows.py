"""A survey's rows, one per (log, signal), written as CSV, JSON, Parquet or a table (docs/survey.md,
"The rows"); a figure not defined is None, never NaN, so rows compare equal when their figures do."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO

from ..analysis.summaries import aligned, finite
from ..errors import InputError, cut, spell
from ..readers.patterns import natural_key

if TYPE_CHECKING:
    from ..analysis.reports import SignalRun

__all__ = ["COLUMNS", "FORMATS", "SurveyResult", "SurveyRow", "write_rows"]


@dataclass(frozen=True)
class SurveyRow:
    """What a survey found for one signal of one log: the columns of docs/survey.md.

    ``signal`` is ``""`` when none was asked for and the log could not be read; an ``error``
    leaves every figure None; ``unmatched`` says why a row has neither figures nor error (its
    pattern names nothing in this log, another's names something); ``config`` is compact JSON.
    """

    log: str
    signal: str
    start_utc: str | None = None
    duration_s: float | None = None
    samples: int | None = None
    rate_hz: float | None = None
    peak_index: float | None = None
    peak_time_s: float | None = None
    eta_min: float | None = None
    eta_below_1_s: float | None = None
    spans: int | None = None
    worst_recovery_s: float | None = None
    unit: str | None = None
    warnings: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    error: str | None = None
    unmatched: str | None = None
    config: str = ""

    @classmethod
    def of_run(cls, log: str, signal: str, run: SignalRun, config: str) -> SurveyRow:
        """The row of one signal's run."""
        s = run.summary
        return cls(
            log=log,
            signal=signal,
            start_utc=s.start_utc,
            duration_s=finite(s.duration_s),
            samples=int(s.samples),
            rate_hz=finite(s.rate_hz),
            peak_index=finite(s.peak_index),
            peak_time_s=finite(s.peak_index_time_s),
            eta_min=finite(s.min_eta),
            eta_below_1_s=finite(s.time_below_one_s),
            spans=len(s.eta_spans),
            worst_recovery_s=finite(s.worst_recovery_s),
            unit=run.signal.unit,
            warnings=(*dict.fromkeys((*run.signal.warnings, *run.warnings)), *s.caveats),
            notes=tuple(run.signal.notes),
            config=config,
        )

    def spelled(self, flag: Callable[[str], str] | None) -> SurveyRow:
        """The row with its messages' parameter references spelled, each on one line."""

        def one(text: str) -> str:
            return " ".join(spell(text, flag).split())

        return dataclasses.replace(
            self,
            warnings=tuple(map(one, self.warnings)),
            notes=tuple(map(one, self.notes)),
            error=None if self.error is None else one(self.error),
            unmatched=None if self.unmatched is None else one(self.unmatched),
        )

    def severity_key(self) -> tuple:
        """Worst first: errors, then the highest peak index, the longest time with eta < 1."""
        peak = -math.inf if self.peak_index is None else self.peak_index
        below = self.eta_below_1_s or 0.0
        return (self.error is None, -peak, -below, natural_key(self.log), natural_key(self.signal))


#: The columns of a survey table, in order.
COLUMNS = tuple(f.name for f in fields(SurveyRow))


@dataclass(frozen=True)
class SurveyResult:
    """The rows of a survey, by log, then each log's signals in the order ``analyze`` gives them."""

    rows: tuple[SurveyRow, ...]

    def __iter__(self) -> Iterator[SurveyRow]:
        return iter(self.rows)

    def __len__(self) -> int:
        return len(self.rows)

    @property
    def failed(self) -> tuple[SurveyRow, ...]:
        """The rows with an error."""
        return tuple(r for r in self.rows if r.error is not None)

    @property
    def unmatched(self) -> tuple[SurveyRow, ...]:
        """The rows of patterns that name no signal in their log (not errors)."""
        return tuple(r for r in self.rows if r.unmatched is not None)

    def exceeding(self, limit: float | None) -> tuple[SurveyRow, ...]:
        """The rows whose index went above ``limit`` (None: none), worst first."""
        if limit is None:
            return ()
        return tuple(
            r for r in self.worst_first() if r.peak_index is not None and r.peak_index > limit
        )

    def worst_first(self) -> tuple[SurveyRow, ...]:
        """The rows sorted worst first (:meth:`SurveyRow.severity_key`), for a person."""
        return tuple(sorted(self.rows, key=SurveyRow.severity_key))

    def columns(self) -> dict[str, list[Any]]:
        """The rows as columns, :data:`COLUMNS` in order (a DataFrame's constructor takes it)."""
        return {name: [getattr(r, name) for r in self.rows] for name in COLUMNS}


#: What a survey can be written as (``parquet`` to files only).
FORMATS = ("csv", "json", "parquet", "table")
_SUFFIXES = {".csv": "csv", ".json": "json", ".parquet": "parquet", ".pq": "parquet"}
_LISTS = ("warnings", "notes")
_INTS = ("samples", "spans")
_TEXTS = ("log", "signal", "start_utc", "unit", "error", "unmatched", "config")


def survey_format(path: str | Path) -> str:
    """The format (``csv``, ``json``, ``parquet``) a survey file's suffix names; InputError else."""
    from ..outputs.files import format_by_suffix

    return format_by_suffix(path, _SUFFIXES, "survey", "survey table")


def _csv(rows: Sequence[SurveyRow]) -> bytes:
    def cell(name: str, value: Any) -> str:
        if value is None:
            return ""
        return " | ".join(value) if name in _LISTS else str(value)  # a float's str is its repr

    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(COLUMNS)
    for row in rows:
        writer.writerow([cell(n, getattr(row, n)) for n in COLUMNS])
    return text.getvalue().encode("utf-8", "surrogateescape")  # a path that is not UTF-8


def _json(rows: Sequence[SurveyRow]) -> bytes:
    objects = []
    for row in rows:
        data: dict[str, Any] = {n: getattr(row, n) for n in COLUMNS}  # tuples as arrays
        data["config"] = json.loads(row.config) if row.config else None
        objects.append(data)
    # ASCII escapes keep a path that is not UTF-8 (a lone surrogate) valid JSON text
    return (json.dumps(objects, indent=1, allow_nan=False) + "\n").encode("ascii")


def _parquet(out: BinaryIO, rows: Sequence[SurveyRow]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    def text(value: str | None) -> str | None:  # Parquet strings are UTF-8: escape a path's bytes
        return None if value is None else value.encode("utf-8", "backslashreplace").decode()

    arrays = []
    for name in COLUMNS:
        values = [getattr(r, name) for r in rows]
        if name in _LISTS:
            arrays.append(pa.array([list(map(text, vs)) for vs in values], pa.list_(pa.string())))
        elif name in _TEXTS:
            arrays.append(pa.array(list(map(text, values)), pa.string()))
        else:
            arrays.append(pa.array(values, pa.int64() if name in _INTS else pa.float64()))
    pq.write_table(pa.Table.from_arrays(arrays, names=list(COLUMNS)), out)


def write_rows(out: BinaryIO, fmt: str, rows: Sequence[SurveyRow]) -> None:
    """Write ``rows`` to ``out`` (left open, flushed) in ``fmt``, one of :data:`FORMATS`."""
    if fmt == "parquet":
        _parquet(out, rows)
    elif fmt in ("csv", "json", "table"):
        out.write({"csv": _csv, "json": _json, "table": _table}[fmt](rows))
    else:
        raise InputError(f"unknown survey format {fmt!r}; valid: {', '.join(FORMATS)}")
    out.flush()


def _num(value: float | int | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def _remark(row: SurveyRow, width: int = 100) -> str:
    """The error, why nothing matched, or the first warning and how many more, cut to ``width``."""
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


def _table(rows: Sequence[SurveyRow]) -> bytes:
    """The main figures of ``rows`` aligned for a terminal (a long log or signal keeps its end)."""
    head = ["log", "signal", "peak", "at (s)", "eta_min", "eta<1 (s)", "spans", "recov (s)"]
    head += ["length (s)", "rate (Hz)", ""]
    lines = [head]
    for r in rows:
        lines.append(
            [
                cut(r.log, 40, keep_end=True),
                cut(r.signal, 32, keep_end=True),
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
    text = "\n".join(aligned(lines, range(2, len(head)))) + "\n"
    return text.encode("utf-8", "surrogateescape")  # a path that is not UTF-8
