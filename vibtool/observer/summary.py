"""The figures a person wants from an observer run: peak index, extrema, spans of eta < 1.

:class:`SummaryBuilder` computes them from timeline rows in constant memory, so a
whole run (one chunk) and ``--stream`` (many chunks) report the same figures;
:class:`Summary` holds them and renders them for a terminal.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["Summary", "SummaryBuilder"]


@dataclass(frozen=True)
class Summary:
    """Key figures of an observer run (SI units: s, Hz; index units).

    Attributes
    ----------
    samples : int
    duration_s : float
        Time from first to last sample.
    rate_hz : float
        ``1 / T_s``.
    maxima, minima : int
        Extrema found by the narrow window.
    peak_index_raw : float
    peak_index : float
        Largest rate-limited index, and ``peak_index_time_s`` when it happened.
    min_eta : float
        Smallest control ratio, first reached at ``min_eta_time_s``.
    eta_spans : tuple of (float, float)
        ``(start, end)`` times of the runs of samples where ``eta < 1``.
    time_below_one_s : float
        Total duration of those runs (sample count times ``T_s``).
    """

    samples: int
    duration_s: float
    rate_hz: float
    maxima: int
    minima: int
    peak_index_raw: float
    peak_index: float
    peak_index_time_s: float
    min_eta: float
    min_eta_time_s: float
    eta_spans: tuple[tuple[float, float], ...]
    time_below_one_s: float
    signal: str = "value"

    def to_dict(self) -> dict:
        """The summary as JSON-ready plain types."""
        data = asdict(self)
        data["eta_spans"] = [list(span) for span in self.eta_spans]
        return data

    def to_text(self) -> str:
        """A few lines for a terminal."""
        lines = [
            f"signal        {self.signal}",
            f"samples       {self.samples} over {self.duration_s:.3f} s at {self.rate_hz:.6g} Hz",
            f"extrema       {self.maxima + self.minima} ({self.maxima} maxima, {self.minima} minima)",
            f"peak index    {self.peak_index:.4g} at t = {self.peak_index_time_s:.3f} s "
            f"(raw peak {self.peak_index_raw:.4g})",
            f"smallest eta  {self.min_eta:.4g} at t = {self.min_eta_time_s:.3f} s",
        ]
        if self.eta_spans:
            shown = ", ".join(f"{a:.3f}-{b:.3f} s" for a, b in self.eta_spans[:8])
            more = f" and {len(self.eta_spans) - 8} more" if len(self.eta_spans) > 8 else ""
            lines.append(
                f"eta < 1       {len(self.eta_spans)} span(s), {self.time_below_one_s:.3f} s in all: "
                f"{shown}{more}"
            )
        else:
            lines.append("eta < 1       never (the controller would not act)")
        return "\n".join(lines) + "\n"


class SummaryBuilder:
    """Builds a :class:`Summary` from timeline chunks, in constant memory.

    The offline summary is the same builder fed one chunk, so ``--stream`` and
    the whole-log run report the same figures.
    """

    def __init__(self, signal: str, sample_period: float) -> None:
        self._signal = signal
        self._ts = sample_period
        self._n = 0
        self._first = self._last = math.nan
        self._maxima = self._minima = 0
        self._peak_raw = -math.inf
        self._peak = -math.inf
        self._peak_t = math.nan
        self._eta = math.inf
        self._eta_t = math.nan
        self._below = 0
        self._spans: list[tuple[float, float]] = []
        self._open: float | None = None  # start of a run of eta < 1 still going on
        self._prev_t = math.nan  # time of the last sample added

    def add(self, time, index_raw, index, eta, kinds) -> None:
        """Add consecutive rows and the kinds (1 / -1) of the extrema decided with them."""
        kinds = np.asarray(kinds)
        self._maxima += int(np.count_nonzero(kinds > 0))
        self._minima += int(np.count_nonzero(kinds < 0))
        if len(time) == 0:
            return
        if self._n == 0:
            self._first = float(time[0])
        self._n += len(time)
        self._last = float(time[-1])
        self._peak_raw = max(self._peak_raw, float(np.max(index_raw)))
        i = int(np.argmax(index))
        if index[i] > self._peak:
            self._peak, self._peak_t = float(index[i]), float(time[i])
        i = int(np.argmin(eta))
        if eta[i] < self._eta:
            self._eta, self._eta_t = float(eta[i]), float(time[i])
        self._add_spans(np.asarray(time), np.asarray(eta) < 1.0)

    def _add_spans(self, time: np.ndarray, below: np.ndarray) -> None:
        self._below += int(np.count_nonzero(below))
        was_below = self._open is not None
        edges = np.diff(below.astype(np.int8), prepend=np.int8(was_below))
        starts: list[float] = [] if self._open is None else [self._open]
        starts += [float(x) for x in time[np.flatnonzero(edges == 1)]]
        # a run ending at index i ended on sample i - 1, maybe the previous chunk's last
        ends = [float(time[i - 1]) if i > 0 else self._prev_t for i in np.flatnonzero(edges == -1)]
        self._spans.extend(zip(starts, ends))
        self._open = starts[len(ends)] if len(starts) > len(ends) else None
        self._prev_t = float(time[-1])

    def spans(self) -> tuple[tuple[float, float], ...]:
        """Runs of ``eta < 1`` so far, a run still going on ending at the last sample."""
        spans = list(self._spans)
        if self._open is not None:
            spans.append((self._open, self._last))
        return tuple(spans)

    def summary(self) -> Summary:
        """The figures of all rows added so far."""
        return Summary(
            samples=self._n,
            duration_s=self._last - self._first,
            rate_hz=1.0 / self._ts,
            maxima=self._maxima,
            minima=self._minima,
            peak_index_raw=self._peak_raw,
            peak_index=self._peak,
            peak_index_time_s=self._peak_t,
            min_eta=self._eta,
            min_eta_time_s=self._eta_t,
            eta_spans=self.spans(),
            time_below_one_s=self._below * self._ts,
            signal=self._signal,
        )
