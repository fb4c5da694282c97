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
    """A time-domain run's key figures, reading notes, timeline (offline only) and judgement."""

    summary: Summary
    notes: tuple[str, ...] = ()
    result: ObserverResult | None = None
    verification: Verification | None = None

    def exceeds(self, limit: float | None) -> bool:
        """Whether the index ever went above ``limit`` (None: never)."""
        return limit is not None and self.summary.peak_index > limit


@dataclass(frozen=True)
class SignalsReport:
    """A report per signal (as a run on it alone), the notes of all once, the summary for scripts."""

    reports: tuple[AnalysisReport, ...]
    notes: tuple[str, ...] = ()
    document: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class BaselineReport:
    """A baseline run's terminal summary, notes, result and largest index (None: passivity)."""

    text: str
    notes: tuple[str, ...]
    result: PassivityResult | SpectralResult
    peak: float | None = None

    def exceeds(self, limit: float | None) -> bool:
        """Whether the index ever went above ``limit`` (None: never)."""
        return limit is not None and self.peak is not None and self.peak > limit


@dataclass(frozen=True)
class SignalRun:
    """One signal of an analysis: as read, the observer's run, its figures, what observing said."""

    signal: Signal
    result: ObserverResult
    summary: Summary
    warnings: tuple[str, ...] = ()
