"""``vibtool topics``: what a log holds (topics, fields, columns), to choose ``--signal``."""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import TYPE_CHECKING

import click

from .options import format_option, ros_distro_option
from .session import as_json, stdout_is_terminal

if TYPE_CHECKING:
    from ..readers.contents import LogInventory


@click.command()
@click.argument("log", metavar="FILE")
@format_option(("text", "json"), "Output format [default: text on a terminal, else json].")
@ros_distro_option()
def topics(log: str, fmt: str | None, ros_distro: str | None) -> int:
    """List what a log holds, to choose --signal.

    For bags and MCAP: each topic with its type, message count, time span,
    rate (Hz, as analyze --time-source log reads it), mean rate and jitter,
    and its numeric field paths (arrays with their lengths). For CSV and
    Parquet: columns, types, rows, and the rate, span and start analyze
    reports.

    \b
    Examples:
      vibtool topics run.bag
      vibtool topics rosbag2_folder/ --format json | jq '.topics[].name'
      vibtool topics log.csv
    """
    from ..readers import inventory

    inv = inventory(log, ros_distro=ros_distro)
    fmt = fmt or ("text" if stdout_is_terminal() else "json")
    click.echo(as_json(inv.to_dict()) if fmt == "json" else format_inventory(inv), nl=False)
    return 0


def format_inventory(inv: LogInventory) -> str:
    """The text ``vibtool topics`` prints: a table, then each topic's numeric fields."""
    lines = _table_text(inv) if inv.is_table else _topics_text(inv)
    lines += [f"note: {n}" for n in inv.notes]
    return "\n".join(lines) + "\n"


def _num(value: float | None, digits: int = 4) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}g}"


def _table(rows: list[list[str]], right: set[int]) -> Iterator[str]:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for row in rows:
        cells = [
            c.rjust(w) if i in right else c.ljust(w) for i, (c, w) in enumerate(zip(row, widths))
        ]
        yield "  ".join(cells).rstrip()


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
    head = f"{inv.source}: {inv.format}, {inv.rows} rows, {len(inv.columns)} columns"
    if inv.time_column is not None:
        timing = inv.to_dict()
        head += (
            f"; time column {inv.time_column!r}: span {_num(timing['span_s'], 6)} s, "
            f"rate {_num(timing['rate_hz'])} Hz, jitter {_num(timing['jitter_s'], 3)} s"
        )
        if timing["start_utc"] is not None:
            head += f", from {timing['start_utc']}"
    rows = [["column", "type", ""]]
    for c in inv.columns:
        rows.append(
            [c.name, c.dtype, "time" if c.is_time else ("" if c.numeric else "not numeric")]
        )
    return [head, "", *_table(rows, set())]
