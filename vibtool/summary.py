"""What a person wants to know about a run: a short summary of an observer result."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .observer import ObserverResult

__all__ = ["Summary", "eta_spans", "summarize"]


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


def eta_spans(time: np.ndarray, eta: np.ndarray) -> tuple[tuple[float, float], ...]:
    """``(first, last)`` sample times of each run of consecutive samples with ``eta < 1``."""
    below = np.asarray(eta) < 1.0
    if not below.any():
        return ()
    edges = np.diff(np.concatenate(([0], below.astype(np.int8), [0])))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1) - 1
    return tuple((float(time[a]), float(time[b])) for a, b in zip(starts, ends, strict=True))


def summarize(result: ObserverResult) -> Summary:
    """Summarise an :class:`~vibtool.observer.ObserverResult`."""
    t = result.time
    ts = result.windows.sample_period
    i_peak = int(np.argmax(result.index))
    i_eta = int(np.argmin(result.eta))
    return Summary(
        samples=len(result),
        duration_s=float(t[-1] - t[0]),
        rate_hz=1.0 / ts,
        maxima=int(np.count_nonzero(result.kind > 0)),
        minima=int(np.count_nonzero(result.kind < 0)),
        peak_index_raw=float(result.index_raw.max()),
        peak_index=float(result.index[i_peak]),
        peak_index_time_s=float(t[i_peak]),
        min_eta=float(result.eta[i_eta]),
        min_eta_time_s=float(t[i_eta]),
        eta_spans=eta_spans(t, result.eta),
        time_below_one_s=float(np.count_nonzero(result.eta < 1.0) * ts),
        signal=result.signal_name,
    )
