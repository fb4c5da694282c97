"""What ``tune --from`` finds (a tuning, or a survey of a log) and its files, written all or nothing."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InputError, arg
from ..observer.config import significant
from ..outputs.plan import FIGURE, TUNING, Plan, output_for, plan_files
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
    """A tuning from a log, with what it rests on; ``tuning`` is None (``problem`` says why)
    if it failed.

    ``logs`` names each segment's log in a labels table (empty: one log); ``bands`` is None
    when the vibrating spectrum rises nowhere above the calm one; ``chosen`` is the narrow
    window and deadband used, by ``remedy`` (``table1``, ``narrow``, ``deadband``, ``both``
    or ``none``); ``separations`` the best of each remedy tried; ``verification`` the
    fitted tuning's one pass over each log; ``changes`` what differs from Table 1, and why.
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
            found, of = v.detected
            items.update(
                recovery_s=self.recovery_s,
                grace_s=v.grace_s,
                calm_peak_index=v.calm_peak_index,
                calm_alarm_s=v.calm_alarm_s,
                detected_segments=f"{found} of {of}",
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

    ``peaks`` strongest first; ``lines`` the peaks set aside, steady throughout (Hz, loud
    over quiet power); ``episodes`` the band (Hz) whose power comes and goes most (None:
    none does), by ``band_contrast`` over frames of ``frame_s``; ``band`` ``(f_l, f_h)`` as
    ``tune`` measures it from ``calm`` and ``vibrating``, the longest stretches where the
    band is quiet / loud.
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


def plan_tune_outputs(
    source: str,
    *,
    output: str | None,
    plot: str | None,
    fmt: str | None,
    overwrite: bool,
    segments: bool,
) -> Plan:
    """Check every output of ``tune --from`` before any work.

    InputError on an existing file (without ``overwrite``), a missing folder, a
    figure suffix that is no format, an output that is the input or the other
    output, ``output`` without segments, or ``fmt`` contradicting the suffix.
    """
    if output is not None and not segments:
        raise InputError(
            f"{arg('output')} needs {arg('calm')} and {arg('vibrating')} segments: without "
            f"them there is no tuning to write"
        )
    # the figure's suffix is checked first, then the tuning's format, then the files
    figure = output_for("plot", plot, FIGURE, dash=False) if plot is not None else None
    tuning = output_for("output", output, TUNING, format=fmt, dash=False, format_argument="fmt")
    return plan_files(
        [tuning, figure],
        inputs=(source,),
        overwrite=overwrite,
        clash=lambda first, _: f"{arg('output')} and {arg('plot')} are both {str(first.path)!r}",
    )


def tuning_text(result: LogTuning, plan: Plan) -> str:
    """The tuning file's text in the plan's format, as ``tune --fl --fh`` writes it, plus the report."""
    assert result.tuning is not None
    return result.tuning.to_toml() if plan["output"].format == "toml" else result.tuning.to_json()


def write_tune_outputs(result: LogTuning | LogSurvey, plan: Plan) -> list[Path]:
    """Write the tuning and the figure, all or nothing; the files written.

    A failed tuning writes no tuning but still its figure: the spectra and whatever
    index distributions it got to are what show why. A survey writes only its figure.
    """
    writers = {"plot": lambda path: result.plot().savefig(path, format=plan["plot"].format)}
    if isinstance(result, LogTuning) and result.ok:
        writers["output"] = lambda path: path.write_text(tuning_text(result, plan), "utf-8")
    else:
        plan = Plan(tuple(o for o in plan.outputs if o.role != "output"), plan.overwrite)
    return plan.write(writers)
