"""What a finished analysis reports: the summary and notes, and the result itself."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from ..observer.summary import Summary
from ..observer.timeline import ObserverResult
from ..series.request import Signal

if TYPE_CHECKING:
    from ..baselines.passivity import PassivityResult
    from ..baselines.spectral import SpectralResult
    from ..tuning.verify import Verification

__all__ = ["AnalysisReport", "BaselineReport", "SignalRun", "SignalsReport"]


@dataclass(frozen=True)
class AnalysisReport:
    """What a run of the time-domain observer reports: its key figures, how the data were
    read, the whole timeline (offline runs only), and its judgement on labelled segments."""

    summary: Summary
    notes: tuple[str, ...] = ()
    result: ObserverResult | None = None
    verification: Verification | None = None

    def exceeds(self, limit: float | None) -> bool:
        """Whether the index ever went above ``limit`` (None: never)."""
        return limit is not None and self.summary.peak_index > limit


@dataclass(frozen=True)
class SignalsReport:
    """A report per signal (each as a run on it alone reports), the notes of all, each
    once, and the summary for scripts (:func:`~vibtool.analysis.summaries.summary_document`)."""

    reports: tuple[AnalysisReport, ...]
    notes: tuple[str, ...] = ()
    document: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class BaselineReport:
    """What a baseline run (``--observer passivity|spectral``) reports: the summary for a
    terminal, the notes, the whole result, and its largest index (None for passivity)."""

    text: str
    notes: tuple[str, ...]
    result: PassivityResult | SpectralResult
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
