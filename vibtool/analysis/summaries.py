"""An analysis's summary for scripts (``--summary``, ``--summary-output``), as JSON or a table:
the fields of docs/outputs.md, JSON floats as ``repr``, nan and inf as ``null``."""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Collection, Mapping, Sequence
from pathlib import Path
from typing import Any, BinaryIO

from ..errors import spell
from .reports import SignalRun

__all__ = ["aligned", "finite", "summary_document", "write_summary"]

Flag = Callable[[str], str] | None


def finite(value: float) -> float | None:
    """``value`` as a float, None for nan and inf."""
    return float(value) if math.isfinite(value) else None


def _signal_summary(run: SignalRun, flag: Flag = None) -> dict[str, Any]:
    s, signal = run.summary, run.signal
    recoveries = s.eta_recovery_s or (math.nan,) * len(s.eta_spans)
    spans = [
        {
            "start_s": finite(start),
            "end_s": finite(end),
            "eta_min": finite(least),
            "recovery_s": finite(recovery),
        }
        for (start, end), least, recovery in zip(s.eta_spans, s.eta_span_min, recoveries)
    ]
    said = dict.fromkeys((*s.caveats, *run.warnings))
    return {
        "signal": signal.name,
        "unit": signal.unit,
        "samples": s.samples,
        "rate_hz": finite(s.rate_hz),
        "span_s": finite(s.duration_s),
        "start_utc": s.start_utc,
        "peak_index": finite(s.peak_index),
        "peak_time_s": finite(s.peak_index_time_s),
        "peak_index_raw": finite(s.peak_index_raw),
        "eta_min": finite(s.min_eta),
        "eta_min_time_s": finite(s.min_eta_time_s),
        "eta_below_1_s": finite(s.time_below_one_s),
        "spans": spans,
        "maxima": s.maxima,
        "minima": s.minima,
        "judged": s.judged,
        "warnings": [spell(text, flag) for text in said],
        "notes": [spell(text, flag) for text in signal.notes],
        "config": {
            k: finite(v) if isinstance(v, float) else v
            for k, v in run.result.config.to_dict().items()
        },
    }


def summary_document(
    source: str | Path,
    runs: Sequence[SignalRun],
    warnings: Sequence[str] = (),
    flag: Flag = None,
) -> dict[str, Any]:
    """``{"source": ..., "warnings": [...], "signals": [...]}``: the log, what reading it
    said (``warnings``), and each signal's figures, parameter references spelled by ``flag``."""
    return {
        "source": str(source),
        "warnings": [spell(text, flag) for text in dict.fromkeys(warnings)],
        "signals": [_signal_summary(run, flag) for run in runs],
    }


def _num(value: object, digits: int = 4) -> str:
    return "-" if not isinstance(value, (int, float)) else f"{value:.{digits}g}"


def aligned(rows: list[list[str]], right: Collection[int]) -> list[str]:
    """Rows of cells as lines of aligned columns, the ``right`` ones aligned right."""
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return [
        "  ".join(
            c.rjust(w) if i in right else c.ljust(w) for i, (c, w) in enumerate(zip(r, widths))
        ).rstrip()
        for r in rows
    ]


def _summary_text(document: Mapping[str, Any]) -> str:
    """Tables for a terminal, figures to 4 digits: a row per signal, a row per span of eta < 1."""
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
    lines = [f"{document['source']}: {len(signals)} signal(s)", "", *aligned(table, range(1, 8))]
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
        lines += ["", "spans of eta < 1:", *aligned(spans, {1, 2, 3, 4})]
    said = [f"Warning: {text}" for text in document["warnings"]]
    said += [f"Warning: {text}" for s in signals for text in s["warnings"]]
    if said:
        lines += ["", *said]
    return "\n".join(lines) + "\n"


def write_summary(out: BinaryIO | str | Path, fmt: str, document: Mapping[str, Any]) -> None:
    """Write the :func:`summary_document` as ``json`` or a ``table`` to a stream (left open,
    flushed) or a file."""
    if fmt == "json":
        text = json.dumps(document, indent=2, ensure_ascii=False, allow_nan=False) + "\n"
    else:
        text = _summary_text(document)
    if isinstance(out, (str, Path)):
        Path(out).write_bytes(text.encode("utf-8"))
        return
    out.write(text.encode("utf-8"))
    out.flush()
