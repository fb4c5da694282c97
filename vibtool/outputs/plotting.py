"""Figures: the observer's (after the paper's Figs. 4-6 and 15) and the pieces every figure
shares, on matplotlib's object API (an Agg canvas, no ``pyplot``: no backend chosen, no global
state). Times are the log's, as its summary, timeline and segments give them."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ConfigError, InputError, arg, number
from ..series.units import unit_of_column, without_unit
from .files import atomic_output, format_by_suffix

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..observer.timeline import ObserverResult

#: Size (inches) and resolution of vibtool's figures.
FIGSIZE = (10.0, 7.5)
DPI = 110
#: Lines longer than this many points are drawn as a min/max envelope.
ENVELOPE_BUCKETS = 2000
#: Shading of the time the controller acts (``eta < 1``), over every panel.
SHADE_COLOR = "#9467bd"
SHADE_ALPHA = 0.13
SHADE_LABEL = "η < 1 (controller acting)"
#: The control ratio is a ratio of gains: it has no unit, and the label says so.
ETA_LABEL = "η (dimensionless)"
#: Extrema are marked only when the figure shows at most this many; more would hide the line.
MAX_MARKERS = 5000
#: Marker size (points); markers closer than this on the page are thinned to one.
MARKER_SIZE = 5.0
#: Panel heights of one run: signal, index, eta.
HEIGHTS = (1.3, 1.0, 0.8)
#: One row of a figure of several runs (inches); its width.
ROW_HEIGHT = 2.4
WIDE = 14.0
#: The share of the figure's width the data take beside the legends (for marker thinning).
DATA_WIDTH = 0.72
PLOT_FORMATS = {".png": "png", ".pdf": "pdf", ".svg": "svg"}
#: How a rate limit reads in a title, by ``limit_unit`` (docs/rate-limits.md).
_LIMIT_UNITS = {
    "per-second": "/s",
    "per-sample": "/sample",
    "scaled": " λ/s",
    "relative": "/s (relative)",
}


@dataclass(frozen=True)
class Window:
    """The samples shown (``inner``: extrema are counted there) and ``drawn`` (one more each side)."""

    inner: slice
    drawn: slice


@dataclass(frozen=True)
class FigureOptions:
    """How to draw a timeline figure: mark the ``extrema`` or not, show the stretch from
    ``start`` to ``end`` (s, the log's times; None: from the first / to the last sample).
    ConfigError if either is not finite, or ``start`` is not before ``end``."""

    extrema: bool = True
    start: float | None = None
    end: float | None = None

    def __post_init__(self) -> None:
        for name in ("start", "end"):
            value = getattr(self, name)
            if value is not None and not math.isfinite(value):
                raise ConfigError(f"{arg(name)} must be a finite number of seconds, got {value!r}")
        if self.start is not None and self.end is not None and self.end <= self.start:
            raise ConfigError(f"{arg('end', self.end)} must be after {arg('start', self.start)}")

    def limits(self, duration: float, first: float = 0.0) -> tuple[float, float]:
        """The time axis's limits (s) for a log of ``duration`` s from ``first``, never past it."""
        last = first + duration
        return (
            first if self.start is None else self.start,
            last if self.end is None else min(last, self.end),
        )

    def window(self, time: np.ndarray, origin: float = 0.0, name: str = "the signal") -> Window:
        """The samples of ``time`` the figure draws (``start`` and ``end`` count from ``origin``);
        ConfigError if fewer than two lie between them."""
        n = time.shape[0]
        if self.start is None and self.end is None:
            return Window(slice(0, n), slice(0, n))
        lo = -math.inf if self.start is None else origin + self.start
        hi = math.inf if self.end is None else origin + self.end
        i0 = int(np.searchsorted(time, lo, side="left"))
        i1 = int(np.searchsorted(time, hi, side="right"))
        if i1 - i0 < 2:
            runs = (
                f"from {number(time[0] - origin, 10)} s to {number(time[-1] - origin, 10)} s"
                if n
                else "nowhere: it has no samples"
            )
            given = [(k, v) for k, v in (("start", self.start), ("end", self.end)) if v is not None]
            raise ConfigError(
                f"{' and '.join(arg(k, v) for k, v in given)} leave{'s' if len(given) == 1 else ''} "
                f"{'1 sample' if i1 - i0 == 1 else 'no samples'} of {name} to draw (at least 2 "
                f"are needed); it runs {runs}"
            )
        return Window(slice(i0, i1), slice(max(i0 - 1, 0), min(i1 + 1, n)))


def envelope_indices(y: np.ndarray, buckets: int = ENVELOPE_BUCKETS) -> np.ndarray:
    """Sample numbers that draw ``y`` as the full line at ``buckets`` pixel columns would: each
    run's smallest and largest, and the first and last (all of them when ``y`` is short)."""
    n = y.shape[0]
    if n <= 4 * buckets:
        return np.arange(n)
    size = n // buckets
    runs = -(-n // size)  # ceil: the last run may be short, every run is non-empty
    padded = np.pad(y, (0, size * runs - n), mode="edge").reshape(runs, size)
    base = np.arange(runs) * size
    keep = np.concatenate(([0, n - 1], base + padded.argmin(axis=1), base + padded.argmax(axis=1)))
    return np.unique(np.minimum(keep, n - 1))


def new_figure(
    rows: int, cols: int = 1, *, figsize: tuple[float, float] = FIGSIZE, **grid: Any
) -> tuple[Figure, np.ndarray]:
    """A figure on an Agg canvas (constrained layout) and its ``rows × cols`` panels."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, cols, squeeze=False, **grid)


def line(ax: Axes, t: np.ndarray, y: np.ndarray, **style: Any) -> None:
    """Plot ``y`` against ``t``, through its min/max envelope when long (NaN left as gaps)."""
    k = envelope_indices(np.nan_to_num(y, nan=0.0))
    ax.plot(t[k], y[k], **style)


def true_spans(t: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The runs where ``mask`` holds as ``(k, 2)`` times of their first and last samples."""
    edges = np.diff(
        np.concatenate(([False], np.asarray(mask, dtype=bool), [False])).astype(np.int8)
    )
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1) - 1
    return np.column_stack((t[starts], t[ends])) if starts.size else np.empty((0, 2))


def shade_spans(
    ax: Axes,
    spans: np.ndarray,
    *,
    label: str | None = None,
    color: str = SHADE_COLOR,
    alpha: float = SHADE_ALPHA,
    min_width: float = 0.0,
) -> None:
    """Shade ``spans`` (:func:`true_spans`) over the height of ``ax``, each at least
    ``min_width`` s wide (so that one of a single sample shows)."""
    if len(spans) == 0:
        return
    widths = np.maximum(spans[:, 1] - spans[:, 0], min_width)
    ax.broken_barh(
        list(zip(spans[:, 0].tolist(), widths.tolist())),
        (0.0, 1.0),
        transform=ax.get_xaxis_transform(),
        facecolor=color,
        alpha=alpha,
        lw=0.0,
        zorder=0.5,
        label=label,
    )


def legend_outside(
    ax: Axes, handles: Sequence[Artist] | None = None, *, ncols: int = 1, **style: Any
) -> None:
    """A legend right of ``ax``, where it cannot hide data (and panels keep one width)."""
    options: dict[str, Any] = {
        "loc": "upper left",
        "bbox_to_anchor": (1.01, 1.0),
        "borderaxespad": 0.0,
        "fontsize": "small",
        "frameon": False,
        "ncols": ncols,
        **style,
    }
    if handles is not None:
        options["handles"] = list(handles)
    ax.legend(**options)


def thin_points(
    x: np.ndarray, y: np.ndarray, cell_x: float, cell_y: float, order: np.ndarray | None = None
) -> np.ndarray:
    """Which markers to draw so that none piles on another, in increasing order: in each
    occupied ``cell_x × cell_y`` cell (data units; not positive keeps all) the first marker
    in ``order`` (by default time order)."""
    n = x.shape[0]
    if n == 0 or not (cell_x > 0 and cell_y > 0):
        return np.arange(n)
    order = np.arange(n) if order is None else np.asarray(order)
    cells = np.column_stack(
        (np.floor((x[order] - x.min()) / cell_x), np.floor((y[order] - y.min()) / cell_y))
    )
    _, first = np.unique(cells, axis=0, return_index=True)
    return np.sort(order[first])


def signal_label(name: str, unit: str | None) -> str:
    """``Fx (N)``, or ``velocity (signal units)`` when the log does not say."""
    return f"{without_unit(name)} ({unit or 'signal units'})"


def index_unit(unit: str | None) -> str:
    """The vibration index's unit: the signal's per second (``V = λ Σ|Δy| / Δt``).

    Examples
    --------
    >>> index_unit("N"), index_unit("m/s"), index_unit("m/s^2"), index_unit(None)
    ('N/s', 'm/s²', 'm/s³', 'index units')
    """
    if not unit:
        return "index units"
    for per, more in (("/s", "/s²"), ("/s^2", "/s³"), ("/s²", "/s³")):
        if unit.endswith(per):
            return unit[: -len(per)] + more
    return f"({unit})/s" if "/" in unit else f"{unit}/s"


def squared(unit: str | None) -> str:
    """A unit squared, for power spectral densities (``N²``, ``(m/s)²``)."""
    if not unit:
        return "(signal units)²"
    return f"{unit}²" if unit.isalnum() else f"({unit})²"


def time_label() -> str:
    return "time (s)"


def unique_handles(axes: Sequence[Axes]) -> list[Any]:
    """The first artist of each label of ``axes``, for one legend of several panels."""
    seen: dict[str, Any] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(label, handle)
    return list(seen.values())


def save_figure(
    fig: Figure, path: str | Path, *, overwrite: bool = False, file_format: str | None = None
) -> None:
    """Write ``fig`` to ``path`` (png, pdf or svg, by default by its suffix), whole or not at
    all; InputError for an unknown suffix or a path that cannot be written (see files)."""
    fmt = file_format or format_by_suffix(path, PLOT_FORMATS, "plot", "figure")
    try:
        with atomic_output(path, overwrite=overwrite) as tmp:
            fig.savefig(tmp, format=fmt)
    except OSError as exc:
        raise InputError(f"cannot write plot {str(path)!r}: {exc.strerror or exc}") from None


def result_unit(result: Any, given: str | None = None) -> str | None:
    """A result's unit: ``given``, else its ``signal_unit``, else its name's (``Fx (N)``)."""
    name = getattr(result, "signal_name", None)
    carried = getattr(result, "signal_unit", None)
    return given or carried or (unit_of_column(name) if name else None)


@dataclass(frozen=True)
class _View:
    """The part of one run a figure draws."""

    result: ObserverResult
    unit: str | None
    window: Window

    def __getitem__(self, column: str) -> np.ndarray:
        return getattr(self.result, column)[self.window.drawn]


def _mark_extrema(ax: Axes, view: _View, cell: tuple[float, float]) -> None:
    """Mark the extrema that swing a marker's height, the most extreme of those that overlap."""
    inner, drawn = view.window.inner, view.window.drawn
    found = np.flatnonzero(view.result.kind[inner]) + (inner.start - drawn.start)
    if found.size > MAX_MARKERS:
        ax.plot(
            [], [], ls="none", label=f"{found.size} extrema (not marked: > {MAX_MARKERS}; zoom in)"
        )
        return
    t, y, kind = view["time"], view["value"], view["kind"]
    shown = found[_visible(y[found], cell[1])]
    for sign, marker, color, label in (
        (1, "^", "C3", "maxima"),
        (-1, "v", "C2", "minima"),
    ):
        k = shown[kind[shown] == sign]
        keep = k[thin_points(t[k], y[k], *cell, order=np.argsort(-sign * y[k], kind="stable"))]
        total = int(np.count_nonzero(kind[found] == sign))
        count = f"{total}" if keep.size == total else f"{total}, {keep.size} drawn"
        style: dict[str, Any] = {"ms": MARKER_SIZE, "mfc": "none", "mec": color, "mew": 1.1}
        ax.plot(t[keep], y[keep], ls="none", marker=marker, label=f"{label} ({count})", **style)


def _visible(y: np.ndarray, height: float) -> np.ndarray:
    """Which extrema (values in time order) swing to a neighbour by at least ``height``."""
    if y.size < 2 or not height > 0:
        return np.ones(y.size, dtype=bool)
    step = np.abs(np.diff(y))
    return np.maximum(np.concatenate(([0.0], step)), np.concatenate((step, [0.0]))) >= height


def _signal_panel(ax: Axes, view: _View, options: FigureOptions, size_px: tuple[float, float]):
    t, y = view["time"], view["value"]
    line(ax, t, y, color="C0", lw=1.0, label=without_unit(view.result.signal_name))
    if options.extrema:  # a marker's size in data units
        px = MARKER_SIZE * DPI / 72.0
        span_t = float(t[-1] - t[0]) if t.size > 1 else 0.0
        span_y = 1.1 * float(np.ptp(y)) if y.size else 0.0
        _mark_extrema(ax, view, (span_t * px / size_px[0], span_y * px / size_px[1]))
    ax.set_ylabel(signal_label(view.result.signal_name, view.unit))


def _index_panel(ax: Axes, view: _View) -> None:
    """``index_raw`` (thin, clipped when it dwarfs ``index``), ``index``, V_min and V_max."""
    cfg = view.result.config
    limited = max(float(view["index"].max(initial=0.0)), cfg.v_max)
    raw = float(view["index_raw"].max(initial=0.0))
    clipped = raw > 3.0 * limited
    t = view["time"]
    raw_label = "index_raw (clipped)" if clipped else "index_raw"
    line(ax, t, view["index_raw"], color="0.45", lw=0.7, label=raw_label)
    line(ax, t, view["index"], color="C1", lw=2.2, label="index")
    ax.axhline(cfg.v_min, color="k", ls="--", lw=1.0, label=f"V_min = {cfg.v_min:g}")
    ax.axhline(cfg.v_max, color="k", ls="-.", lw=1.0, label=f"V_max = {cfg.v_max:g}")
    ax.set_ylim(0.0, 1.3 * (limited if clipped else max(limited, raw)))
    ax.set_ylabel(f"index ({index_unit(view.unit)})")


def _eta_panel(ax: Axes, view: _View) -> None:
    eta_min = view.result.config.eta_min
    line(ax, view["time"], view["eta"], color="C4", lw=1.8, label="η")
    ax.axhline(eta_min, color="k", ls=":", lw=1.0, label=f"η_min = {eta_min:g}")
    ax.set_ylim(0.0, 1.05)
    ax.set_ylabel(ETA_LABEL)


def _parameters(result: ObserverResult) -> str:
    cfg = result.config

    def rate(value: float | None) -> str:
        return "off" if value is None else f"{value:g}{_LIMIT_UNITS[cfg.limit_unit]}"

    return (
        f"T_w = {cfg.wide_window:g} s, T_n = {cfg.narrow_window:g} s, λ = {cfg.scale:g}, "
        f"L_r = {rate(cfg.rise_limit)}, L_f = {rate(cfg.fall_limit)}"
    )


def _default_title(results: Sequence[ObserverResult]) -> str:
    names = ", ".join(without_unit(r.signal_name) for r in results)
    params = {_parameters(r) for r in results}
    tail = f": {params.pop()}" if len(params) == 1 else " (parameters in each row's legend)"
    return f"Vibration observer on {names}{tail}"


def _draw(views: Sequence[_View], options: FigureOptions) -> tuple[Figure, list[Axes]]:
    """One run: three stacked panels; several: a row per run, a legend beside each row."""
    n = len(views)
    differ = len({_parameters(view.result) for view in views}) > 1
    if n == 1:
        fig, grid = new_figure(3, 1, sharex=True, height_ratios=HEIGHTS)
        rows = [list(grid[:, 0])]
        high = FIGSIZE[1] * DPI * 0.85 * HEIGHTS[0] / sum(HEIGHTS)
        size = (FIGSIZE[0] * DPI * DATA_WIDTH, high)
    else:
        fig, grid = new_figure(n, 3, figsize=(WIDE, 1.2 + ROW_HEIGHT * n), sharex=True)
        rows = [list(row) for row in grid]
        size = (WIDE * DPI * DATA_WIDTH / 3.0, ROW_HEIGHT * DPI * 0.7)
    for row, view in zip(rows, views):
        _signal_panel(row[0], view, options, size)
        _index_panel(row[1], view)
        _eta_panel(row[2], view)
        spans = true_spans(view["time"], view["eta"] < 1.0)
        for ax in row:
            shade_spans(ax, spans, label=SHADE_LABEL, min_width=view.result.sample_period)
        if n == 1:
            for ax in row:
                legend_outside(ax)
        else:  # what the title leaves to the rows: their parameters
            if differ:
                row[2].plot(
                    [], [], ls="none", label=_parameters(view.result).replace(", L_r", "\nL_r")
                )
            legend_outside(row[2], unique_handles(row))
    if n > 1:
        for ax, heading in zip(rows[0], ("signal", "vibration index", "control ratio")):
            ax.set_title(heading, fontsize="medium")
    return fig, [ax for row in rows for ax in row]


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
    """Draw observer runs: the signal with its extrema (beyond :data:`MAX_MARKERS` in view,
    none), the index with ``V_min`` and ``V_max``, and ``eta``, on one time axis, the time
    ``eta < 1`` shaded; save it to ``path`` (PNG, PDF, SVG by suffix) atomically if given.

    ``result`` is one run or several (a row each); ``signal_unit`` one unit or one per run
    (by default :func:`result_unit`'s); ``title`` by default the signals and parameters.
    ConfigError for no result, units not one per result, or an ``options`` stretch with
    fewer than two samples of a run; InputError if ``path`` exists (unless ``overwrite``).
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
    views = [
        _View(r, result_unit(r, u), options.window(r.time, name=without_unit(r.signal_name)))
        for r, u in zip(results, given)
    ]
    fig, axes = _draw(views, options)
    timed = [r for r in results if len(r)]
    first = min((float(r.time[0]) for r in timed), default=0.0)
    duration = max((float(r.time[-1]) - first for r in timed), default=0.0)
    if duration > 0:
        axes[-1].set_xlim(*options.limits(duration, first))
    for ax in axes:
        ax.grid(True, lw=0.4, alpha=0.5)
    for ax in axes[-3:] if len(views) > 1 else axes[-1:]:
        ax.set_xlabel(time_label())
    fig.suptitle(_default_title(results) if title is None else title, fontsize="medium")
    if path is not None:
        save_figure(fig, path, overwrite=overwrite, file_format=file_format)
    return fig
