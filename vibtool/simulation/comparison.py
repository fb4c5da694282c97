"""A scenario with and without the controller, on the same noise, and both runs' metrics."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .metrics import RunMetrics, run_metrics
from .timeline import SimulationRun

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["Comparison"]


@dataclass(frozen=True)
class Comparison:
    """A scenario run with the controller and without it (``eta`` held at 1).

    Attributes
    ----------
    scenario : str
        What the person did.
    uncontrolled : SimulationRun
        The run with ``eta`` held at 1.
    controlled : SimulationRun or None
        The run with the controller; None when only the other was asked for.
    reference : SimulationRun or None
        The run with ``eta`` held at 0, for ``profile`` (the third curve of
        Figs. 9 and 10: high ``m, c`` or the second controller throughout).
    uncontrolled_metrics, controlled_metrics : RunMetrics
        Computed on construction (``controlled_metrics`` None without that run).
    """

    scenario: str
    uncontrolled: SimulationRun
    controlled: SimulationRun | None
    reference: SimulationRun | None = None
    uncontrolled_metrics: RunMetrics = field(init=False)
    controlled_metrics: RunMetrics | None = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "uncontrolled_metrics", run_metrics(self.uncontrolled))
        metrics = None if self.controlled is None else run_metrics(self.controlled)
        object.__setattr__(self, "controlled_metrics", metrics)

    @property
    def timeline_run(self) -> SimulationRun:
        """The run whose timeline is written: with the controller, if there is one."""
        return self.controlled if self.controlled is not None else self.uncontrolled

    def to_dict(self) -> dict[str, Any]:
        """Both runs' metrics, JSON-ready."""
        with_ = None if self.controlled_metrics is None else self.controlled_metrics.to_dict()
        data = {
            "scenario": self.scenario,
            "without_controller": self.uncontrolled_metrics.to_dict(),
            "with_controller": with_,
        }
        if self.reference is not None:
            data["eta_held_at_0"] = run_metrics(self.reference).to_dict()
        return data

    def plot(self, path: str | Path | None = None, *, overwrite: bool = False) -> Figure:
        """Draw both runs side by side; see :func:`vibtool.simulation.plot.plot_comparison`."""
        from .plot import plot_comparison

        return plot_comparison(self, path, overwrite=overwrite)
