"""Figures of the two baselines' timelines, in the layout of the observer's figure.

Panels share the time axis; the observer's alarm (``E < 0``; the index above the
threshold) is shaded on every panel, as ``eta < 1`` is on the observer's figure.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..outputs.plotting import (
    FigureOptions,
    Window,
    legend_outside,
    line,
    new_figure,
    save_figure,
    shade_spans,
    signal_label,
    time_label,
    true_spans,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .passivity import PassivityResult
    from .spectral import SpectralResult


FORCE_COLOR = "#1f77b4"
VELOCITY_COLOR = "#2ca02c"
ENERGY_COLOR = "#9467bd"
ALPHA_COLOR = "#8c564b"
SIGNAL_COLOR = "#1f77b4"
INDEX_COLOR = "#ff7f0e"
FREQUENCY_COLOR = "#17becf"
ALARM_COLOR = "#d62728"


def _shade(axes: Sequence[Axes], t: np.ndarray, mask: np.ndarray, label: str, step: float) -> None:
    """Shade the time where ``mask`` holds on every panel, each legend naming it."""
    spans = true_spans(t, mask)
    for ax in axes:
        shade_spans(ax, spans, label=label, color=ALARM_COLOR, alpha=0.15, min_width=step)


def _finish(
    fig: Figure,
    axes: Sequence[Axes],
    t: np.ndarray,
    options: FigureOptions,
    title: str,
    path: str | Path | None,
    overwrite: bool,
    file_format: str | None,
) -> Figure:
    """Time axis, legends, grid and title; save to ``path`` if given."""
    axes[-1].set_xlabel(time_label())
    if t.size > 1:
        axes[-1].set_xlim(*options.limits(float(t[-1] - t[0]), float(t[0])))
    for ax in axes:
        ax.grid(True, lw=0.4, alpha=0.5)
        legend_outside(ax)
    fig.suptitle(title, fontsize="medium")
    if path is not None:
        save_figure(fig, path, overwrite=overwrite, file_format=file_format)
    return fig


def _window(t: np.ndarray, options: FigureOptions, name: str) -> tuple[Window, np.ndarray]:
    w = options.window(t, name=name)
    return w, t[w.drawn]


def plot_passivity(
    result: PassivityResult,
    path: str | Path | None = None,
    *,
    title: str | None = None,
    overwrite: bool = False,
    file_format: str | None = None,
    force_name: str = "force",
    velocity_name: str = "velocity",
    options: FigureOptions | None = None,
) -> Figure:
    """Draw a passivity observer run: port force and velocity, energy ``E``, damping ``alpha``.

    The time with ``E < 0`` (the observer's alarm) is shaded on every panel.
    ``path`` (PNG, PDF or SVG by its suffix, or ``file_format``) is written
    atomically; ``options`` gives the stretch of time to show.
    """
    options = options or FigureOptions()
    w, t = _window(result.time, options, force_name)
    fig, grid = new_figure(4, 1, sharex=True, height_ratios=(1.0, 1.0, 1.1, 0.9))
    axes = list(grid[:, 0])
    line(axes[0], t, result.force[w.drawn], color=FORCE_COLOR, lw=1.0, label=force_name)
    axes[0].set_ylabel("force (N)")
    line(axes[1], t, result.velocity[w.drawn], color=VELOCITY_COLOR, lw=1.0, label=velocity_name)
    axes[1].set_ylabel("velocity (m/s)")
    line(axes[2], t, result.energy[w.drawn], color=ENERGY_COLOR, lw=1.6, label="E")
    axes[2].axhline(0.0, color="k", ls="--", lw=1.0, label="E = 0")
    axes[2].set_ylabel("energy E (J)")
    line(axes[3], t, result.alpha[w.drawn], color=ALPHA_COLOR, lw=1.2, label="α")
    axes[3].set_ylim(bottom=0.0)
    axes[3].set_ylabel("damping α (N s/m)")
    _shade(axes, t, result.active[w.drawn], "E < 0 (alarm: the PC would act)", result.sample_period)
    if title is None:
        title = (
            f"Passivity observer (Hannaford & Ryu 2002) on {force_name} and {velocity_name}: "
            f"T_s = {result.sample_period:.6g} s"
        )
    return _finish(fig, axes, result.time, options, title, path, overwrite, file_format)


def plot_spectral(
    result: SpectralResult,
    path: str | Path | None = None,
    *,
    title: str | None = None,
    overwrite: bool = False,
    file_format: str | None = None,
    signal_name: str = "value",
    signal_unit: str | None = None,
    options: FigureOptions | None = None,
) -> Figure:
    """Draw a spectral observer run: the signal, the index with its threshold, the frequency.

    The time above the threshold (the observer's alarm) is shaded on every panel;
    ``path`` and ``options`` as :func:`plot_passivity`.
    """
    cfg = result.config
    unit = signal_unit or "signal units"
    options = options or FigureOptions()
    w, t = _window(result.time, options, signal_name)
    fig, grid = new_figure(3, 1, sharex=True, height_ratios=(1.2, 1.0, 0.9))
    axes = list(grid[:, 0])
    ax = axes[0]
    line(ax, t, result.value[w.drawn], color=SIGNAL_COLOR, lw=1.0, label=signal_name)
    ax.set_ylabel(signal_label(signal_name, signal_unit))

    ax = axes[1]
    line(ax, t, result.index[w.drawn], color=INDEX_COLOR, lw=2.0, label="index")
    # the thin raw line over the thick smoothed one, so that both show where they agree
    line(ax, t, result.index_raw[w.drawn], color="0.35", lw=0.7, label="index_raw")
    ax.axhline(cfg.threshold, color="k", ls="--", lw=1.0, label=f"threshold = {cfg.threshold:g}")
    ax.set_ylim(bottom=0.0)
    ax.set_ylabel(f"amplitude ({unit})")

    ax = axes[2]
    frequency = result.frequency[w.drawn]
    line(ax, t, frequency, color=FREQUENCY_COLOR, lw=1.0, label="peak bin")
    ax.axhline(cfg.cutoff, color="k", ls=":", lw=1.0, label=f"f_c = {cfg.cutoff:g} Hz")
    watched = frequency[np.isfinite(frequency)]
    top = max(float(watched.max()) if watched.size else 0.0, cfg.cutoff)
    # the bins in use, not up to Nyquist: a 20 Hz peak must not sit on the axis at 500 Hz
    ax.set_ylim(0.0, 1.2 * top if top > 0 else 0.5 / result.sample_period)
    ax.set_ylabel("frequency (Hz)")
    _shade(axes, t, result.detected[w.drawn], "index > threshold (alarm)", result.sample_period)

    if title is None:
        n = int(cfg.window_samples)
        title = (
            f"Spectral observer on {signal_name}: N = {n} ({n * result.sample_period:.4g} s), "
            f"{cfg.window} window, f_c = {cfg.cutoff:g} Hz, β = {cfg.smoothing:g}"
        )
    return _finish(fig, axes, result.time, options, title, path, overwrite, file_format)
