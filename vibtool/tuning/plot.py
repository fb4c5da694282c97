"""Figures of ``vibtool tune --from``: the spectra with the bands, the index distributions.

Like :mod:`vibtool.outputs.plotting`, only matplotlib's object-oriented API is used (a
:class:`~matplotlib.figure.Figure` with an Agg canvas, no ``pyplot``), imported
inside the functions.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .result import LogSurvey, LogTuning
    from .spectra import Spectrum

__all__ = ["plot_log_tuning", "plot_survey"]

FIGSIZE = (10.0, 7.5)
DPI = 110
CALM_COLOR = "#2ca02c"
VIBRATING_COLOR = "#d62728"
BAND_COLOR = "#ff7f0e"
HUMAN_COLOR = "#1f77b4"
#: Histogram bins of the index distributions (log-spaced: they span decades).
BINS = 60


def _figure(rows: int) -> tuple[Figure, list[Axes]]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=FIGSIZE if rows > 1 else (10.0, 4.5), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, 1, squeeze=False)[:, 0]
    return fig, list(axes)


def _positive(psd: np.ndarray) -> np.ndarray:
    """The density with zeros lifted to the smallest positive value, for a log axis."""
    positive = psd[psd > 0]
    return np.maximum(psd, positive.min() if positive.size else 1e-300)


def _spectrum(ax: Axes, spec: Spectrum, label: str, color: str) -> None:
    ax.semilogy(spec.frequency[1:], _positive(spec.psd)[1:], color=color, lw=1.0, label=label)


def _spectra_panel(ax: Axes, result: LogTuning) -> None:
    _spectrum(ax, result.calm_spectrum, "calm segments", CALM_COLOR)
    _spectrum(ax, result.vibrating_spectrum, "vibrating segments", VIBRATING_COLOR)
    b = result.bands
    if b is not None:
        ax.axvspan(
            0.0,
            b.human_top_hz,
            color=HUMAN_COLOR,
            alpha=0.12,
            label=f"human band (< {b.human_top_hz:.3g} Hz)",
        )
        ax.axvspan(
            b.f_low_hz,
            b.f_high_hz,
            color=BAND_COLOR,
            alpha=0.35,
            label=f"f_l..f_h = {b.f_low_hz:.3g}..{b.f_high_hz:.3g} Hz",
        )
        ax.axhline(b.noise_floor, color="0.4", ls=":", lw=0.8, label="calm noise floor")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("PSD (units²/Hz)")
    ax.set_xlim(0.0, float(result.calm_spectrum.frequency[-1]))
    ax.legend(loc="upper right", fontsize="small")


def _bins(values: list[np.ndarray]) -> np.ndarray:
    joined = np.concatenate(values)
    positive = joined[joined > 0]
    if positive.size == 0:
        return np.linspace(0.0, 1.0, BINS)
    lo, hi = float(positive.min()), float(positive.max())
    return np.geomspace(lo, hi * 1.001 if hi > lo else lo * 10.0, BINS)


def _index_panel(ax: Axes, result: LogTuning) -> None:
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
    ax.set_xlabel("raw index (eq. 6) after the first wide window of each segment")
    ax.set_ylabel("share of samples")
    ax.legend(loc="upper left", fontsize="small")


def plot_log_tuning(result: LogTuning) -> Figure:
    """Draw both spectra with the chosen bands, and both index distributions with V_min/V_max.

    Parameters
    ----------
    result : LogTuning
        A tuning from a log; without a tuning the lower panel says so.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels, on an Agg canvas.
    """
    fig, (top, bottom) = _figure(2)
    _spectra_panel(top, result)
    _index_panel(bottom, result)
    for ax in (top, bottom):
        ax.grid(True, lw=0.4, alpha=0.5)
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
    """Draw a log's spectrum with its peaks, noise floor and suggested band.

    Parameters
    ----------
    survey : LogSurvey

    Returns
    -------
    matplotlib.figure.Figure
        One panel, on an Agg canvas.
    """
    fig, (ax,) = _figure(1)
    _spectrum(ax, survey.spectrum, "whole log", HUMAN_COLOR)
    ax.axhline(survey.noise_floor, color="0.4", ls=":", lw=0.8, label="noise floor")
    if survey.band is not None:
        ax.axvspan(
            *survey.band,
            color=BAND_COLOR,
            alpha=0.35,
            label=f"suggested band {survey.band[0]:.3g}..{survey.band[1]:.3g} Hz",
        )
    for p in survey.peaks:
        ax.plot(p.frequency_hz, p.density, "v", color=VIBRATING_COLOR, ms=6)
        ax.annotate(
            f"{p.frequency_hz:.3g} Hz",
            (p.frequency_hz, p.density),
            textcoords="offset points",
            xytext=(4, 6),
            fontsize="small",
        )
    ax.set_xlim(0.0, float(survey.spectrum.frequency[-1]))
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("PSD (units²/Hz)")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(loc="upper right", fontsize="small")
    fig.suptitle("tune --from without segments: the log's Welch spectrum", fontsize="medium")
    return fig
