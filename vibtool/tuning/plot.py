"""Figures of ``vibtool tune --from``: the spectra with the bands, the index distributions.

Spectra are drawn on a log frequency axis around the bands found, not zero to Nyquist,
so a band of a few hertz in a 1 kHz log is not a sliver at the left edge.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..outputs.plotting import (
    FIGSIZE,
    index_unit,
    legend_outside,
    new_figure,
    result_unit,
    squared,
)
from .spectra import HUMAN_MAX_HZ

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .result import LogSurvey, LogTuning
    from .spectra import Spectrum

CALM_COLOR = "#2ca02c"
VIBRATING_COLOR = "#d62728"
BAND_COLOR = "#ff7f0e"
HUMAN_COLOR = "#1f77b4"
#: Histogram bins of the index distributions (log-spaced: they span decades).
BINS = 60
#: How far the frequency axis reaches beyond the lowest and the highest frequency that matters.
REACH = 4.0


def frequency_range(spectrum: Spectrum, marks: Iterable[float]) -> tuple[float, float]:
    """From :data:`REACH` times below the lowest mark to as far above the highest, within the spectrum."""
    f = spectrum.frequency
    first, nyquist = float(f[1]) if f.size > 1 else 1.0, float(f[-1])
    known = [m for m in marks if m > 0 and np.isfinite(m)]
    if not known:
        return first, max(nyquist, first * 10.0)
    lo = max(first, min(known) / REACH)
    hi = min(nyquist, max(known) * REACH)
    return (lo, hi) if hi > lo else (first, max(nyquist, first * 10.0))


def _spectrum(ax: Axes, spec: Spectrum, label: str, color: str) -> None:
    # zeros lifted to the smallest positive density, for the log axis
    positive = spec.psd[spec.psd > 0]
    psd = np.maximum(spec.psd, positive.min() if positive.size else 1e-300)
    ax.loglog(spec.frequency[1:], psd[1:], color=color, lw=1.0, label=label)


def _frequency_ticks(ax: Axes, span: tuple[float, float]) -> None:
    """Plain numbers on the log-frequency axis (``20``, not ``2 × 10¹``), and a light minor grid."""
    from matplotlib.ticker import FuncFormatter

    decades = np.log10(span[1] / span[0])

    def minor(value: float, _: object) -> str:
        lead = round(value / 10 ** np.floor(np.log10(value)), 6)
        return f"{value:g}" if decades < 2.5 and lead in (2.0, 5.0) else ""

    ax.xaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    ax.xaxis.set_minor_formatter(FuncFormatter(minor))
    ax.grid(True, which="major", lw=0.4, alpha=0.5)
    ax.grid(True, which="minor", axis="x", lw=0.3, alpha=0.25)


def _frame(
    ax: Axes, spectra: Sequence[Spectrum], marks: Iterable[float], floor: float, unit: str | None
) -> None:
    """The frequency axis around ``marks``, the density axis fitting what it shows, labels."""
    span = frequency_range(spectra[0], marks)
    seen = [floor] if floor > 0 else []
    for spec in spectra:
        inside = (spec.frequency >= span[0]) & (spec.frequency <= span[1]) & (spec.psd > 0)
        seen += [
            float(spec.psd[inside].min(initial=np.inf)),
            float(spec.psd[inside].max(initial=0)),
        ]
    seen = [v for v in seen if 0 < v < np.inf]
    ax.set_xlim(*span)
    _frequency_ticks(ax, span)
    if seen:
        ax.set_ylim(min(seen) / 3.0, max(seen) * 3.0)
    ax.set_xlabel("frequency (Hz, log scale)")
    ax.set_ylabel(f"PSD ({squared(unit)}/Hz)")


def _spectra_panel(ax: Axes, result: LogTuning, unit: str | None) -> None:
    _spectrum(ax, result.calm_spectrum, "calm segments", CALM_COLOR)
    _spectrum(ax, result.vibrating_spectrum, "vibrating segments", VIBRATING_COLOR)
    b = result.bands
    marks: list[float] = []
    floor = 0.0
    if b is not None:
        first = float(result.calm_spectrum.frequency[1])  # 0 Hz has no place on a log axis
        human = f"human band (< {b.human_top_hz:.3g} Hz)"
        band = f"f_l..f_h = {b.f_low_hz:.3g}..{b.f_high_hz:.3g} Hz"
        ax.axvspan(first, b.human_top_hz, color=HUMAN_COLOR, alpha=0.12, label=human)
        ax.axvspan(b.f_low_hz, b.f_high_hz, color=BAND_COLOR, alpha=0.35, label=band)
        ax.axhline(b.noise_floor, color="0.4", ls=":", lw=0.8, label="calm noise floor")
        marks, floor = [b.human_top_hz, b.f_low_hz, b.f_high_hz], b.noise_floor
    _frame(ax, (result.calm_spectrum, result.vibrating_spectrum), marks, floor, unit)
    legend_outside(ax)


def _bins(values: list[np.ndarray]) -> np.ndarray:
    joined = np.concatenate(values)
    positive = joined[joined > 0]
    if positive.size == 0:
        return np.linspace(0.0, 1.0, BINS)
    lo, hi = float(positive.min()), float(positive.max())
    return np.geomspace(lo, hi * 1.001 if hi > lo else lo * 10.0, BINS)


def _index_panel(ax: Axes, result: LogTuning, unit: str | None) -> None:
    v, cfg = result.verification, result.tuning
    if v is None or cfg is None:
        ax.text(0.5, 0.5, "no tuning", ha="center", va="center", transform=ax.transAxes)
        return
    bins = _bins([v.calm_index, v.vibrating_index])
    for values, label, color in (
        (v.calm_index, "calm", CALM_COLOR),
        (v.vibrating_index, "vibrating", VIBRATING_COLOR),
    ):
        share = np.full(values.size, 1.0 / max(values.size, 1))
        ax.hist(
            np.maximum(values, bins[0]),
            bins=bins.tolist(),
            weights=share,
            color=color,
            alpha=0.55,
            label=f"{label} segments",
        )
    c = cfg.config
    ax.axvline(c.v_min, color="k", ls="--", lw=1.0, label=f"V_min = {c.v_min:.3g}")
    ax.axvline(c.v_max, color="k", ls="-", lw=1.0, label=f"V_max = {c.v_max:.3g}")
    ax.set_xscale("log")
    ax.set_xlabel(
        f"raw index (eq. 6) after the first wide window of each segment ({index_unit(unit)}, "
        "log scale)"
    )
    ax.set_ylabel("share of samples (dimensionless)")
    legend_outside(ax)


def plot_log_tuning(result: LogTuning) -> Figure:
    """Draw both spectra with the chosen bands, and both index distributions with V_min/V_max."""
    unit = result_unit(result)
    fig, grid = new_figure(2, 1)
    top, bottom = grid[:, 0]
    _spectra_panel(top, result, unit)
    _index_panel(bottom, result, unit)
    bottom.grid(True, which="major", lw=0.4, alpha=0.5)
    title = "tune --from: Welch spectra and the index on the segments"
    if result.tuning is not None:
        c = result.tuning.config
        title += (
            f"  (T_w {c.wide_window:.3g} s, T_n {c.narrow_window:.3g} s"
            + (f", min_amplitude {c.min_amplitude:.3g}" if c.min_amplitude else "")
            + ")"
        )
    fig.suptitle(title, fontsize="medium")
    return fig


def plot_survey(survey: LogSurvey) -> Figure:
    """Draw a log's spectrum with its peaks, noise floor and suggested band."""
    unit = result_unit(survey)
    fig, grid = new_figure(1, 1, figsize=(FIGSIZE[0], 4.5))
    ax = grid[0, 0]
    _spectrum(ax, survey.spectrum, "whole log", HUMAN_COLOR)
    ax.axhline(survey.noise_floor, color="0.4", ls=":", lw=0.8, label="noise floor")
    # the human band matters too: the survey is where a user first looks at the log
    marks = [HUMAN_MAX_HZ] + [p.frequency_hz for p in survey.peaks]
    if survey.band is not None:
        label = f"suggested band {survey.band[0]:.3g}..{survey.band[1]:.3g} Hz"
        ax.axvspan(*survey.band, color=BAND_COLOR, alpha=0.35, label=label)
        marks += list(survey.band)
    steady = {f for f, _ in survey.lines}
    for label, color, peaks in (
        ("peaks", VIBRATING_COLOR, [p for p in survey.peaks if p.frequency_hz not in steady]),
        ("steady lines, set aside", "0.5", [p for p in survey.peaks if p.frequency_hz in steady]),
    ):
        f, d = [p.frequency_hz for p in peaks], [p.density for p in peaks]
        ax.plot(f, d, label=label if peaks else None, ls="none", marker="v", color=color, ms=6)
        for xy in zip(f, d, strict=True):
            ax.annotate(
                f"{xy[0]:.3g} Hz", xy, fontsize="small", textcoords="offset points", xytext=(4, 6)
            )
    _frame(ax, (survey.spectrum,), marks, survey.noise_floor, unit)
    legend_outside(ax)
    fig.suptitle("tune --from without segments: the log's Welch spectrum", fontsize="medium")
    return fig
