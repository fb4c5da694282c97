"""Figures of the two baselines' timelines, laid out as the observer's, their alarm shaded."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..outputs.plotting import (
    FigureOptions,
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

ALARM_COLOR = "#d62728"

#: A panel: its y label, then its lines as (column, label, colour, width).
Panel = tuple[str, list[tuple[str, str, str, float]]]


def _draw(
    result: PassivityResult | SpectralResult,
    panels: list[Panel],
    heights: tuple[float, ...],
    options: FigureOptions,
    name: str,
) -> tuple[Figure, list[Axes], slice]:
    """The panels of ``result``'s columns over the stretch ``options`` asks for, and that stretch."""
    drawn = options.window(result.time, name=name).drawn
    t = result.time[drawn]
    fig, grid = new_figure(len(panels), 1, sharex=True, height_ratios=heights)
    axes = list(grid[:, 0])
    for ax, (ylabel, lines) in zip(axes, panels, strict=True):
        for column, label, color, lw in lines:
            line(ax, t, getattr(result, column)[drawn], color=color, lw=lw, label=label)
        ax.set_ylabel(ylabel)
    return fig, axes, drawn


def _finish(
    result: PassivityResult | SpectralResult,
    fig: Figure,
    axes: list[Axes],
    drawn: slice,
    alarm: tuple[np.ndarray, str],
    options: FigureOptions,
    title: str,
    path: str | Path | None,
    **save: Any,
) -> Figure:
    """The alarm shaded on every panel, the time axis, legends, grid and title; saved if asked."""
    t = result.time
    spans = true_spans(t[drawn], alarm[0][drawn])
    for ax in axes:
        shade_spans(
            ax, spans, label=alarm[1], color=ALARM_COLOR, alpha=0.15, min_width=result.sample_period
        )
    axes[-1].set_xlabel(time_label())
    if t.size > 1:
        axes[-1].set_xlim(*options.limits(float(t[-1] - t[0]), float(t[0])))
    for ax in axes:
        ax.grid(True, lw=0.4, alpha=0.5)
        legend_outside(ax)
    fig.suptitle(title, fontsize="medium")
    if path is not None:
        save_figure(fig, path, **save)
    return fig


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
    panels: list[Panel] = [
        ("force (N)", [("force", force_name, "#1f77b4", 1.0)]),
        ("velocity (m/s)", [("velocity", velocity_name, "#2ca02c", 1.0)]),
        ("energy E (J)", [("energy", "E", "#9467bd", 1.6)]),
        ("damping α (N s/m)", [("alpha", "α", "#8c564b", 1.2)]),
    ]
    options = options or FigureOptions()
    fig, axes, drawn = _draw(result, panels, (1.0, 1.0, 1.1, 0.9), options, force_name)
    axes[2].axhline(0.0, color="k", ls="--", lw=1.0, label="E = 0")
    axes[3].set_ylim(bottom=0.0)
    if title is None:
        title = (
            f"Passivity observer (Hannaford & Ryu 2002) on {force_name} and {velocity_name}: "
            f"T_s = {result.sample_period:.6g} s"
        )
    alarm = (result.active, "E < 0 (alarm: the PC would act)")
    save = {"overwrite": overwrite, "file_format": file_format}
    return _finish(result, fig, axes, drawn, alarm, options, title, path, **save)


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
    panels: list[Panel] = [
        (signal_label(signal_name, signal_unit), [("value", signal_name, "#1f77b4", 1.0)]),
        # the thin raw line over the thick smoothed one, so that both show where they agree
        (
            f"amplitude ({signal_unit or 'signal units'})",
            [("index", "index", "#ff7f0e", 2.0), ("index_raw", "index_raw", "0.35", 0.7)],
        ),
        ("frequency (Hz)", [("frequency", "peak bin", "#17becf", 1.0)]),
    ]
    options = options or FigureOptions()
    fig, axes, drawn = _draw(result, panels, (1.2, 1.0, 0.9), options, signal_name)
    axes[1].axhline(
        cfg.threshold, color="k", ls="--", lw=1.0, label=f"threshold = {cfg.threshold:g}"
    )
    axes[1].set_ylim(bottom=0.0)
    axes[2].axhline(cfg.cutoff, color="k", ls=":", lw=1.0, label=f"f_c = {cfg.cutoff:g} Hz")
    watched = result.frequency[drawn]
    watched = watched[np.isfinite(watched)]
    top = max(float(watched.max()) if watched.size else 0.0, cfg.cutoff)
    # the bins in use, not up to Nyquist: a 20 Hz peak must not sit on the axis at 500 Hz
    axes[2].set_ylim(0.0, 1.2 * top if top > 0 else 0.5 / result.sample_period)
    if title is None:
        n = int(cfg.window_samples)
        title = (
            f"Spectral observer on {signal_name}: N = {n} ({n * result.sample_period:.4g} s), "
            f"{cfg.window} window, f_c = {cfg.cutoff:g} Hz, β = {cfg.smoothing:g}"
        )
    alarm = (result.detected, "index > threshold (alarm)")
    save = {"overwrite": overwrite, "file_format": file_format}
    return _finish(result, fig, axes, drawn, alarm, options, title, path, **save)
