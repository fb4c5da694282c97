"""What a log holds, to choose ``--signal``: the library side of ``vibtool topics``."""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator
from pathlib import Path

from ..errors import VibtoolWarning
from . import keep_open, open_source
from .contents import ColumnInfo, FieldInfo, LogInventory, Timing, TopicInfo, iso_utc

__all__ = [
    "ColumnInfo",
    "FieldInfo",
    "LogInventory",
    "Timing",
    "TopicInfo",
    "format_inventory",
    "inventory",
]


def inventory(
    source: str | Path, *, ros_distro: str | None = None, timing: bool = True
) -> LogInventory:
    """List what the log ``source`` holds (``"-"``: standard input).

    Parameters
    ----------
    source : str or Path
        A bag (ROS 1 file, ROS 2 folder or ``.db3``), an MCAP, CSV or Parquet
        file, or a log of any registered format.
    ros_distro : str, optional
        For bags without type definitions: the distribution whose types to assume.
    timing : bool
        False when only the names matter (signal patterns): a message log then
        reads one message per topic instead of all, and its timing is left out.

    Returns
    -------
    LogInventory

    Raises
    ------
    InputError
        If the log is missing, damaged or of unknown format.
    """
    with keep_open():
        handle, reader = open_source(source)
        inv = reader.inventory(handle, label=str(source), ros_distro=ros_distro, timing=timing)
    for text in dict.fromkeys(inv.warnings):  # data, and said once
        warnings.warn(text, VibtoolWarning, stacklevel=2)
    return inv


def _num(value: float | None, digits: int = 4) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}g}"


def _table(rows: list[list[str]], right: set[int]) -> Iterator[str]:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for row in rows:
        cells = [
            c.rjust(w) if i in right else c.ljust(w) for i, (c, w) in enumerate(zip(row, widths))
        ]
        yield "  ".join(cells).rstrip()


def format_inventory(inv: LogInventory) -> str:
    """The text ``vibtool topics`` prints: a table, then each topic's numeric fields."""
    lines = _table_text(inv) if inv.is_table else _topics_text(inv)
    lines += [f"note: {n}" for n in inv.notes]
    return "\n".join(lines) + "\n"


def _topics_text(inv: LogInventory) -> list[str]:
    whole = inv.to_dict()
    head = (
        f"{inv.source}: {inv.format}, {len(inv.topics)} topics, {whole['message_count']} messages"
    )
    if whole["start_utc"] is not None:
        head += f", span {_num(whole['span_s'], 6)} s from {whole['start_utc']}"
    lines = [head, ""]
    if not inv.topics:
        return lines[:1]
    rows = [["topic", "type", "messages", "span (s)", "rate (Hz)", "mean (Hz)", "jitter (s)"]]
    for t in inv.topics:
        rows.append(
            [
                t.name,
                t.type,
                str(t.timing.count),
                _num(t.timing.span_s, 6),
                _num(t.timing.rate_hz),
                _num(t.timing.mean_rate_hz),
                _num(t.timing.jitter_s, 3),
            ]
        )
    lines += _table(rows, {2, 3, 4, 5, 6})
    lines += ["", "numeric fields (--signal /topic.field):"]
    for t in inv.topics:
        shown = ", ".join(f.shown() for f in t.fields) or "(none)"
        lines.append(f"  {t.name}: {shown}")
        named: dict[tuple[str, ...], list[str]] = {}
        for f in t.fields:
            if f.names is not None:
                named.setdefault(f.names, []).append(f"{f.path}[NAME]")
        for names, paths in named.items():
            lines.append(f"    NAME in {', '.join(paths)}: {', '.join(names)}")
    return lines


def _table_text(inv: LogInventory) -> list[str]:
    timing = inv.timing or Timing(0)
    head = f"{inv.source}: {inv.format}, {inv.rows} rows, {len(inv.columns)} columns"
    if inv.time_column is not None:
        head += (
            f"; time column {inv.time_column!r}: span {_num(timing.span_s, 6)} s, "
            f"rate {_num(timing.rate_hz)} Hz, jitter {_num(timing.jitter_s, 3)} s"
        )
        if timing.start_ns is not None:
            head += f", from {iso_utc(timing.start_ns)}"
    rows = [["column", "type", ""]]
    for c in inv.columns:
        rows.append(
            [c.name, c.dtype, "time" if c.is_time else ("" if c.numeric else "not numeric")]
        )
    return [head, "", *_table(rows, set())]
