"""A survey's results: one :class:`SurveyRow` per (log, signal), held by a :class:`SurveyResult`.

Units are in the names: ``duration_s``, ``rate_hz``, ``peak_time_s``,
``eta_below_1_s`` and ``worst_recovery_s`` in seconds or hertz, ``peak_index``
in index units, ``eta_min`` without unit. A figure that is not defined (every
figure of a row with an ``error``; ``worst_recovery_s`` when no span of
``eta < 1`` ended) is None, never NaN, so rows compare equal when their figures do.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, fields
from typing import Any

from ..errors import spell
from ..observer.summary import Summary
from ..readers.patterns import natural_key

__all__ = ["COLUMNS", "SurveyResult", "SurveyRow", "figure"]


def figure(value: float) -> float | None:
    """``value`` as a row holds it: a float, or None where it is not finite."""
    value = float(value)
    return value if math.isfinite(value) else None


@dataclass(frozen=True)
class SurveyRow:
    """What a survey found for one signal of one log.

    Attributes
    ----------
    log : str
        The log's path, as the survey found it.
    signal : str
        The signal's name (as a pattern named it); ``""`` when none was asked
        for and the log could not be read.
    start_utc : str or None
        ISO 8601 UTC time of the first sample, where the log knows it.
    duration_s, samples, rate_hz : float, int, float or None
        Time from the first to the last sample, how many, and ``1 / T_s``.
    peak_index, peak_time_s : float or None
        The largest (rate-limited) index, and when it first happened (s, the
        log's times as ``analyze`` gives them: :mod:`vibtool.series.clock`).
    eta_min : float or None
        The smallest control ratio.
    eta_below_1_s, spans : float, int or None
        Total time with ``eta < 1``, and how many runs of it.
    worst_recovery_s : float or None
        The longest time from the raw index falling to ``V_min`` to ``eta``
        back at 1, over the spans that ended.
    unit : str or None
        The signal's unit where the log says it.
    warnings : tuple of str
        The run's warnings and why its figures should not be acted on.
    notes : tuple of str
        How the data were read.
    error : str or None
        Why the log or signal could not be read or analysed (then every
        figure is None).
    unmatched : str or None
        Why the row has no figures without an error: its pattern names no
        signal in this log, while another of the survey's names some (a mixed
        fleet). With ``strict``, or when no pattern names any, it is an error.
    config : str
        The observer's parameters used, as compact JSON.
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
    def of_summary(cls, log: str, signal: str, summary: Summary, **more: Any) -> SurveyRow:
        """The row of an observer run's :class:`~vibtool.observer.summary.Summary`.

        ``more`` gives the other fields (``start_utc``, ``unit``, ``warnings``,
        ``notes``, ``config``).
        """
        return cls(
            log=log,
            signal=signal,
            duration_s=figure(summary.duration_s),
            samples=int(summary.samples),
            rate_hz=figure(summary.rate_hz),
            peak_index=figure(summary.peak_index),
            peak_time_s=figure(summary.peak_index_time_s),
            eta_min=figure(summary.min_eta),
            eta_below_1_s=figure(summary.time_below_one_s),
            spans=len(summary.eta_spans),
            worst_recovery_s=figure(summary.worst_recovery_s),
            **more,
        )

    def exceeds(self, limit: float | None) -> bool:
        """Whether the index went above ``limit`` (None: never)."""
        return limit is not None and self.peak_index is not None and self.peak_index > limit

    def spelled(self, flag: Callable[[str], str] | None) -> SurveyRow:
        """The row with the parameter references of its messages rendered (:func:`~vibtool.errors.spell`)."""

        def one(text: str) -> str:
            return " ".join(spell(text, flag).split())  # one line, as the command line says it

        return dataclasses.replace(
            self,
            warnings=tuple(map(one, self.warnings)),
            notes=tuple(map(one, self.notes)),
            error=None if self.error is None else one(self.error),
            unmatched=None if self.unmatched is None else one(self.unmatched),
        )

    def log_key(self) -> tuple:
        """The survey's order of logs: by path, digits compared as numbers.

        Within a log the rows keep the order of its signals (:func:`~vibtool.survey.run.survey_log`).
        """
        return natural_key(self.log)

    def sort_key(self) -> tuple:
        """By log, then signal, digits compared as numbers: the worst-first table's tie break."""
        return natural_key(self.log), natural_key(self.signal)

    def severity_key(self) -> tuple:
        """Worst first: errors, then the highest peak index, the longest time with eta < 1."""
        peak = -math.inf if self.peak_index is None else self.peak_index
        below = self.eta_below_1_s or 0.0
        return (self.error is None, -peak, -below, *self.sort_key())


#: The columns of a survey table, in order.
COLUMNS = tuple(f.name for f in fields(SurveyRow))


@dataclass(frozen=True)
class SurveyResult:
    """The rows of a survey, in its order (by log, then each log's signals as ``analyze`` orders them).

    Attributes
    ----------
    rows : tuple of SurveyRow
    """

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

    @property
    def logs(self) -> int:
        """How many logs the rows come from."""
        return len({r.log for r in self.rows})

    def exceeding(self, limit: float | None) -> tuple[SurveyRow, ...]:
        """The rows whose index went above ``limit``, worst first."""
        return tuple(sorted((r for r in self.rows if r.exceeds(limit)), key=SurveyRow.severity_key))

    def worst_first(self) -> tuple[SurveyRow, ...]:
        """The rows sorted worst first (:meth:`SurveyRow.severity_key`), for a person."""
        return tuple(sorted(self.rows, key=SurveyRow.severity_key))

    def columns(self) -> dict[str, list[Any]]:
        """The rows as columns, :data:`COLUMNS` in order (a DataFrame's constructor takes it)."""
        return {name: [getattr(r, name) for r in self.rows] for name in COLUMNS}
