"""Figures of the two baselines' timelines: the passivity observer and the spectral observer.

Each figure has three panels sharing the time axis, in the layout of the
observer's figure (:func:`vibtool.outputs.plotting.plot_result`):

* passivity: force (N) and velocity (m/s) at the port; the observed energy
  ``E`` (J) with the time it is below 0 (the alarm: the PC would act) shaded;
  the PC's damping ``alpha`` (N s/m);
* spectral: the signal; ``index_raw`` (thin) and the smoothed ``index``
  (thick) with the threshold, the time above it shaded; the centre of the
  peak bin (Hz) with the cut-off ``f_c``.

Only matplotlib's object API is used (a :class:`~matplotlib.figure.Figure`
with an Agg canvas, no ``pyplot``), imported inside the functions. Long
timelines are drawn through their min/max envelope
(:func:`vibtool.outputs.plotting.envelope_indices`); files are written whole or
not at all (:func:`vibtool.outputs.files.atomic_output`).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..outputs.plotting import DPI, FIGSIZE, envelope_indices, save_figure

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
LEGEND = {"loc": "best", "fontsize": "small", "framealpha": 0.85}


def _line(ax: Axes, t: np.ndarray, y: np.ndarray, **style: Any) -> None:
    """Plot ``y`` against ``t``, through its min/max envelope when long (NaN left as gaps)."""
    k = envelope_indices(np.nan_to_num(y, nan=0.0))
    ax.plot(t[k], y[k], **style)


def _shade(ax: Axes, t: np.ndarray, mask: np.ndarray, label: str) -> None:
    """Shade the time where ``mask`` holds, over the panel's full height."""
    if not mask.any():
        return
    k = envelope_indices(mask.astype(np.float64))  # keeps each bucket's on and off samples
    ax.fill_between(
        t[k],
        0.0,
        1.0,
        where=mask[k],
        transform=ax.get_xaxis_transform(),
        color=ALARM_COLOR,
        alpha=0.15,
        lw=0.0,
        label=label,
    )


def _figure() -> tuple[Figure, Any]:
    """A figure on an Agg canvas with three panels sharing the time axis."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(3, 1, sharex=True, height_ratios=(1.2, 1.0, 0.9))
    return fig, axes


def _finish(
    fig: Figure,
    axes: Any,
    t: np.ndarray,
    title: str,
    path: str | Path | None,
    overwrite: bool,
    file_format: str | None,
) -> Figure:
    """Time axis, grid and title; save to ``path`` if given."""
    axes[-1].set_xlabel("time (s)")
    if t.size > 1:
        axes[-1].set_xlim(float(t[0]), float(t[-1]))
    for ax in axes:
        ax.grid(True, lw=0.4, alpha=0.5)
    fig.suptitle(title, fontsize="medium")
    if path is not None:
        save_figure(fig, path, overwrite=overwrite, file_format=file_format)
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
) -> Figure:
    """Draw a passivity observer run: port force and velocity, energy ``E``, damping ``alpha``.

    The top panel has the force (N, left axis) and the velocity (m/s, right
    axis); the middle one the energy ``E`` (J, into the robot positive) with
    the line ``E = 0`` and the time with ``E < 0`` shaded (the observer's
    alarm: the robot has given back more energy than it received); the bottom
    one the damping ``alpha`` (N s/m) the passivity controller would apply.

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

    Returns
    -------
    matplotlib.figure.Figure
        The figure, also when it has been saved.

    Raises
    ------
    InputError
        If ``path`` has an unknown suffix, exists (and ``overwrite`` is false),
        its folder does not exist, or the file cannot be written.
    """
    fig, axes = _figure()
    t = result.time
    ax = axes[0]
    _line(ax, t, result.force, color=FORCE_COLOR, lw=1.0, label=f"{force_name} (N)")
    ax.set_ylabel("force (N)")
    right = ax.twinx()
    _line(right, t, result.velocity, color=VELOCITY_COLOR, lw=1.0, label=f"{velocity_name} (m/s)")
    right.set_ylabel("velocity (m/s)")
    handles = ax.get_legend_handles_labels()[0] + right.get_legend_handles_labels()[0]
    ax.legend(handles=handles, ncols=2, **LEGEND)

    ax = axes[1]
    _line(ax, t, result.energy, color=ENERGY_COLOR, lw=1.6, label="E")
    ax.axhline(0.0, color="k", ls="--", lw=1.0, label="E = 0")
    _shade(ax, t, result.active, "E < 0 (alarm: the PC would act)")
    ax.set_ylabel("energy E (J)")
    ax.legend(ncols=3, **LEGEND)

    ax = axes[2]
    _line(ax, t, result.alpha, color=ALPHA_COLOR, lw=1.2, label="α")
    _shade(ax, t, result.active, "E < 0")
    ax.set_ylim(bottom=0.0)
    ax.set_ylabel("damping α (N s/m)")
    ax.legend(ncols=2, **LEGEND)

    if title is None:
        title = (
            f"Passivity observer (Hannaford & Ryu 2002) on {force_name} and {velocity_name}: "
            f"T_s = {result.sample_period:.6g} s"
        )
    return _finish(fig, axes, t, title, path, overwrite, file_format)


def plot_spectral(
    result: SpectralResult,
    path: str | Path | None = None,
    *,
    title: str | None = None,
    overwrite: bool = False,
    file_format: str | None = None,
    signal_name: str = "value",
    signal_unit: str | None = None,
) -> Figure:
    """Draw a spectral observer run: the signal, the index with its threshold, the frequency.

    The top panel has the signal; the middle one ``index_raw`` (thin) and the
    smoothed ``index`` (thick), both single-sided amplitudes in signal units,
    with the threshold and the time above it shaded (the observer's alarm);
    the bottom one the centre of the peak bin (Hz) with the cut-off ``f_c``
    (empty until the first window is full).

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

    Returns
    -------
    matplotlib.figure.Figure
        The figure, also when it has been saved.

    Raises
    ------
    InputError
        If ``path`` has an unknown suffix, exists (and ``overwrite`` is false),
        its folder does not exist, or the file cannot be written.
    """
    cfg = result.config
    unit = signal_unit or "signal units"
    fig, axes = _figure()
    t = result.time
    ax = axes[0]
    _line(ax, t, result.value, color=SIGNAL_COLOR, lw=1.0, label=signal_name)
    ax.set_ylabel(f"{signal_name} ({signal_unit})" if signal_unit else signal_name)
    ax.legend(**LEGEND)

    ax = axes[1]
    _line(ax, t, result.index, color=INDEX_COLOR, lw=2.0, label="index")
    # the thin raw line over the thick smoothed one, so that both show where they agree
    _line(ax, t, result.index_raw, color="0.35", lw=0.7, label="index_raw")
    ax.axhline(cfg.threshold, color="k", ls="--", lw=1.0, label=f"threshold = {cfg.threshold:g}")
    _shade(ax, t, result.detected, "index > threshold (alarm)")
    ax.set_ylim(bottom=0.0)
    ax.set_ylabel(f"amplitude ({unit})")
    ax.legend(ncols=2, **LEGEND)

    ax = axes[2]
    _line(ax, t, result.frequency, color=FREQUENCY_COLOR, lw=1.0, label="peak bin")
    ax.axhline(cfg.cutoff, color="k", ls=":", lw=1.0, label=f"f_c = {cfg.cutoff:g} Hz")
    watched = result.frequency[np.isfinite(result.frequency)]
    top = max(float(watched.max()) if watched.size else 0.0, cfg.cutoff)
    # the bins in use, not up to Nyquist: a 20 Hz peak must not sit on the axis at 500 Hz
    ax.set_ylim(0.0, 1.2 * top if top > 0 else 0.5 / result.sample_period)
    ax.set_ylabel("frequency (Hz)")
    ax.legend(ncols=2, **LEGEND)

    if title is None:
        n = int(cfg.window_samples)
        title = (
            f"Spectral observer on {signal_name}: N = {n} ({n * result.sample_period:.4g} s), "
            f"{cfg.window} window, f_c = {cfg.cutoff:g} Hz, β = {cfg.smoothing:g}"
        )
    return _finish(fig, axes, t, title, path, overwrite, file_format)
