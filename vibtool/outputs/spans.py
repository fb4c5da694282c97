"""Spans of η < 1 as vibtool publishes them: start, end, least η and recovery time.

A span is a run of consecutive samples with ``eta < 1``; its ``start`` and ``end``
are the times of its first and last sample (the spans of
:attr:`vibtool.observer.summary.Summary.eta_spans`). ``eta_min`` is the least η
in it. ``recovery`` is how long η stayed below 1 after the raw index had fallen
back to ``V_min`` for good: ``T_s`` times the number of its samples after the
last one whose raw index exceeds ``V_min`` (the rate limiter's lag, what a
fall limit costs). A span still open when the log ends has not recovered: NaN.

:class:`SpanTracker` finds them chunk by chunk in constant memory, so a whole
run (one chunk) and a stream (many) report the same spans; :func:`eta_spans`
is the whole-run call.
"""

from __future__ import annotations

import math

import numpy as np

from .channels import SPAN_FIELDS

__all__ = ["SpanTracker", "eta_spans"]


def _columns(rows: list[tuple[float, float, float, float]]) -> dict[str, np.ndarray]:
    table = np.array(rows, dtype=np.float64).reshape(len(rows), len(SPAN_FIELDS))
    return {name: table[:, k].copy() for k, name in enumerate(SPAN_FIELDS)}


class SpanTracker:
    """Spans of ``eta < 1`` from consecutive timeline chunks.

    Parameters
    ----------
    v_min : float
        ``V_min`` of the observer (index units).
    sample_period : float
        ``T_s`` (s).
    """

    def __init__(self, v_min: float, sample_period: float) -> None:
        self._v_min = float(v_min)
        self._ts = float(sample_period)
        self._start: float | None = None  # the open span's first time
        self._eta_min = math.inf  # its least eta so far
        self._after = 0  # its samples since the last raw index above V_min
        self._last_t = math.nan  # time of the last sample added

    def add(
        self, time: np.ndarray, index_raw: np.ndarray, eta: np.ndarray
    ) -> dict[str, np.ndarray]:
        """Add consecutive rows; return the spans they close.

        Parameters
        ----------
        time, index_raw, eta : ndarray
            Equal-length timeline columns (s, index units, -).

        Returns
        -------
        dict of str to ndarray
            :data:`~vibtool.outputs.channels.SPAN_FIELDS` of each span that ended
            in these rows, in order.
        """
        t = np.asarray(time, dtype=np.float64)
        n = t.size
        if n == 0:
            return _columns([])
        below = np.asarray(eta) < 1.0
        hot = np.asarray(index_raw) > self._v_min
        carried = self._start is not None
        edges = np.diff(np.concatenate(([carried], below, [False])).astype(np.int8))
        starts = np.flatnonzero(edges == 1).tolist()
        ends = np.flatnonzero(edges == -1).tolist()  # one past each run's last row
        closed: list[tuple[float, float, float, float]] = []
        for k, (a, b) in enumerate(zip(([0] if carried else []) + starts, ends, strict=True)):
            joins = carried and k == 0
            if not joins:
                self._start, self._eta_min, self._after = float(t[a]), math.inf, 0
            if b > a:
                self._eta_min = min(self._eta_min, float(np.min(eta[a:b])))
                last_hot = np.flatnonzero(hot[a:b])
                self._after = (
                    b - a - 1 - int(last_hot[-1]) if last_hot.size else self._after + b - a
                )
            if b == n:  # still below at the end of these rows: open
                break
            end = float(t[b - 1]) if b > 0 else self._last_t
            assert self._start is not None
            closed.append((self._start, end, self._eta_min, self._after * self._ts))
            self._start = None
        self._last_t = float(t[-1])
        return _columns(closed)

    def close(self) -> dict[str, np.ndarray]:
        """The span still open at the end of the log, if any (its recovery NaN).

        Returns
        -------
        dict of str to ndarray
            No row, or one.
        """
        if self._start is None:
            return _columns([])
        row = (self._start, self._last_t, self._eta_min, math.nan)
        self._start = None
        return _columns([row])


def eta_spans(
    time: np.ndarray,
    index_raw: np.ndarray,
    eta: np.ndarray,
    *,
    v_min: float,
    sample_period: float,
) -> dict[str, np.ndarray]:
    """Every span of ``eta < 1`` of a whole timeline.

    Parameters
    ----------
    time, index_raw, eta : ndarray
        The timeline's columns (s, index units, -).
    v_min : float
        ``V_min`` (index units).
    sample_period : float
        ``T_s`` (s).

    Returns
    -------
    dict of str to ndarray
        :data:`~vibtool.outputs.channels.SPAN_FIELDS`, a row per span in time order.
    """
    tracker = SpanTracker(v_min, sample_period)
    closed = tracker.add(time, index_raw, eta)
    last = tracker.close()
    return {name: np.concatenate((closed[name], last[name])) for name in SPAN_FIELDS}
