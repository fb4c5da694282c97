"""Figures of observer runs, in the style of the paper's Figs. 4-6 and 15.

One run is three panels sharing the time axis: the signal with its extrema,
the index with ``V_min`` and ``V_max``, and the control ratio ``eta``. Several
runs (say the three axes of a force sensor) are a row each, those three panels
side by side. Every axis has its unit (the index has the signal's per second),
the time the controller acts (``eta < 1``) is shaded on every panel, and the
legends stand beside the axes, off the data. Pieces shared with the other
figures are in :mod:`.figure_parts`; what to draw (extrema, a stretch of time)
is a :class:`~.figure_options.FigureOptions`.

Matplotlib is imported inside the functions and only its object-oriented API
is used (a :class:`matplotlib.figure.Figure` with an Agg canvas, no
``pyplot``), so importing vibtool neither selects a backend nor creates global
figure state, and figures are freed like any other object.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ConfigError, InputError, arg
from ..series.units import unit_of_column
from .figure_options import FigureOptions
from .figure_parts import (
    DPI,
    ETA_LABEL,
    FIGSIZE,
    envelope_indices,
    index_unit,
    legend_outside,
    line,
    new_figure,
    plain_name,
    shade_spans,
    signal_label,
    thin_points,
    time_label,
    true_spans,
)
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
    "SHADE_LABEL",
    "envelope_indices",
    "plot_format",
    "plot_result",
    "result_unit",
    "save_figure",
    "unique_handles",
]

#: Extrema are marked only when the figure shows at most this many; more would hide the line.
MAX_MARKERS = 5000
#: Marker size (points); markers closer than this on the page are thinned to one.
MARKER_SIZE = 5.0
SIGNAL_COLOR = "#1f77b4"
MAX_COLOR = "#d62728"
MIN_COLOR = "#2ca02c"
INDEX_COLOR = "#ff7f0e"
ETA_COLOR = "#9467bd"
#: The legends' name for the shaded time.
SHADE_LABEL = "η < 1 (controller acting)"
#: Panel heights of one run: signal, index, eta.
HEIGHTS = (1.3, 1.0, 0.8)
#: One row of a figure of several runs (inches); its width.
ROW_HEIGHT = 2.4
WIDE = 14.0
#: The share of the figure's width the data take beside the legends (for marker thinning).
DATA_WIDTH = 0.72


@dataclass(frozen=True)
class _View:
    """The part of one run a figure draws."""

    result: ObserverResult
    unit: str | None
    drawn: slice
    inner: slice

    def __getitem__(self, column: str) -> np.ndarray:
        return getattr(self.result, column)[self.drawn]

    @property
    def t(self) -> np.ndarray:
        return self.result.time[self.drawn]

    @property
    def name(self) -> str:
        return plain_name(self.result.signal_name)


def result_unit(result: Any, given: str | None = None) -> str | None:
    """The unit to label a result's signal with.

    Parameters
    ----------
    result : object
        A result with a ``signal_name``, and perhaps a ``signal_unit``.
    given : str, optional
        A unit the caller knows; it wins.

    Returns
    -------
    str or None
        ``given``, else the unit the result carries, else the one its signal's
        name states (``Fx (N)``); None when nobody says.
    """
    name = getattr(result, "signal_name", None)
    carried = getattr(result, "signal_unit", None)
    return given or carried or (unit_of_column(name) if name else None)


def _mark_extrema(ax: Axes, view: _View, cell: tuple[float, float]) -> None:
    """Mark maxima and minima, or say why they are not marked.

    Extrema whose swing is under a marker's height (noise on a plateau) are left
    unmarked, and of markers that would cover one another one is kept.
    """
    r = view.result
    offset = view.inner.start - view.drawn.start
    found = np.flatnonzero(r.kind[view.inner]) + offset
    if found.size > MAX_MARKERS:
        ax.plot(
            [], [], ls="none", label=f"{found.size} extrema (not marked: > {MAX_MARKERS}; zoom in)"
        )
        return
    t, y, kind = view.t, view["value"], view["kind"]
    shown = found[_visible(y[found], cell[1])]
    for sign, marker, color, label in (
        (1, "^", MAX_COLOR, "maxima"),
        (-1, "v", MIN_COLOR, "minima"),
    ):
        k = shown[kind[shown] == sign]
        # the most extreme first, so that a thinned pile keeps its peak
        keep = k[thin_points(t[k], y[k], *cell, order=np.argsort(-sign * y[k], kind="stable"))]
        total = int(np.count_nonzero(kind[found] == sign))
        count = f"{total}" if keep.size == total else f"{total}, {keep.size} drawn"
        style: dict[str, Any] = {"ms": MARKER_SIZE, "mfc": "none", "mec": color, "mew": 1.1}
        ax.plot(t[keep], y[keep], ls="none", marker=marker, label=f"{label} ({count})", **style)


def _visible(y: np.ndarray, height: float) -> np.ndarray:
    """Which extrema (values in time order) swing to a neighbour by at least ``height``.

    On a plateau, sensor noise makes extrema whose swings are smaller than a
    marker: on the page they are a flat line, and marking them would bury it.
    """
    if y.size < 2 or not height > 0:
        return np.ones(y.size, dtype=bool)
    step = np.abs(np.diff(y))
    swing = np.maximum(np.concatenate(([0.0], step)), np.concatenate((step, [0.0])))
    return swing >= height


def _marker_cell(view: _View, size_px: tuple[float, float]) -> tuple[float, float]:
    """A marker's size in data units on a panel of ``size_px`` pixels."""
    y = view["value"]
    span_t = float(view.t[-1] - view.t[0]) if view.t.size > 1 else 0.0
    span_y = 1.1 * float(np.ptp(y)) if y.size else 0.0
    px = MARKER_SIZE * DPI / 72.0
    return span_t * px / size_px[0], span_y * px / size_px[1]


def _signal_panel(ax: Axes, view: _View, options: FigureOptions, size_px: tuple[float, float]):
    line(ax, view.t, view["value"], color=SIGNAL_COLOR, lw=1.0, label=view.name)
    if options.extrema:
        _mark_extrema(ax, view, _marker_cell(view, size_px))
    ax.set_ylabel(signal_label(view.result.signal_name, view.unit))


def _index_top(view: _View) -> tuple[float, bool]:
    """Upper y limit of the index panel and whether ``index_raw`` is clipped by it."""
    limited = max(float(view["index"].max(initial=0.0)), view.result.config.v_max)
    raw = float(view["index_raw"].max(initial=0.0))
    if raw > 3.0 * limited:
        return 1.3 * limited, True
    return 1.3 * max(limited, raw), False


def _index_panel(ax: Axes, view: _View) -> None:
    """``index_raw`` (thin) and ``index`` (thick) with the V_min / V_max thresholds."""
    cfg = view.result.config
    top, clipped = _index_top(view)
    raw_label = "index_raw (clipped)" if clipped else "index_raw"
    line(ax, view.t, view["index_raw"], color="0.45", lw=0.7, label=raw_label)
    line(ax, view.t, view["index"], color=INDEX_COLOR, lw=2.2, label="index")
    ax.axhline(cfg.v_min, color="k", ls="--", lw=1.0, label=f"V_min = {cfg.v_min:g}")
    ax.axhline(cfg.v_max, color="k", ls="-.", lw=1.0, label=f"V_max = {cfg.v_max:g}")
    ax.set_ylim(0.0, top)
    ax.set_ylabel(f"index ({index_unit(view.unit)})")


def _eta_panel(ax: Axes, view: _View) -> None:
    """The control ratio with its floor ``eta_min``."""
    eta_min = view.result.config.eta_min
    line(ax, view.t, view["eta"], color=ETA_COLOR, lw=1.8, label="η")
    ax.axhline(eta_min, color="k", ls=":", lw=1.0, label=f"η_min = {eta_min:g}")
    ax.set_ylim(0.0, 1.05)
    ax.set_ylabel(ETA_LABEL)


def _shade(axes: Sequence[Axes], view: _View) -> None:
    """The time with ``eta < 1`` on every panel, each legend naming it."""
    spans = true_spans(view.t, view["eta"] < 1.0)
    for ax in axes:
        shade_spans(ax, spans, label=SHADE_LABEL, min_width=view.result.sample_period)


def _parameters(result: ObserverResult) -> str:
    cfg = result.config

    def rate(value: float | None) -> str:
        return "off" if value is None else f"{value:g}/s"

    return (
        f"T_w = {cfg.wide_window:g} s, T_n = {cfg.narrow_window:g} s, λ = {cfg.scale:g}, "
        f"L_r = {rate(cfg.rise_limit)}, L_f = {rate(cfg.fall_limit)}"
    )


def _default_title(results: Sequence[ObserverResult]) -> str:
    names = ", ".join(plain_name(r.signal_name) for r in results)
    params = {_parameters(r) for r in results}
    tail = f": {params.pop()}" if len(params) == 1 else " (parameters in each row's legend)"
    return f"Vibration observer on {names}{tail}"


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


def _views(
    results: Sequence[ObserverResult],
    units: Sequence[str | None],
    options: FigureOptions,
) -> tuple[list[_View], float, float]:
    """What to draw of each run, the first time of any and how long they last after it.

    Times are the runs' own (the log's, as the summary and timeline give them).
    """
    timed = [r for r in results if len(r)]
    first = min((float(r.time[0]) for r in timed), default=0.0)
    views = []
    for r, unit in zip(results, units):
        w = options.window(r.time, name=plain_name(r.signal_name))
        views.append(_View(r, unit, w.drawn, w.inner))
    duration = max((float(r.time[-1]) - first for r in timed), default=0.0)
    return views, first, duration


def _one_run(view: _View, options: FigureOptions) -> tuple[Figure, list[Axes]]:
    """Three stacked panels, each with its legend beside it."""
    fig, grid = new_figure(3, 1, sharex=True, height_ratios=HEIGHTS)
    axes = list(grid[:, 0])
    high = FIGSIZE[1] * DPI * 0.85 * HEIGHTS[0] / sum(HEIGHTS)
    _signal_panel(axes[0], view, options, (FIGSIZE[0] * DPI * DATA_WIDTH, high))
    _index_panel(axes[1], view)
    _eta_panel(axes[2], view)
    _shade(axes, view)
    for ax in axes:
        legend_outside(ax)
    return fig, axes


def unique_handles(axes: Sequence[Axes]) -> list[Any]:
    """The labelled artists of ``axes``, one per label, for one legend of several panels.

    Parameters
    ----------
    axes : sequence of Axes

    Returns
    -------
    list of Artist
        In the order the panels and their artists come, the first of each label.
    """
    seen: dict[str, Any] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(label, handle)
    return list(seen.values())


def _several_runs(views: Sequence[_View], options: FigureOptions) -> tuple[Figure, list[Axes]]:
    """A row per run: signal, index and eta side by side, one legend per row beside it."""
    n = len(views)
    fig, grid = new_figure(n, 3, figsize=(WIDE, 1.2 + ROW_HEIGHT * n), sharex=True)
    size = (WIDE * DPI * DATA_WIDTH / 3.0, ROW_HEIGHT * DPI * 0.7)
    for row, view in zip(grid, views):
        _signal_panel(row[0], view, options, size)
        _index_panel(row[1], view)
        _eta_panel(row[2], view)
        _shade(row, view)
        legend_outside(row[2], unique_handles(row))
    for ax, heading in zip(grid[0], ("signal", "vibration index", "control ratio")):
        ax.set_title(heading, fontsize="medium")
    return fig, [ax for row in grid for ax in row]


def plot_result(
    result: ObserverResult | Sequence[ObserverResult],
    path: str | Path | None = None,
    *,
    title: str | None = None,
    overwrite: bool = False,
    signal_unit: str | Sequence[str | None] | None = None,
    file_format: str | None = None,
    options: FigureOptions | None = None,
) -> Figure:
    """Draw observer runs: signal with extrema, index with thresholds, and eta.

    One run is three stacked panels sharing the time axis: the signal with
    its detected maxima and minima; ``index_raw`` (thin) and the rate-limited
    ``index`` (thick) with the ``V_min`` and ``V_max`` lines; the control
    ratio ``eta`` with ``eta_min``. Several runs are a row each, the same
    three panels side by side, all on one time axis. Time is in seconds from
    the (earliest) first sample; the time with ``eta < 1`` is shaded on every
    panel; the index is labelled in the signal's unit per second, ``eta`` as
    dimensionless; legends stand to the right of the axes.

    Long logs are drawn through a min/max envelope (:func:`envelope_indices`),
    so a million samples plot in about a second. Extrema markers that would
    cover one another (a plateau, a dense buzz) are thinned to one per
    marker's size, the most extreme kept, and the legend counts both; beyond
    :data:`MAX_MARKERS` in view they are not marked, and the legend says so.

    Parameters
    ----------
    result : ObserverResult or sequence of ObserverResult
        The run, or the runs, to draw.
    path : str or Path, optional
        Where to save the figure, as PNG, PDF or SVG by its suffix. Written atomically: on any error no
        file (and no temporary file) is left behind.
    title : str, optional
        Figure title; by default the signal names and the observer parameters.
    overwrite : bool
        Replace ``path`` if it exists; by default an existing file is an error.
    signal_unit : str or sequence of str, optional
        Unit of the signal (one per run), e.g. ``"m/s"``; by default the one the
        result carries or its name states (see :func:`result_unit`).
    file_format : str, optional
        ``png``, ``pdf`` or ``svg``; by default from the suffix of ``path``.
    options : FigureOptions, optional
        Extrema markers on or off, and the stretch of time to show.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, also when it has been saved.

    Raises
    ------
    ConfigError
        If there is no result, the units are not one per result, or the stretch
        asked for holds fewer than two samples of a run.
    InputError
        If ``path`` exists (and ``overwrite`` is false), its folder does not
        exist, or the file cannot be written.
    """
    results = list(result) if isinstance(result, Sequence) else [result]
    options = options or FigureOptions()
    if not results:
        raise ConfigError("nothing to draw: pass one result or several")
    if signal_unit is None or isinstance(signal_unit, str):
        given: list[str | None] = [signal_unit] * len(results)
    else:
        given = list(signal_unit)
    if len(given) != len(results):
        raise ConfigError(
            f"{arg('signal_unit')} has {len(given)} units for {len(results)} results; "
            "give one per result, or one for all"
        )
    units = [result_unit(r, u) for r, u in zip(results, given)]
    views, first, duration = _views(results, units, options)
    if len(views) == 1:
        fig, axes = _one_run(views[0], options)
    else:
        fig, axes = _several_runs(views, options)
    if duration > 0:
        axes[-1].set_xlim(*options.limits(duration, first))
    for ax in axes:
        ax.grid(True, lw=0.4, alpha=0.5)
    bottom = axes[-3:] if len(views) > 1 else axes[-1:]
    for ax in bottom:
        ax.set_xlabel(time_label())
    fig.suptitle(_default_title(results) if title is None else title, fontsize="medium")
    if path is not None:
        save_figure(fig, path, overwrite=overwrite, file_format=file_format)
    return fig
