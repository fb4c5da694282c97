"""What every vibtool figure shares: the canvas, long lines, shaded spans, legends, unit labels.

The observer's figure (:mod:`.plotting`), the tuning's, the simulation's and the
baselines' figures are drawn from these pieces, so that they read alike: units
on every axis (:func:`signal_label`, :func:`index_unit`, :data:`ETA_LABEL`),
the time the controller acts shaded over every panel (:func:`shade_spans`),
legends beside the axes rather than over the data (:func:`legend_outside`),
markers thinned where they would pile up (:func:`thin_points`).

Matplotlib is imported inside the functions, and only its object API is used (a
:class:`~matplotlib.figure.Figure` on an Agg canvas, no ``pyplot``).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..series.units import unit_of_column

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "DPI",
    "ETA_LABEL",
    "FIGSIZE",
    "SHADE_ALPHA",
    "SHADE_COLOR",
    "envelope_indices",
    "index_unit",
    "legend_outside",
    "line",
    "new_figure",
    "plain_name",
    "shade_spans",
    "signal_label",
    "squared",
    "thin_points",
    "time_label",
    "true_spans",
]

#: Size (inches) and resolution of vibtool's figures, shared by every plotting module.
FIGSIZE = (10.0, 7.5)
DPI = 110
#: Lines longer than this many points are drawn as a min/max envelope.
ENVELOPE_BUCKETS = 2000
#: Shading of the time the controller acts (``eta < 1``), over every panel.
SHADE_COLOR = "#9467bd"
SHADE_ALPHA = 0.13
#: The control ratio is a ratio of gains: it has no unit, and the label says so.
ETA_LABEL = "η (dimensionless)"

_UNIT_SUFFIX = re.compile(r"\s*[\(\[][^()\[\]]*[\)\]]\s*$")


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


def new_figure(
    rows: int, cols: int = 1, *, figsize: tuple[float, float] = FIGSIZE, **grid: Any
) -> tuple[Figure, np.ndarray]:
    """A figure on an Agg canvas with a grid of panels (constrained layout).

    Parameters
    ----------
    rows, cols : int
        The grid.
    figsize : tuple of float
        Inches; the figure has ``figsize × DPI`` pixels.
    **grid
        Passed to :meth:`~matplotlib.figure.Figure.subplots` (``sharex``, ``height_ratios``, ...).

    Returns
    -------
    (Figure, ndarray of Axes)
        The panels as a ``rows × cols`` array.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, squeeze=False, **grid)
    return fig, axes


def line(ax: Axes, t: np.ndarray, y: np.ndarray, **style: Any) -> None:
    """Plot ``y`` against ``t``, through its min/max envelope when long (NaN left as gaps).

    Parameters
    ----------
    ax : Axes
    t, y : ndarray
        Times and values, of one length.
    **style
        Line properties (``color``, ``lw``, ``label``, ...).

    Returns
    -------
    None
    """
    k = envelope_indices(np.nan_to_num(y, nan=0.0))
    ax.plot(t[k], y[k], **style)


def true_spans(t: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The runs of samples where ``mask`` holds, as ``(first, last)`` times.

    The same spans the run's summary lists for ``eta < 1``: each from the
    time of its first sample to the time of its last.

    Parameters
    ----------
    t : ndarray
        Sample times.
    mask : ndarray of bool
        One per sample.

    Returns
    -------
    ndarray of shape (k, 2)
        ``[start, end]`` of each run, in time order.
    """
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
    """Shade ``spans`` over the full height of ``ax``.

    Parameters
    ----------
    ax : Axes
    spans : ndarray of shape (k, 2)
        ``[start, end]`` times, as :func:`true_spans` gives.
    label : str, optional
        The legend's entry for the shading (given once, however many spans).
    color : str
    alpha : float
    min_width : float
        Spans are drawn at least this wide (s), so that one of a single sample shows.

    Returns
    -------
    None
    """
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
    """A legend to the right of ``ax``, where it cannot hide data.

    Constrained layout makes room for it; panels of one column get the same
    width, so their time axes stay aligned.

    Parameters
    ----------
    ax : Axes
    handles : sequence of Artist, optional
        What to list; by default every labelled artist of ``ax``.
    ncols : int
    **style
        More :meth:`~matplotlib.axes.Axes.legend` options.

    Returns
    -------
    None
    """
    options: dict[str, Any] = {
        "loc": "upper left",
        "bbox_to_anchor": (1.01, 1.0),
        "borderaxespad": 0.0,
        "fontsize": "small",
        "frameon": False,
        "ncols": ncols,
    }
    options.update(style)
    if handles is None:
        ax.legend(**options)
    else:
        ax.legend(handles=list(handles), **options)


def thin_points(
    x: np.ndarray, y: np.ndarray, cell_x: float, cell_y: float, order: np.ndarray | None = None
) -> np.ndarray:
    """Which markers to draw so that none piles on another: one per cell of a grid.

    The plane is cut into cells of ``cell_x × cell_y`` (about one marker's
    size, in data units); in each occupied cell one marker is kept, the first
    in ``order``. On a plateau or a dense buzz, where hundreds of markers
    would cover one another, the figure shows the same marks without the
    pile; markers that stand apart are all kept.

    Parameters
    ----------
    x, y : ndarray
        The markers' positions.
    cell_x, cell_y : float
        The cell's size; a size that is not positive keeps every marker.
    order : ndarray of int, optional
        Preference (e.g. the most extreme first); by default time order.

    Returns
    -------
    ndarray of int
        Positions into ``x`` of the markers kept, in increasing order.
    """
    n = x.shape[0]
    if n == 0 or not (cell_x > 0 and cell_y > 0):
        return np.arange(n)
    order = np.arange(n) if order is None else np.asarray(order)
    cells = np.column_stack(
        (np.floor((x[order] - x.min()) / cell_x), np.floor((y[order] - y.min()) / cell_y))
    )
    _, first = np.unique(cells, axis=0, return_index=True)
    return np.sort(order[first])


def plain_name(name: str) -> str:
    """A column's name without the unit it states (``"Fx (N)"`` → ``"Fx"``).

    Parameters
    ----------
    name : str

    Returns
    -------
    str
        ``name`` unchanged when it states no unit.
    """
    if unit_of_column(name) is None:
        return name
    return _UNIT_SUFFIX.sub("", name) or name


def signal_label(name: str, unit: str | None) -> str:
    """The axis label of a signal: its name and unit, ``signal units`` when the log does not say.

    Parameters
    ----------
    name : str
        The signal's name; a unit in it (``Fx (N)``) is not repeated.
    unit : str or None

    Returns
    -------
    str
        E.g. ``"Fx (N)"``, ``"velocity (signal units)"``.
    """
    return f"{plain_name(name)} ({unit or 'signal units'})"


def index_unit(unit: str | None) -> str:
    """The vibration index's unit: the signal's per second (``V = λ Σ|Δy| / Δt``).

    Parameters
    ----------
    unit : str or None
        The signal's unit.

    Returns
    -------
    str
        ``"N/s"`` for ``"N"``, ``"m/s²"`` for ``"m/s"``, ``"N m/s"`` for
        ``"N m"``, ``"index units"`` when the signal's unit is unknown.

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
    """A unit squared, for power spectral densities (``N²``, ``(m/s)²``).

    Parameters
    ----------
    unit : str or None

    Returns
    -------
    str
        ``"(signal units)²"`` when the unit is unknown.
    """
    if not unit:
        return "(signal units)²"
    return f"{unit}²" if unit.isalnum() else f"({unit})²"


def time_label() -> str:
    """The time axis's label: the log's times, as its summary and timeline give them.

    Returns
    -------
    str
    """
    return "time (s)"
