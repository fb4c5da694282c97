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
from .spectra import HUMAN_MAX_HZ, RISE_RATIO, Spectrum, human_band_top
from .verify import verification_lines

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
    if s.band is None:
        lines.append(f"suggested band: none (no peak above {HUMAN_MAX_HZ:g} Hz)")
    else:
        lines.append(
            f"suggested band: --fl {s.band[0]:.3g} --fh {s.band[1]:.3g} "
            f"(half-power edges of the strongest peak above "
            f"{HUMAN_MAX_HZ:g} Hz; the human band is below it)"
        )
    lines.append(
        "to tune from the data, mark a segment of normal use and one with "
        "vibration (seconds, the log's times):"
    )
    calm = s.calm.label if s.calm else "T0:T1"
    vib = s.vibrating.label if s.vibrating else "T2:T3"
    hint = "" if s.calm and s.vibrating else "  (no clear segments found)"
    signal = f" --signal {shlex.quote(s.signal_name)}" if s.signal_name else ""
    lines.append(f"  vibtool tune --from {source}{signal} --calm {calm} --vibrating {vib}{hint}")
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
