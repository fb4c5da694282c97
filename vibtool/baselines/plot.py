"""Figures of the two baselines' timelines: the passivity observer and the spectral observer.

Each figure has panels sharing the time axis, in the layout of the observer's
figure (:func:`vibtool.outputs.plotting.plot_result`):

* passivity: the force (N) and the velocity (m/s) at the port; the observed
  energy ``E`` (J); the PC's damping ``alpha`` (N s/m);
* spectral: the signal; ``index_raw`` (thin) and the smoothed ``index``
  (thick) with the threshold; the centre of the peak bin (Hz) with the
  cut-off ``f_c``.

The observer's alarm (``E < 0``: the PC would act; the index above the
threshold) is shaded on every panel, as the time with ``eta < 1`` is on the
observer's figure; every axis has its unit and the legends stand beside the
axes. A stretch of time is shown with
:class:`~vibtool.outputs.figure_options.FigureOptions` (``start``, ``end``).

Only matplotlib's object API is used (a :class:`~matplotlib.figure.Figure`
with an Agg canvas, no ``pyplot``), imported inside the functions. Long
timelines are drawn through their min/max envelope
(:func:`vibtool.outputs.figure_parts.line`); files are written whole or
not at all (:func:`vibtool.outputs.files.atomic_output`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..outputs.figure_options import FigureOptions, Window
from ..outputs.figure_parts import (
    legend_outside,
    line,
    new_figure,
    shade_spans,
    signal_label,
    time_label,
    true_spans,
)
from ..outputs.plotting import save_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .passivity import PassivityResult
    from .spectral import SpectralResult

__all__ = ["plot_passivity", "plot_spectral"]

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
    """The samples drawn and their times (the log's, as every output gives them)."""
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

    Four panels: the force (N), the velocity (m/s), the energy ``E`` (J,
    into the robot positive) with the line ``E = 0``, and the damping
    ``alpha`` (N s/m) the passivity controller would apply. The time with
    ``E < 0`` (the observer's alarm: the robot has given back more energy
    than it received) is shaded on every panel.

    Parameters
    ----------
    result : PassivityResult
        The run to draw.
    path : str or Path, optional
        Where to save the figure, as PNG, PDF or SVG by its suffix; written
        atomically (whole or not at all).
    title : str, optional
        Figure title; by default the column names and ``T_s``.
    overwrite : bool
        Replace ``path`` if it exists; by default an existing file is an error.
    file_format : str, optional
        ``png``, ``pdf`` or ``svg``; by default from the suffix of ``path``.
    force_name, velocity_name : str
        The columns' names for the legend.
    options : FigureOptions, optional
        The stretch of time to show (``start``, ``end``).

    Returns
    -------
    matplotlib.figure.Figure
        The figure, also when it has been saved.

    Raises
    ------
    ConfigError
        If the stretch asked for holds fewer than two samples.
    InputError
        If ``path`` has an unknown suffix, exists (and ``overwrite`` is false),
        its folder does not exist, or the file cannot be written.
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

    The top panel has the signal; the middle one ``index_raw`` (thin) and the
    smoothed ``index`` (thick), both single-sided amplitudes in signal units,
    with the threshold; the bottom one the centre of the peak bin (Hz) with
    the cut-off ``f_c`` (empty until the first window is full). The time
    above the threshold (the observer's alarm) is shaded on every panel.

    Parameters
    ----------
    result : SpectralResult
        The run to draw.
    path : str or Path, optional
        Where to save the figure, as PNG, PDF or SVG by its suffix; written
        atomically (whole or not at all).
    title : str, optional
        Figure title; by default the signal's name and the observer's settings.
    overwrite : bool
        Replace ``path`` if it exists; by default an existing file is an error.
    file_format : str, optional
        ``png``, ``pdf`` or ``svg``; by default from the suffix of ``path``.
    signal_name : str
        The signal's name for the axis label.
    signal_unit : str, optional
        Its unit (e.g. ``"m/s"``) for the signal's and the index's axis labels.
    options : FigureOptions, optional
        The stretch of time to show (``start``, ``end``).

    Returns
    -------
    matplotlib.figure.Figure
        The figure, also when it has been saved.

    Raises
    ------
    ConfigError
        If the stretch asked for holds fewer than two samples.
    InputError
        If ``path`` has an unknown suffix, exists (and ``overwrite`` is false),
        its folder does not exist, or the file cannot be written.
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
