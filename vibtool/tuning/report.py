"""The words of ``tune --from``: reports of its results, and why a tuning changed or failed.

The texts a result stores (``changes``, ``problem``) are made here too, so
that what the report says and what the tuning file says are written once.
"""

from __future__ import annotations

import math
import shlex
from typing import TYPE_CHECKING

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

if TYPE_CHECKING:
    from ..observer.config import ObserverConfig
    from .result import LogSurvey, LogTuning
    from .verify import Verification


_REMEDY = {
    "table1": "Table 1's narrow window",
    "narrow": "a longer narrow window",
    "deadband": "an amplitude deadband",
    "both": "a longer narrow window and a deadband",
}


def tuning_report(r: LogTuning) -> str:
    """The report of a tuning from a log: segments, bands, Table 1, then the fit or why there is none."""
    lines = [
        f"calm: {' '.join(s.label for s in r.segments if s.kind == 'calm')}   "
        f"vibrating: {' '.join(s.label for s in r.segments if s.kind == 'vibrating')}   "
        f"(s, the log's times)",
        f"spectral resolution {r.calm_spectrum.resolution_hz:.3g} Hz",
    ]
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
            f"V_min {t.v_min:g}, V_max {t.v_max:g}; separation "
            f"{r.table1_separation:.3g}x (needed {REQUIRED_SEPARATION:.3g}x)"
        )
    if r.tuning is None:
        if r.verification is not None:
            lines += verification_lines(r.verification, r.recovery_s)
        lines.append(f"no tuning: {r.problem}")
        return "\n".join(lines) + "\n"
    c, cfg = r.chosen, r.tuning.config
    assert c is not None and r.verification is not None
    calm_m, vib_m = r.margins()
    lines += [
        f"chosen: {_REMEDY[r.remedy]} (T_n {cfg.narrow_window:.4g} s, min_amplitude "
        f"{cfg.min_amplitude:g}); separation {c.separation:.3g}x",
        f"calm index: {CALM_PERCENTILE:g}th percentile {c.calm_high:.3g}, max {c.calm_max:.3g};"
        f" V_min {cfg.v_min:g} is {calm_m:.2f}x above",
        f"vibrating index: median {c.vibrating_typical:.3g}; V_max {cfg.v_max:g} is "
        f"{vib_m:.2f}x below",
    ]
    lines += verification_lines(r.verification, r.recovery_s)
    lines += (
        ["changed from Table 1:"] + [f"  {x}" for x in r.changes]
        if r.changes
        else ["nothing changed from Table 1"]
    )
    return "\n".join(lines) + "\n"


def verification_lines(v: Verification, recovery_s: float | None = None) -> list[str]:
    """One line per segment of a tuning's pass over a log, and its worst recovery.

    ``tune --from`` and ``analyze --calm/--vibrating`` print these, so a tuning
    checked on another recording is judged in the same words and figures.
    """
    recovery = "" if recovery_s is None else f"recovery {recovery_s:.3g} s, "
    lines = [
        f"one pass over the whole log ({recovery}grace {v.grace_s:.3g} s = T_w + recovery "
        f"for a calm segment that starts right after a burst):"
    ]
    for c in v.segments:
        if c.segment.kind == "calm":
            lines.append(
                f"  calm {c.segment.label}: eta < 1 for {c.below_s:.3g} s, "
                f"{c.alarm_s:.3g} s of it a false alarm; peak index {c.peak_index:.3g}"
            )
        else:
            delay = "never" if c.delay_s is None else f"{c.delay_s:.3g} s"
            lines.append(
                f"  vibrating {c.segment.label}: eta < 1 for {c.share_below:.0%} of it, "
                f"from {delay} after its start; peak index {c.peak_index:.3g}"
            )
    if math.isfinite(v.worst_recovery_s):
        lines.append(
            f"  eta back to 1 at most {v.worst_recovery_s:.3g} s after the raw index fell to V_min"
        )
    return lines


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
            f"{RISE_RATIO:g}x): "
            + ", ".join(f"{x.frequency_hz:.3g} Hz ({x.contrast:.2g}x)" for x in s.lines)
        )
    if s.episodes is None:
        lines.append(
            f"episodes: none (no band above {HUMAN_MAX_HZ + 1 / s.frame_s:.3g} Hz whose "
            f"{LOUD_PERCENTILE:g}th "
            f"percentile of power {frame} reaches {RISE_RATIO:g}x its {QUIET_PERCENTILE:g}th)"
        )
    else:
        lines.append(
            f"episodes: power at {s.episodes[0]:.3g} to {s.episodes[1]:.3g} Hz comes and goes "
            f"({LOUD_PERCENTILE:g}th percentile {frame} {s.band_contrast:.2g}x its "
            f"{QUIET_PERCENTILE:g}th)"
        )
    if s.band is not None:
        how = (
            "where the vibrating segments' spectrum rises "
            f"{10 * math.log10(RISE_RATIO):.0f} dB above the calm ones', as tune measures it"
            if s.band != s.episodes
            else "the episodes' band"
        )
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
        f"vibrating segments' median index is {best.separation:.2f} times the calm "
        f"segments' {CALM_PERCENTILE:g}th percentile, and a tuning needs "
        f"{REQUIRED_SEPARATION:.2f} (V_min {MARGIN:g}x above calm, V_max {MARGIN:g}x below "
        f"vibrating, V_max >= {MIN_RAMP:g} V_min); check the segments or observe another "
        f"signal"
    )


def refused_problem(v: Verification) -> str:
    """Why a fitted tuning is not written: what its one pass did wrong on the segments."""
    return (
        f"with the fitted parameters, {v.problem()}: the tuning would act on normal use "
        f"or miss the vibration; check the segments or observe another signal"
    )


def changes(
    table: ObserverConfig,
    config: ObserverConfig,
    c: Candidate,
    r: LogTuning,
    recovery: float,
) -> tuple[str, ...]:
    """What the data changed in Table 1's parameters, and why: one sentence per change."""
    out: list[str] = []
    if r.remedy in ("narrow", "both"):
        out.append(
            f"narrow_window {table.narrow_window:.4g} -> {config.narrow_window:.4g} s: "
            f"with Table 1's, calm noise extrema put the calm index within "
            f"{r.table1_separation:.2f}x of the vibrating one; the longer window "
            f"separates them {c.separation:.2f}x"
        )
    if r.remedy in ("deadband", "both"):
        out.append(
            f"min_amplitude 0 -> {config.min_amplitude:g}: calm extrema closer than it "
            f"are noise; a deadband separates better ({r.best_deadband:.2f}x at best) "
            f"than a longer narrow window ({r.best_longer:.2f}x at best)"
        )
    elif r.remedy == "narrow" and r.best_deadband > 0:
        out.append(
            f"no min_amplitude: a longer narrow window separates better "
            f"({r.best_longer:.2f}x at best) than a deadband ({r.best_deadband:.2f}x)"
        )
    if config.v_min != table.v_min:
        out.append(
            f"v_min {table.v_min:g} -> {config.v_min:g}: {MARGIN:g}x the calm index's "
            f"{CALM_PERCENTILE:g}th percentile ({c.calm_high:.3g})"
        )
    if config.v_max != table.v_max:
        out.append(
            f"v_max {table.v_max:g} -> {config.v_max:g}: the vibrating index's median "
            f"({c.vibrating_typical:.3g}) over {MARGIN:g}, or {MIN_RAMP:g} v_min"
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
