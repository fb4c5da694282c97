"""What ``tune --from`` finds: a tuning from a log's segments, or a survey of a log without any."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..observer.config import significant
from ..series.segments import Segment
from .report import survey_report, tuning_report
from .search import Candidate
from .spectra import Bands, Peak, Spectrum
from .table1 import Tuning
from .verify import Verification

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["LogSurvey", "LogTuning"]


@dataclass(frozen=True)
class LogTuning:
    """A tuning from a log, with what it rests on; ``tuning`` is None if it failed.

    Attributes
    ----------
    segments : tuple of Segment
    logs : tuple of str
        The labels table's name of each segment's log (empty: one log).
    calm_spectrum, vibrating_spectrum : Spectrum
    bands : Bands or None
        None when the vibrating spectrum rises nowhere above the calm one.
    table1, tuning : Tuning or None
        Table 1 for the measured band, and the tuning fitted to the data (None:
        the segments cannot be separated; ``problem`` says why).
    chosen : Candidate or None
        The narrow window and deadband used.
    remedy : str
        ``table1`` (Table 1's T_n separates), ``narrow`` (longer T_n),
        ``deadband`` (min_amplitude), ``both`` or ``none``.
    separations : tuple of (str, float)
        The best separation of each remedy tried (``table1`` first), by name.
    verification : Verification or None
        The fitted tuning's one pass over the whole log, read on the segments.
    recovery_s : float or None
        The recovery the saturation and fall limit were set for (s).
    changes : tuple of str
        What differs from Table 1, and why.
    problem, signal_name, signal_unit : str or None
    """

    segments: tuple[Segment, ...]
    calm_spectrum: Spectrum
    vibrating_spectrum: Spectrum
    bands: Bands | None
    logs: tuple[str, ...] = ()
    table1: Tuning | None = None
    tuning: Tuning | None = None
    chosen: Candidate | None = None
    remedy: str = "none"
    separations: tuple[tuple[str, float], ...] = ()
    verification: Verification | None = None
    recovery_s: float | None = None
    changes: tuple[str, ...] = ()
    problem: str | None = None
    signal_name: str | None = None
    signal_unit: str | None = None

    @property
    def ok(self) -> bool:
        """Whether a tuning was made."""
        return self.tuning is not None

    def margins(self) -> tuple[float, float]:
        """``V_min / calm high index`` and ``vibrating typical index / V_max``."""
        assert self.tuning is not None and self.chosen is not None
        cfg, c = self.tuning.config, self.chosen
        calm = cfg.v_min / c.calm_high if c.calm_high > 0 else math.inf
        return calm, c.vibrating_typical / cfg.v_max

    def report_items(self) -> dict[str, object]:
        """The ``[report]`` table of the tuning file: flat, TOML-friendly values."""
        items: dict[str, object] = {
            "method": "tune --from: Table 1 for the measured band, fitted to the segments",
            "calm_segments": " ".join(s.label for s in self.segments if s.kind == "calm"),
            "vibrating_segments": " ".join(s.label for s in self.segments if s.kind == "vibrating"),
            "resolution_hz": self.calm_spectrum.resolution_hz,
        }
        if self.bands is not None:
            b = self.bands
            items.update(
                peak_hz=b.peak_hz,
                human_band_top_hz=b.human_top_hz,
                noise_floor=b.noise_floor,
                rise_at_peak=b.rise_at_peak,
            )
        if self.chosen is not None and self.tuning is not None:
            calm_margin, vib_margin = self.margins()
            items.update(
                remedy=self.remedy,
                calm_index_p99_5=self.chosen.calm_percentile,
                calm_index_max=self.chosen.calm_max,
                calm_index_counted=self.chosen.calm_high,
                vibrating_index_median=self.chosen.vibrating_typical,
                separation=self.chosen.separation,
                calm_margin=calm_margin,
                vibrating_margin=vib_margin,
            )
        if self.verification is not None:
            v = self.verification
            known = [d for d in v.delays_s if d is not None]
            items.update(
                recovery_s=self.recovery_s,
                grace_s=v.grace_s,
                calm_peak_index=v.calm_peak_index,
                calm_alarm_s=v.calm_alarm_s,
                detected_segments=f"{sum(c.passed for c in v.segments if c.segment.kind == 'vibrating')} of {len(v.delays_s)}",
            )
            if known:
                items["detection_delay_s"] = max(known)
            if math.isfinite(v.worst_recovery_s):
                items["worst_recovery_s"] = v.worst_recovery_s
        # times to the nanosecond the log's clock keeps: 0, not 4.44e-16
        items = {
            k: significant(round(x, 9) if k.endswith("_s") else x) if isinstance(x, float) else x
            for k, x in items.items()
            if x is not None
        }
        if self.changes:
            items["changes"] = "; ".join(self.changes)
        return items

    def to_text(self) -> str:
        """A report for people."""
        return tuning_report(self)

    def plot(self) -> Figure:
        """Both spectra with the bands, and both index distributions with V_min/V_max."""
        from .plot import plot_log_tuning

        return plot_log_tuning(self)


@dataclass(frozen=True)
class LogSurvey:
    """What a log shows without segments: spectrum, peaks, a band and segments to try.

    Attributes
    ----------
    spectrum : Spectrum
    noise_floor, duration_s : float
    peaks : tuple of Peak
        The most prominent peaks, strongest first.
    lines : tuple of (float, float)
        Peaks set aside, at a steady level throughout: (Hz, loud over quiet power).
    episodes, band : tuple of float or None
        The band (Hz) whose power comes and goes most (None: none does), and
        ``(f_l, f_h)`` as ``tune`` measures it from ``calm`` and ``vibrating``.
    frame_s : float
    band_contrast : float or None
        The episodes' loud over quiet power over frames of ``frame_s``.
    calm, vibrating : tuple of Segment
        The longest stretches where the band is quiet / loud: segments to try.
    signal_name, signal_unit : str or None
    """

    spectrum: Spectrum
    noise_floor: float
    peaks: tuple[Peak, ...]
    duration_s: float
    lines: tuple[tuple[float, float], ...] = ()
    episodes: tuple[float, float] | None = None
    band: tuple[float, float] | None = None
    frame_s: float = math.nan
    band_contrast: float | None = None
    calm: tuple[Segment, ...] = ()
    vibrating: tuple[Segment, ...] = ()
    signal_name: str | None = None
    signal_unit: str | None = None

    def to_text(self, source: str = "LOG") -> str:
        """A report for people, ending with the command to run next."""
        return survey_report(self, source)

    def plot(self) -> Figure:
        """The log's spectrum with its peaks, noise floor and suggested band."""
        from .plot import plot_survey

        return plot_survey(self)
