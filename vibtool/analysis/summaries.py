"""An analysis's summary for scripts (``--summary``, ``--summary-output``), as JSON or a table.

Its fields per signal are listed in docs/outputs.md; JSON floats are ``repr`` (they
round-trip), nan and inf ``null``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, BinaryIO

from ..errors import spell
from ..readers.contents import iso_utc
from .reports import SignalRun

__all__ = ["SUMMARY_FORMATS", "signal_summary", "summary_document", "summary_text", "write_summary"]

#: The forms of a summary: ``json`` for scripts, ``table`` for a person.
SUMMARY_FORMATS = ("table", "json")

Flag = Callable[[str], str] | None


def _float(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def signal_summary(run: SignalRun, flag: Flag = None) -> dict[str, Any]:
    """The summary of one signal as JSON-ready plain types.

    Parameters
    ----------
    run : SignalRun
        The signal and the observer's run on it.
    flag : callable, optional
        Spells parameter references in the warnings (:func:`~vibtool.errors.spell`).

    Returns
    -------
    dict
        The fields the module lists, in that order.
    """
    s, signal = run.summary, run.signal
    recoveries = s.eta_recovery_s or (math.nan,) * len(s.eta_spans)
    spans = [
        {
            "start_s": _float(start),
            "end_s": _float(end),
            "eta_min": _float(least),
            "recovery_s": _float(recovery),
        }
        for (start, end), least, recovery in zip(s.eta_spans, s.eta_span_min, recoveries)
    ]
    said = dict.fromkeys((*s.caveats, *run.warnings))
    return {
        "signal": signal.name,
        "unit": signal.unit,
        "samples": s.samples,
        "rate_hz": _float(s.rate_hz),
        "span_s": _float(s.duration_s),
        "start_utc": None if signal.start_utc_ns is None else iso_utc(signal.start_utc_ns),
        "peak_index": _float(s.peak_index),
        "peak_time_s": _float(s.peak_index_time_s),
        "peak_index_raw": _float(s.peak_index_raw),
        "eta_min": _float(s.min_eta),
        "eta_min_time_s": _float(s.min_eta_time_s),
        "eta_below_1_s": _float(s.time_below_one_s),
        "spans": spans,
        "maxima": s.maxima,
        "minima": s.minima,
        "judged": s.judged,
        "warnings": [spell(text, flag) for text in said],
        "notes": [spell(text, flag) for text in signal.notes],
        "config": {k: _clean(v) for k, v in run.config.to_dict().items()},
    }


def _clean(value: object) -> object:
    return _float(value) if isinstance(value, float) else value


def summary_document(
    source: str | Path,
    runs: Sequence[SignalRun],
    warnings: Sequence[str] = (),
    flag: Flag = None,
) -> dict[str, Any]:
    """The summary of an analysis: the log, what reading it said, and each signal's figures.

    Parameters
    ----------
    source : str or Path
        The log as given.
    runs : sequence of SignalRun
        The signals, in output order.
    warnings : sequence of str
        What was said while reading the log (not of one signal).
    flag : callable, optional
        Spells parameter references.

    Returns
    -------
    dict
        ``{"source": ..., "warnings": [...], "signals": [...]}``, a
        :func:`signal_summary` per signal.
    """
    return {
        "source": str(source),
        "warnings": [spell(text, flag) for text in dict.fromkeys(warnings)],
        "signals": [signal_summary(run, flag) for run in runs],
    }


def _num(value: object, digits: int = 4) -> str:
    return "-" if not isinstance(value, (int, float)) else f"{value:.{digits}g}"


def _rows(rows: list[list[str]], right: set[int]) -> list[str]:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return [
        "  ".join(
            c.rjust(w) if i in right else c.ljust(w) for i, (c, w) in enumerate(zip(r, widths))
        ).rstrip()
        for r in rows
    ]


def summary_text(document: Mapping[str, Any]) -> str:
    """The summary as tables for a terminal: a row per signal, then a row per span of eta < 1.

    Parameters
    ----------
    document : mapping
        From :func:`summary_document`.

    Returns
    -------
    str
        Lines ending in a newline; figures to 4 significant digits (JSON has them all).
    """
    signals = document["signals"]
    head = ["signal", "samples", "rate (Hz)", "span (s)", "peak index", "at (s)", "eta<1 (s)"]
    head += ["spans"]
    table = [head]
    for s in signals:
        table.append(
            [
                s["signal"],
                str(s["samples"]),
                _num(s["rate_hz"], 6),
                _num(s["span_s"], 6),
                _num(s["peak_index"]),
                _num(s["peak_time_s"], 6),
                _num(s["eta_below_1_s"]) if s["judged"] else "not judged",
                str(len(s["spans"])),
            ]
        )
    lines = [f"{document['source']}: {len(signals)} signal(s)", "", *_rows(table, set(range(1, 8)))]
    spans = [["signal", "start (s)", "end (s)", "least eta", "recovery (s)"]]
    for s in signals:
        for span in s["spans"]:
            spans.append(
                [
                    s["signal"],
                    _num(span["start_s"], 6),
                    _num(span["end_s"], 6),
                    _num(span["eta_min"]),
                    _num(span["recovery_s"]),
                ]
            )
    if len(spans) > 1:
        lines += ["", "spans of eta < 1:", *_rows(spans, {1, 2, 3, 4})]
    said = [f"Warning: {text}" for text in document["warnings"]]
    said += [f"Warning: {text}" for s in signals for text in s["warnings"]]
    if said:
        lines += ["", *said]
    return "\n".join(lines) + "\n"


def write_summary(out: BinaryIO | str | Path, fmt: str, document: Mapping[str, Any]) -> None:
    """Write the summary as JSON or as the terminal's tables.

    Parameters
    ----------
    out : binary file, str or Path
        A stream (left open, flushed), or a file to create.
    fmt : str
        One of :data:`SUMMARY_FORMATS`.
    document : mapping
        From :func:`summary_document`.

    Raises
    ------
    ValueError
        For another format.
    """
    if fmt == "json":
        text = json.dumps(document, indent=2, ensure_ascii=False, allow_nan=False) + "\n"
    elif fmt == "table":
        text = summary_text(document)
    else:
        raise ValueError(f"a summary is {' or '.join(SUMMARY_FORMATS)}, not {fmt!r}")
    if isinstance(out, (str, Path)):
        Path(out).write_bytes(text.encode("utf-8"))
        return
    out.write(text.encode("utf-8"))
    out.flush()
