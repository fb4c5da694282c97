"""Figures of a simulation in the paper's style (Figs. 9-10, 14-16, 18-19): without and with."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from ..errors import number
from ..outputs.plotting import (
    ETA_LABEL,
    SHADE_LABEL,
    index_unit,
    legend_outside,
    line,
    new_figure,
    shade_spans,
    time_label,
    true_spans,
    unique_handles,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .report import Comparison
    from .run import SimulationRun

FIGSIZE = (12.0, 7.5)
#: The observer of a simulation watches the velocity.
VELOCITY_UNIT = "m/s"


def _line(ax: Axes, run: SimulationRun, name: str, **style) -> None:
    line(ax, run["time"], run[name], **style)


def _velocity_panel(ax: Axes, run: SimulationRun, reference: SimulationRun | None) -> None:
    curves = [
        (run, "velocity", "#1f77b4", "-", "velocity"),
        (run, "desired_velocity", "#d62728", "--", "desired velocity"),
    ]
    if reference is not None:  # Figs. 9-10's third curve: the strategy's far end throughout
        curves.append((reference, "velocity", "#2ca02c", "-.", "velocity, η held at 0"))
    for source, name, color, ls, label in curves:
        _line(ax, source, name, color=color, lw=1.0, ls=ls, label=label)
    ax.set_ylabel(f"velocity ({VELOCITY_UNIT})")


def _index_panel(ax: Axes, run: SimulationRun, top: float) -> None:
    cfg = run.config
    _line(ax, run, "index", color="#ff7f0e", lw=1.8, label="index")
    ax.axhline(cfg.v_min, color="k", ls="--", lw=1.0, label=f"V_min = {number(cfg.v_min)}")
    ax.axhline(cfg.v_max, color="k", ls="-.", lw=1.0, label=f"V_max = {number(cfg.v_max)}")
    ax.set_ylim(0.0, top)
    ax.set_ylabel(f"index ({index_unit(VELOCITY_UNIT)})")


def _eta_panel(ax: Axes, run: SimulationRun) -> None:
    _line(ax, run, "eta", color="#9467bd", lw=1.8, label="control ratio η")
    ax.set_ylim(0.0, 1.05)
    ax.set_ylabel(ETA_LABEL)
    ax.set_xlabel(time_label())


def _shade(axes: Sequence[Axes], run: SimulationRun) -> None:
    t = run["time"]
    spans = true_spans(t, run["eta"] < 1.0)
    step = float(t[1] - t[0]) if t.size > 1 else 0.0
    for ax in axes:
        shade_spans(ax, spans, label=SHADE_LABEL, min_width=step)


def _column_title(run: SimulationRun) -> str:
    if not run.controlled:
        return "without vibration controller (η = 1)"
    return f"with vibration controller ({run.strategy} strategy)"


def plot_comparison(comparison: Comparison) -> Figure:
    """A scenario without (left) and with (right) the controller."""
    runs = [r for r in (comparison.uncontrolled, comparison.controlled) if r is not None]
    fig, axes = new_figure(
        3, len(runs), figsize=FIGSIZE, sharex=True, sharey="row", height_ratios=(1.3, 1.0, 0.8)
    )
    top = 1.3 * max(max(float(r["index"].max()) for r in runs), runs[0].config.v_max)
    for col, run in enumerate(runs):
        reference = comparison.reference if run.controlled else None
        _velocity_panel(axes[0, col], run, reference)
        _index_panel(axes[1, col], run, top)
        _eta_panel(axes[2, col], run)
        _shade(list(axes[:, col]), run)
        axes[0, col].set_title(_column_title(run), fontsize="medium")
        axes[2, col].set_xlim(float(run["time"][0]), float(run["time"][-1]))
    for row in axes:  # the columns' styles are the same: one legend per row, beside the last
        legend_outside(row[-1], unique_handles(row))
    for ax in axes.flat:
        ax.grid(True, lw=0.4, alpha=0.5)
    fig.suptitle(_default_title(runs[0]), fontsize="medium")
    return fig


def _default_title(run: SimulationRun) -> str:
    cfg = run.config
    return (
        f"vibtool simulate: plant {run.plant}, scenario {run.scenario}; observer on the "
        f"measured velocity, T_w = {number(cfg.wide_window)} s, T_n = {number(cfg.narrow_window)} s, "
        f"λ = {number(cfg.scale)}"
    )
