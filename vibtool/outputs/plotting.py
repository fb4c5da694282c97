"""Figures of an observer run, in the style of the paper's Figs. 4-6 and 15.

Matplotlib is imported inside the functions and only its object-oriented API
is used (a :class:`matplotlib.figure.Figure` with an Agg canvas, no
``pyplot``), so importing vibtool neither selects a backend nor creates global
figure state, and figures are freed like any other object.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from .files import atomic_output

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..observer.timeline import ObserverResult

__all__ = [
    "DPI",
    "FIGSIZE",
    "MAX_MARKERS",
    "PLOT_FORMATS",
    "envelope_indices",
    "plot_format",
    "plot_result",
    "save_figure",
]

#: Extrema are marked only when there are at most this many; more would hide the line.
MAX_MARKERS = 5000
#: Lines longer than this many points are drawn as a min/max envelope.
ENVELOPE_BUCKETS = 2000

#: Size (inches) and resolution of vibtool's figures, shared by every plotting module.
FIGSIZE = (10.0, 7.5)
DPI = 110
SIGNAL_COLOR = "#1f77b4"
MAX_COLOR = "#d62728"
MIN_COLOR = "#2ca02c"
INDEX_COLOR = "#ff7f0e"
ETA_COLOR = "#9467bd"


def envelope_indices(y: np.ndarray, buckets: int = ENVELOPE_BUCKETS) -> np.ndarray:
    """Sample numbers that draw ``y`` like the full line at ``buckets`` pixel columns.

    The samples are split into about ``buckets`` runs of equal length; the
    smallest and the largest sample of each run are kept, in time order, with
    the very first and last samples. A line through them covers the same
    pixels as a line through every sample (a min/max envelope), at a cost of
    ``O(N)`` once instead of drawing ``N`` points.

    Parameters
    ----------
    y : ndarray
        The values to draw.
    buckets : int
        Number of runs, about twice the plot's width in pixels.

    Returns
    -------
    ndarray of int
        Sorted, unique sample numbers; all of them when ``y`` is short.
    """
    n = y.shape[0]
    if n <= 4 * buckets:
        return np.arange(n)
    size = n // buckets
    runs = -(-n // size)  # ceil: the last run may be short, every run is non-empty
    padded = np.pad(y, (0, size * runs - n), mode="edge").reshape(runs, size)
    base = np.arange(runs) * size
    keep = np.concatenate(([0, n - 1], base + padded.argmin(axis=1), base + padded.argmax(axis=1)))
    return np.unique(np.minimum(keep, n - 1))


def _line(ax: Axes, t: np.ndarray, y: np.ndarray, **kwargs) -> None:
    """Plot ``y`` against ``t``, decimated to its envelope when long."""
    k = envelope_indices(y)
    ax.plot(t[k], y[k], **kwargs)


def _mark_extrema(ax: Axes, result: ObserverResult) -> None:
    """Mark maxima and minima with different markers, or say why they are not marked."""
    extrema = result.extrema_indices()
    if extrema.size > MAX_MARKERS:
        ax.plot([], [], ls="none", label=f"{extrema.size} extrema (not marked: > {MAX_MARKERS})")
        return
    for kind, marker, color, label in (
        (1, "^", MAX_COLOR, "maxima"),
        (-1, "v", MIN_COLOR, "minima"),
    ):
        k = extrema[result.kind[extrema] == kind]
        style: dict[str, Any] = {
            "ls": "none",
            "marker": marker,
            "ms": 5,
            "mfc": "none",
            "mec": color,
            "mew": 1.1,
        }
        ax.plot(result.time[k], result.value[k], label=f"{label} ({k.size})", **style)


def _signal_panel(ax: Axes, result: ObserverResult, unit: str | None) -> None:
    """The signal with its maxima and minima."""
    name = result.signal_name
    _line(ax, result.time, result.value, color=SIGNAL_COLOR, lw=1.0, label=name)
    _mark_extrema(ax, result)
    ax.set_ylabel(f"{name} ({unit})" if unit else name)
    ax.legend(loc="best", fontsize="small", ncols=3, framealpha=0.85)


def _index_top(result: ObserverResult) -> tuple[float, bool]:
    """Upper y limit of the index panel and whether ``index_raw`` is clipped by it."""
    cfg = result.config
    limited = max(float(result.index.max(initial=0.0)), cfg.v_max)
    raw = float(result.index_raw.max(initial=0.0))
    if raw > 3.0 * limited:
        return 1.3 * limited, True
    return 1.3 * max(limited, raw), False


def _index_panel(ax: Axes, result: ObserverResult) -> None:
    """``index_raw`` (thin) and ``index`` (thick) with the V_min / V_max thresholds."""
    cfg = result.config
    top, clipped = _index_top(result)
    raw_label = "index_raw (clipped)" if clipped else "index_raw"
    _line(ax, result.time, result.index_raw, color="0.45", lw=0.7, label=raw_label)
    _line(ax, result.time, result.index, color=INDEX_COLOR, lw=2.2, label="index")
    ax.axhline(cfg.v_min, color="k", ls="--", lw=1.0, label=f"V_min = {cfg.v_min:g}")
    ax.axhline(cfg.v_max, color="k", ls="-.", lw=1.0, label=f"V_max = {cfg.v_max:g}")
    ax.set_ylim(0.0, top)
    ax.set_ylabel("index (-)")
    ax.legend(loc="best", fontsize="small", ncols=2, framealpha=0.85)


def _eta_panel(ax: Axes, result: ObserverResult) -> None:
    """The control ratio with its floor ``eta_min``."""
    eta_min = result.config.eta_min
    _line(ax, result.time, result.eta, color=ETA_COLOR, lw=1.8, label="η")
    ax.axhline(eta_min, color="k", ls=":", lw=1.0, label=f"η_min = {eta_min:g}")
    ax.set_ylim(0.0, 1.05)
    ax.set_ylabel("η (-)")
    ax.set_xlabel("time (s)")
    ax.legend(loc="best", fontsize="small", ncols=2, framealpha=0.85)


def _default_title(result: ObserverResult) -> str:
    cfg = result.config

    def rate(value: float | None) -> str:
        return "off" if value is None else f"{value:g}/s"

    return (
        f"Vibration observer on {result.signal_name}: T_w = {cfg.wide_window:g} s, "
        f"T_n = {cfg.narrow_window:g} s, λ = {cfg.scale:g}, "
        f"L_r = {rate(cfg.rise_limit)}, L_f = {rate(cfg.fall_limit)}"
    )


#: Figure formats by file suffix.
PLOT_FORMATS = {".png": "png", ".pdf": "pdf", ".svg": "svg"}


def plot_format(path: str | Path) -> str:
    """The figure format for ``path``'s suffix (png, pdf or svg).

    Parameters
    ----------
    path : str or Path
        The figure file.

    Returns
    -------
    str
        ``png``, ``pdf`` or ``svg``.

    Raises
    ------
    InputError
        For any other suffix.
    """
    from .files import format_by_suffix

    return format_by_suffix(path, PLOT_FORMATS, "plot", "figure")


def save_figure(
    fig: Figure, path: str | Path, *, overwrite: bool = False, file_format: str | None = None
) -> None:
    """Write ``fig`` to ``path``: the file appears whole or not at all.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or Path
        ``.png``, ``.pdf`` or ``.svg``.
    overwrite : bool
        Replace ``path`` if it exists.
    file_format : str, optional
        ``png``, ``pdf`` or ``svg``; by default from the suffix of ``path``.

    Raises
    ------
    InputError
        If the suffix is unknown, ``path`` exists (and ``overwrite`` is false),
        its folder does not exist, or the file cannot be written.
    """
    fmt = file_format or plot_format(path)
    try:
        with atomic_output(path, overwrite=overwrite) as tmp:
            fig.savefig(tmp, format=fmt)
    except OSError as exc:
        raise InputError(f"cannot write plot {str(path)!r}: {exc.strerror or exc}") from None


def plot_result(
    result: ObserverResult,
    path: str | Path | None = None,
    *,
    title: str | None = None,
    overwrite: bool = False,
    signal_unit: str | None = None,
    file_format: str | None = None,
) -> Figure:
    """Draw an observer run: signal with extrema, index with thresholds, and eta.

    Three stacked panels share the time axis: the signal with its detected
    maxima and minima; ``index_raw`` (thin) and the rate-limited ``index``
    (thick) with the ``V_min`` and ``V_max`` lines; the control ratio ``eta``
    with ``eta_min``. Long logs are drawn through a min/max envelope
    (:func:`envelope_indices`), so a million samples plot in about a second;
    extrema are marked only when there are at most :data:`MAX_MARKERS`, and
    the legend says so otherwise.

    Parameters
    ----------
    result : ObserverResult
        The run to draw.
    path : str or Path, optional
        Where to save the figure, as PNG, PDF or SVG by its suffix. Written atomically: on any error no
        file (and no temporary file) is left behind.
    title : str, optional
        Figure title; by default the signal name and the observer parameters.
    overwrite : bool
        Replace ``path`` if it exists; by default an existing file is an error.
    signal_unit : str, optional
        Unit of the signal for the first panel's axis label, e.g. ``"m/s"``.
    file_format : str, optional
        ``png``, ``pdf`` or ``svg``; by default from the suffix of ``path``.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, also when it has been saved.

    Raises
    ------
    InputError
        If ``path`` exists (and ``overwrite`` is false), its folder does not
        exist, or the file cannot be written.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(3, 1, sharex=True, height_ratios=(1.3, 1.0, 0.8))
    _signal_panel(axes[0], result, signal_unit)
    _index_panel(axes[1], result)
    _eta_panel(axes[2], result)
    if len(result) > 1:
        axes[2].set_xlim(float(result.time[0]), float(result.time[-1]))
    for ax in axes:
        ax.grid(True, lw=0.4, alpha=0.5)
    fig.suptitle(_default_title(result) if title is None else title, fontsize="medium")
    if path is not None:
        save_figure(fig, path, overwrite=overwrite, file_format=file_format)
    return fig
