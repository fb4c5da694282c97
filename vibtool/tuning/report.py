"""The words of ``tune --from``, and of the ``changes`` and ``problem`` its results store."""

from __future__ import annotations

import math
import shlex
from typing import TYPE_CHECKING

from ..observer.config import significant
from .search import (
    CALM_PERCENTILE,
    MARGIN,
    MIN_RAMP,
    REQUIRED_SEPARATION,
    RISE_WINDOWS,
    Candidate,
)
from .spectra import (
    HUMAN_MAX_HZ,
    LOUD_PERCENTILE,
    QUIET_PERCENTILE,
    RISE_RATIO,
    Spectrum,
    human_band_top,
)
from .verify import verification_lines

if TYPE_CHECKING:
    from collections.abc import Sequence

    from ..observer.config import ObserverConfig
    from ..series.segments import Segment
    from .result import LogSurvey, LogTuning
    from .verify import Verification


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


def tuning_report(r: LogTuning) -> str:
    """The report of a tuning from a log: segments, bands, Table 1, then the fit or why there is none."""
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


def survey_report(s: LogSurvey, source: str = "LOG") -> str:
    """The report of a log surveyed without segments, ending with the ``vibtool tune`` command to run next."""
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
        how = "the episodes'" if s.band == s.episodes else "as tune measures it from the segments"
        lines.append(f"suggested band: --fl {s.band[0]:.3g} --fh {s.band[1]:.3g} ({how})")
    if s.calm and s.vibrating:
        lines.append(
            "segments where that power is low (calm) and high (vibrating), the log's times:"
        )
        segments = " ".join(
            [f"--calm {x.label}" for x in s.calm] + [f"--vibrating {x.label}" for x in s.vibrating]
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


def no_band_problem(calm: Spectrum) -> str:
    """Why there is no tuning when the vibrating spectrum rises nowhere above the calm one."""
    return (
        f"the vibrating segments' spectrum nowhere rises {10 * math.log10(RISE_RATIO):.0f} "
        f"dB above the calm one above the human band (up to "
        f"{human_band_top(calm):.3g} Hz): there is no vibration band to tune for"
    )


def inseparable_problem(best: Candidate) -> str:
    """Why there is no tuning when no narrow window or deadband separates the segments."""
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
