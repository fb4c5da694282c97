"""Spans of η < 1 as vibtool publishes them: start, end, least η and recovery time.

A span is a run of consecutive samples with ``eta < 1``; its ``start`` and ``end``
are the times of its first and last sample (the spans of
:attr:`vibtool.observer.summary.Summary.eta_spans`). ``eta_min`` is the least η
in it. ``recovery`` is the summary's (:attr:`~vibtool.observer.summary.Summary.eta_recovery_s`):
the time from the raw index falling to ``V_min`` (and staying there) to η back
at 1, what a fall limit costs. A span still open when the log ends has not
recovered: NaN.

:class:`SpanTracker` finds them chunk by chunk in constant memory, so a whole
run (one chunk) and a stream (many) report the same spans; :func:`eta_spans`
is the whole-run call.
"""

from __future__ import annotations

import numpy as np

from ..observer.summary import SummaryBuilder
from .channels import SPAN_FIELDS

__all__ = ["SpanTracker", "eta_spans"]


def _columns(rows: list[tuple[float, float, float, float]]) -> dict[str, np.ndarray]:
    table = np.array(rows, dtype=np.float64).reshape(len(rows), len(SPAN_FIELDS))
    return {name: table[:, k].copy() for k, name in enumerate(SPAN_FIELDS)}


class SpanTracker:
    """Spans of ``eta < 1`` from consecutive timeline chunks, as they close.

    A view on :class:`~vibtool.observer.summary.SummaryBuilder`, which holds the
    one definition of a span and its recovery: the summary, the files and the
    live view publish the same spans.

    Parameters
    ----------
    v_min : float
        ``V_min`` of the observer (index units).
    sample_period : float
        ``T_s`` (s).
    """

    def __init__(self, v_min: float, sample_period: float) -> None:
        self._builder = SummaryBuilder("spans", float(sample_period), v_min=float(v_min))
        self._sent = 0  # spans returned so far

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
        self._builder.add(time, index_raw, index_raw, eta, ())
        ended = self._builder.ended()
        rows = [self._builder.span(k) for k in range(self._sent, ended)]
        self._sent = ended
        return _columns(rows)

    def close(self) -> dict[str, np.ndarray]:
        """The span still open at the end of the log, if any (its recovery NaN).

        Returns
        -------
        dict of str to ndarray
            No row, or one.
        """
        open_span = len(self._builder.spans()) > self._builder.ended()
        return _columns([self._builder.span(self._sent)] if open_span else [])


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
