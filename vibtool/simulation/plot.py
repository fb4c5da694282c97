"""Figures of a simulation, in the paper's style (Figs. 9-10, 14-16, 18-19).

Two columns, without and with the vibration controller, over three panels
sharing the time axis: measured velocity (solid blue) against desired velocity
(dashed red), the vibration index with ``V_min`` and ``V_max``, and the control
ratio ``eta``. Matplotlib's object-oriented API only (no ``pyplot``), as in
:mod:`vibtool.outputs.plotting`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ..outputs.plotting import envelope_indices, save_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .comparison import Comparison
    from .timeline import SimulationRun

__all__ = ["plot_comparison"]

FIGSIZE = (12.0, 7.5)
DPI = 110
MEASURED_COLOR = "#1f77b4"
DESIRED_COLOR = "#d62728"
INDEX_COLOR = "#ff7f0e"
ETA_COLOR = "#9467bd"
REFERENCE_COLOR = "#2ca02c"


def _line(ax: Axes, run: SimulationRun, name: str, **style) -> None:
    """Plot a column against time, through its min/max envelope when long."""
    y = run[name]
    k = envelope_indices(y)
    ax.plot(run["time"][k], y[k], **style)


def _velocity_panel(ax: Axes, run: SimulationRun, reference: SimulationRun | None) -> None:
    _line(ax, run, "velocity", color=MEASURED_COLOR, lw=1.0, label="velocity")
    _line(
        ax, run, "desired_velocity", color=DESIRED_COLOR, lw=1.0, ls="--", label="desired velocity"
    )
    if reference is not None:  # Figs. 9-10's third curve: the strategy's far end throughout
        _line(
            ax,
            reference,
            "velocity",
            color=REFERENCE_COLOR,
            lw=1.0,
            ls="-.",
            label="velocity, η held at 0",
        )
    ax.set_ylabel("velocity (m/s)")
    ax.legend(loc="upper right", fontsize="small", framealpha=0.85)


def _index_panel(ax: Axes, run: SimulationRun, top: float) -> None:
    cfg = run.config
    _line(ax, run, "index", color=INDEX_COLOR, lw=1.8, label="index")
    ax.axhline(cfg.v_min, color="k", ls="--", lw=1.0, label=f"V_min = {cfg.v_min:g}")
    ax.axhline(cfg.v_max, color="k", ls="-.", lw=1.0, label=f"V_max = {cfg.v_max:g}")
    ax.set_ylim(0.0, top)
    ax.set_ylabel("index (-)")
    ax.legend(loc="upper right", fontsize="small", framealpha=0.85)


def _eta_panel(ax: Axes, run: SimulationRun) -> None:
    _line(ax, run, "eta", color=ETA_COLOR, lw=1.8, label="control ratio η")
    ax.set_ylim(0.0, 1.05)
    ax.set_ylabel("η (-)")
    ax.set_xlabel("time (s)")
    ax.legend(loc="lower right", fontsize="small", framealpha=0.85)


def _column_title(run: SimulationRun) -> str:
    if not run.controlled:
        return "without vibration controller (η = 1)"
    return f"with vibration controller ({run.strategy} strategy)"


def plot_comparison(
    comparison: Comparison,
    path: str | Path | None = None,
    *,
    overwrite: bool = False,
    title: str | None = None,
) -> Figure:
    """Draw a scenario without (left) and with (right) the controller.

    Parameters
    ----------
    comparison : Comparison
        The two runs; with only the run without the controller, one column.
    path : str or Path, optional
        PNG, PDF or SVG by suffix, written atomically (whole or not at all).
    overwrite : bool
        Replace ``path`` if it exists.
    title : str, optional
        Figure title; by default plant, scenario and observer parameters.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    InputError
        If ``path`` has an unknown suffix, exists (without ``overwrite``) or
        cannot be written.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    runs = [r for r in (comparison.uncontrolled, comparison.controlled) if r is not None]
    fig = Figure(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(
        3, len(runs), sharex=True, sharey="row", squeeze=False, height_ratios=(1.3, 1.0, 0.8)
    )
    top = 1.3 * max(max(float(r["index"].max()) for r in runs), runs[0].config.v_max)
    for col, run in enumerate(runs):
        reference = comparison.reference if run.controlled else None
        _velocity_panel(axes[0, col], run, reference)
        _index_panel(axes[1, col], run, top)
        _eta_panel(axes[2, col], run)
        axes[0, col].set_title(_column_title(run), fontsize="medium")
        axes[2, col].set_xlim(float(run["time"][0]), float(run["time"][-1]))
    for ax in axes.flat:
        ax.grid(True, lw=0.4, alpha=0.5)
    fig.suptitle(title or _default_title(runs[0]), fontsize="medium")
    if path is not None:
        save_figure(fig, path, overwrite=overwrite)
    return fig


def _default_title(run: SimulationRun) -> str:
    cfg = run.config
    return (
        f"vibtool simulate: plant {run.plant}, scenario {run.scenario}; observer on the "
        f"measured velocity, T_w = {cfg.wide_window:g} s, T_n = {cfg.narrow_window:g} s, "
        f"λ = {cfg.scale:g}"
    )
