"""What ``tune --from`` finds (a tuning, or a survey of a log), its words, and its files,
written all or nothing."""

from __future__ import annotations

import math
import shlex
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InputError, arg
from ..observer.config import ObserverConfig, significant
from ..outputs.plan import FIGURE, TUNING, Plan, output_for, plan_files
from ..series.segments import Segment
from .search import CALM_PERCENTILE, MARGIN, MIN_RAMP, REQUIRED_SEPARATION, RISE_WINDOWS, Candidate
from .spectra import (
    HUMAN_MAX_HZ,
    LOUD_PERCENTILE,
    QUIET_PERCENTILE,
    RISE_RATIO,
    Bands,
    Peak,
    Spectrum,
    human_band_top,
)
from .table1 import Tuning
from .verify import Verification, verification_lines

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .search import Found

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
        """The ``[report]`` table of a made tuning's file: flat, TOML-friendly values."""
        b, c, v = self.bands, self.chosen, self.verification
        assert b is not None and c is not None and v is not None
        calm_margin, vib_margin = self.margins()
        known = [d for d in v.delays_s if d is not None]
        found, of = v.detected
        items: dict[str, object] = {
            "method": "tune --from: Table 1 for the measured band, fitted to the segments",
            "calm_segments": " ".join(s.label for s in self.segments if s.kind == "calm"),
            "vibrating_segments": " ".join(s.label for s in self.segments if s.kind == "vibrating"),
            "resolution_hz": self.calm_spectrum.resolution_hz,
            "peak_hz": b.peak_hz,
            "human_band_top_hz": b.human_top_hz,
            "noise_floor": b.noise_floor,
            "rise_at_peak": b.rise_at_peak,
            "remedy": self.remedy,
            "calm_index_p99_5": c.calm_percentile,
            "calm_index_max": c.calm_max,
            "calm_index_counted": c.calm_high,
            "vibrating_index_median": c.vibrating_typical,
            "separation": c.separation,
            "calm_margin": calm_margin,
            "vibrating_margin": vib_margin,
            "recovery_s": self.recovery_s,
            "grace_s": v.grace_s,
            "calm_peak_index": v.calm_peak_index,
            "calm_alarm_s": v.calm_alarm_s,
            "detected_segments": f"{found} of {of}",
            "detection_delay_s": max(known) if known else None,
            "worst_recovery_s": v.worst_recovery_s if math.isfinite(v.worst_recovery_s) else None,
        }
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
        """A report for people: segments, bands, Table 1, then the fit or why there is none."""
        r = self
        lines = [f"{_segments(r.segments)}   (s, the log's times)"]
        if r.logs:
            lines = ["segments (s, each log's times):"]
            for log in dict.fromkeys(r.logs):
                mine = [s for s, name in zip(r.segments, r.logs, strict=True) if name == log]
                lines.append(f"  {log}: {_segments(mine)}")
        lines.append(f"spectral resolution {r.calm_spectrum.resolution_hz:.3g} Hz")
        b = r.bands
        if b is not None:
            lines += [
                f"human band: up to {b.human_top_hz:.3g} Hz; calm noise floor "
                f"{b.noise_floor:.3g} (units^2/Hz)",
                f"vibration band: {b.f_low_hz:.3g} to {b.f_high_hz:.3g} Hz, peak "
                f"{b.peak_hz:.3g} Hz, {10 * math.log10(b.rise_at_peak):.0f} dB above calm",
            ]
        if r.table1 is not None:
            t = r.table1.config
            lines.append(
                f"Table 1: T_w {t.wide_window:.4g} s, T_n {t.narrow_window:.4g} s, "
                f"V_min {t.v_min:g}, V_max {t.v_max:g}"
            )
        if r.separations:
            lines.append(
                f"separation, the vibrating raw index's median over the calm one's "
                f"{CALM_PERCENTILE:g}th percentile (needed {times(REQUIRED_SEPARATION)}): "
                + "; ".join(
                    f"{_REMEDY[k]} {times(x)}{'' if k == 'table1' else ' at best'}"
                    f"{' (chosen)' if k == r.remedy else ''}"
                    for k, x in r.separations
                )
            )
        if r.tuning is None:
            if r.verification is not None:
                lines += verification_lines(r.verification, r.recovery_s)
            lines.append(f"no tuning: {r.problem}")
            return "\n".join(lines) + "\n"
        c = r.chosen
        assert c is not None and r.verification is not None
        calm_m, vib_m = r.margins()
        counted = (
            f" (counted as {c.calm_high:.3g}: one extremum pair just past the deadband, across a "
            f"wide window)"
            if c.calm_floor > c.calm_percentile
            else ""
        )
        lines += [
            f"calm raw index: {CALM_PERCENTILE:g}th percentile {c.calm_percentile:.3g}, max "
            f"{c.calm_max:.3g}{counted}; V_min {times(calm_m)} above it",
            f"vibrating raw index: median {c.vibrating_typical:.3g}; V_max {times(vib_m)} below it",
        ]
        lines += verification_lines(r.verification, r.recovery_s)
        lines += (
            ["changed from Table 1:"] + [f"  {x}" for x in r.changes]
            if r.changes
            else ["nothing changed from Table 1"]
        )
        return "\n".join(lines) + "\n"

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
        """A report for people, ending with the ``vibtool tune`` command to run next."""
        s = self
        lines = [
            f"log: {s.duration_s:g} s; spectral resolution "
            f"{s.spectrum.resolution_hz:.3g} Hz; noise floor {s.noise_floor:.3g} "
            f"(units^2/Hz, RMS {math.sqrt(s.noise_floor * s.spectrum.frequency[-1]):.3g})"
        ]
        lines.append("spectrum peaks:" if s.peaks else "spectrum peaks: none")
        lines += [
            f"  {p.frequency_hz:7.3g} Hz  {p.above_floor_db:5.1f} dB above the floor, "
            f"prominence {p.prominence_db:.1f} dB"
            for p in s.peaks
        ]
        frame = f"over {s.frame_s:.3g} s frames"
        if s.lines:
            lines.append(
                f"set aside, steady throughout (loud over quiet power {frame} under "
                f"{RISE_RATIO:g}x): " + ", ".join(f"{f:.3g} Hz ({c:.2g}x)" for f, c in s.lines)
            )
        if s.episodes is None:
            lines.append(
                f"episodes: none (no band above {HUMAN_MAX_HZ + 1 / s.frame_s:.3g} Hz whose "
                f"{LOUD_PERCENTILE:g}th percentile of power {frame} reaches {RISE_RATIO:g}x its "
                f"{QUIET_PERCENTILE:g}th)"
            )
        else:
            lines.append(
                f"episodes: power at {s.episodes[0]:.3g} to {s.episodes[1]:.3g} Hz comes and goes "
                f"({LOUD_PERCENTILE:g}th percentile {frame} {s.band_contrast:.2g}x its "
                f"{QUIET_PERCENTILE:g}th)"
            )
        if s.band is None:
            lines.append("suggested band: none")
        else:
            how = (
                "the episodes'" if s.band == s.episodes else "as tune measures it from the segments"
            )
            lines.append(f"suggested band: --fl {s.band[0]:.3g} --fh {s.band[1]:.3g} ({how})")
        if s.calm and s.vibrating:
            lines.append(
                "segments where that power is low (calm) and high (vibrating), the log's times:"
            )
            segments = " ".join(
                [f"--calm {x.label}" for x in s.calm]
                + [f"--vibrating {x.label}" for x in s.vibrating]
            )
            hint = ""
        else:
            lines.append(
                "to tune from the data, mark a segment of normal use and one with "
                "vibration (seconds, the log's times):"
            )
            segments, hint = "--calm T0:T1 --vibrating T2:T3", "  (no clear segments found)"
        signal = f" --signal {shlex.quote(s.signal_name)}" if s.signal_name else ""
        lines.append(f"  vibtool tune --from {source}{signal} {segments}{hint}")
        return "\n".join(lines) + "\n"

    def plot(self) -> Figure:
        """The log's spectrum with its peaks, noise floor and suggested band."""
        from .plot import plot_survey

        return plot_survey(self)


def times(ratio: float) -> str:
    """A ratio as every line of the reports states it: ``2.34x``."""
    return f"{ratio:.3g}x"


_REMEDY = {
    "table1": "Table 1's narrow window",
    "narrow": "a longer narrow window",
    "deadband": "an amplitude deadband",
    "both": "a longer narrow window and a deadband",
}


def _segments(segments: Sequence[Segment]) -> str:
    """``calm: 0:2   vibrating: 3:8``."""
    said = {k: " ".join(s.label for s in segments if s.kind == k) for k in ("calm", "vibrating")}
    return "   ".join(f"{kind}: {labels}" for kind, labels in said.items() if labels)


def no_band_problem(calm: Spectrum) -> str:
    """Why there is no tuning when the vibrating spectrum rises nowhere above the calm one."""
    return (
        f"the vibrating segments' spectrum nowhere rises {10 * math.log10(RISE_RATIO):.0f} "
        f"dB above the calm one above the human band (up to "
        f"{human_band_top(calm):.3g} Hz): there is no vibration band to tune for"
    )


def inseparable_problem(found: Found) -> str:
    """Why there is no tuning when no narrow window or deadband separates the segments."""
    best = max((c for _, c in found), key=lambda c: c.separation)
    return (
        f"the calm and vibrating segments cannot be separated: at best (narrow window "
        f"{2 * best.half_narrow + 1} samples, min_amplitude {best.min_amplitude:g}) the "
        f"vibrating segments' median index is {times(best.separation)} the calm "
        f"segments' {CALM_PERCENTILE:g}th percentile, and a tuning needs "
        f"{times(REQUIRED_SEPARATION)} (V_min {MARGIN:g}x above calm, V_max {MARGIN:g}x below "
        f"vibrating, V_max >= {MIN_RAMP:g} V_min); check the segments or observe another "
        f"signal"
    )


def refused_problem(v: Verification) -> str:
    """Why a fitted tuning is not written: what its one pass did wrong on the segments."""
    return (
        f"with the fitted parameters, {v.problem()}: the tuning would act on normal use "
        f"or miss the vibration; check the segments or observe another signal"
    )


def changes(table: ObserverConfig, config: ObserverConfig, recovery: float) -> tuple[str, ...]:
    """What the data changed in Table 1's parameters, and why: one sentence per change."""
    out: list[str] = []
    if config.narrow_window != significant(table.narrow_window):
        out.append(
            f"narrow_window {table.narrow_window:.4g} -> {config.narrow_window:.4g} s: a longer "
            f"window passes over the extrema of calm noise"
        )
    if config.min_amplitude != table.min_amplitude:
        out.append(
            f"min_amplitude {table.min_amplitude:g} -> {config.min_amplitude:g}: calm extrema "
            f"closer than it are noise"
        )
    if (config.v_min, config.v_max) != (table.v_min, table.v_max):
        out.append(
            f"v_min {table.v_min:g} -> {config.v_min:g}, v_max {table.v_max:g} -> "
            f"{config.v_max:g}: Table 1's are not {MARGIN:g}x clear of the calm and vibrating "
            f"raw index; centred between them, as many times above the one as below the "
            f"other, v_max = {MIN_RAMP:g} v_min"
        )
    if config.rise_limit != table.rise_limit:
        out.append(
            f"rise_limit {table.rise_limit:.4g} -> {config.rise_limit:.4g}: scaled with "
            f"v_max and fast enough to reach it within {RISE_WINDOWS:g} wide windows"
        )
    assert config.saturation is not None and config.fall_limit is not None
    out.append(
        f"saturation off -> {config.saturation:g} (v_max + (v_max - v_min)) and fall_limit "
        f"{table.fall_limit:.4g} -> {config.fall_limit:.4g}: the index comes back from "
        f"saturation to v_min within the recovery, {recovery:g} s"
    )
    return tuple(out)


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
