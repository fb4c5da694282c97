"""What a finished analysis reports: the summary and notes, and the result itself."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from ..observer.config import ObserverConfig
from ..observer.summary import Summary
from ..observer.timeline import ObserverResult
from ..outputs.result import Result
from ..series.request import Signal

if TYPE_CHECKING:
    from ..tuning.verify import Verification

__all__ = ["AnalysisReport", "BaselineReport", "SignalRun", "SignalsReport"]


@dataclass(frozen=True)
class AnalysisReport:
    """What a run of the time-domain observer reports.

    Attributes
    ----------
    summary : Summary
        Key figures (peak index, extrema, spans of ``eta < 1``).
    notes : tuple of str
        How the data were read (messages may hold :func:`vibtool.errors.arg` references).
    result : ObserverResult or None
        The whole timeline; offline runs only (a stream keeps none).
    verification : Verification or None
        The run read on labelled calm and vibrating segments, when some were given.
    """

    summary: Summary
    notes: tuple[str, ...] = ()
    result: ObserverResult | None = None
    verification: Verification | None = None

    def exceeds(self, limit: float | None) -> bool:
        """Whether the index ever went above ``limit`` (None: never)."""
        return limit is not None and self.summary.peak_index > limit


@dataclass(frozen=True)
class SignalsReport:
    """What a run of the time-domain observer on one or several signals of a log reports.

    Attributes
    ----------
    reports : tuple of AnalysisReport
        One per signal, in output order, each as a run on that signal alone reports
        (its own notes, result and verification).
    notes : tuple of str
        How the data were read, each note once, for all signals.
    document : dict
        The summary for scripts (:func:`vibtool.analysis.summaries.summary_document`).
    """

    reports: tuple[AnalysisReport, ...]
    notes: tuple[str, ...] = ()
    document: dict[str, Any] = field(default_factory=dict)

    @property
    def several(self) -> bool:
        """Whether there is more than one signal (then outputs are in long form)."""
        return len(self.reports) > 1


@dataclass(frozen=True)
class BaselineReport:
    """What a baseline run (``--observer passivity|spectral``) reports.

    Attributes
    ----------
    text : str
        The summary for a terminal.
    notes : tuple of str
        How the data were read.
    result : Result
        The whole timeline (a PassivityResult or a SpectralResult).
    peak : float or None
        The largest index (spectral) for ``--fail-above``; None for passivity.
    """

    text: str
    notes: tuple[str, ...]
    result: Result
    peak: float | None = None

    def exceeds(self, limit: float | None) -> bool:
        """Whether the index ever went above ``limit`` (None: never)."""
        return limit is not None and self.peak is not None and self.peak > limit


@dataclass(frozen=True)
class SignalRun:
    """One signal of an analysis: as read, the observer's run over it, its key figures
    (caveats included), and what was said while observing it."""

    signal: Signal
    result: ObserverResult
    summary: Summary
    warnings: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        return self.signal.name

    @property
    def config(self) -> ObserverConfig:
        return self.result.config
