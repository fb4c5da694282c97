"""The labelled cases ``compare`` judges the observers on: samples with calm and vibrating segments.

A case comes from a log with segments given by the user
(:func:`vibtool.baselines.compare.compare_log`) or from a closed-loop simulation
without the controller, labelled from its true velocity (:func:`scenario_case`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..observer.config import ObserverConfig
from ..series.segments import Segment

__all__ = ["COMPARE_SCENARIOS", "LabelledCase", "scenario_case"]

#: The simulated scenarios ``compare --scenario`` accepts.
COMPARE_SCENARIOS = ("free-move", "stiff-hold", "stiff-move")


@dataclass(frozen=True)
class LabelledCase:
    """Samples with segments of known behaviour.

    Attributes
    ----------
    name : str
    time : ndarray
        Sample times (s).
    signal : ndarray
        What the time-domain and spectral observers watch.
    force, velocity : ndarray or None
        The port's force and velocity for the passivity observer.
    calm, vibrating : tuple of Segment
        Segments in seconds from the first sample
        (:class:`vibtool.series.segments.Segment`).
    sample_period : float or None
        ``T_s`` (s) when known (a rate); None: the median step.
    signal_name : str
    notes : tuple of str
    """

    name: str
    time: np.ndarray
    signal: np.ndarray
    force: np.ndarray | None
    velocity: np.ndarray | None
    calm: tuple[Segment, ...]
    vibrating: tuple[Segment, ...]
    sample_period: float | None = None
    signal_name: str = "value"
    notes: tuple[str, ...] = ()

    @property
    def segments(self) -> tuple[Segment, ...]:
        """The calm segments, then the vibrating ones."""
        return (*self.calm, *self.vibrating)


def scenario_case(
    scenario: str,
    plant: str,
    config: ObserverConfig,
    *,
    seed: int = 0,
    duration: float | None = None,
    axis: str = "y",
) -> LabelledCase:
    """A closed-loop simulation without the controller, labelled from its true velocity.

    Vibrating from the simulation's vibration onset
    (:attr:`vibtool.simulation.metrics.RunMetrics.onset_s`) to the end; calm
    throughout if it never starts. The time-domain and spectral observers
    watch the measured velocity, the passivity observer the measured force
    and velocity at the handle.

    Parameters
    ----------
    scenario : str
        One of :data:`COMPARE_SCENARIOS`.
    plant : str
        The simulated plant (``slider``, ``iad``, ...).
    config : ObserverConfig
        The time-domain observer's parameters (the simulation runs it, with
        the controller off).
    seed : int
        Noise seed.
    duration : float, optional
        Seconds to simulate; by default the scenario's own length.
    axis : str
        The plant's axis.

    Returns
    -------
    LabelledCase

    Raises
    ------
    InputError
        For an unknown scenario.
    ConfigError
        For an unknown plant.
    """
    from ..simulation.engine import simulate_run
    from ..simulation.metrics import run_metrics
    from ..simulation.names import SAMPLE_PERIOD
    from ..simulation.request import SimulationRequest

    if scenario not in COMPARE_SCENARIOS:
        raise InputError(f"unknown scenario {scenario!r}; valid: {', '.join(COMPARE_SCENARIOS)}")
    request = SimulationRequest(
        plant=plant,
        scenario=scenario,
        strategy="gain",
        config=config,
        axis=axis,
        duration=duration,
        seed=seed,
        control=False,
    )
    run = simulate_run(request, scenario, controlled=False)
    t = run["time"]
    end = float(t[-1] - t[0])
    metrics = run_metrics(run)
    onset = metrics.onset_s
    # the true port (force and velocity without sensor delay or noise), as simulate reports it
    notes: tuple[str, ...] = (
        f"work by the human at the true handle port: {metrics.human_work_j:.4g} J",
    )
    calm: tuple[Segment, ...] = ()
    vibrating: tuple[Segment, ...] = ()
    if onset is None:
        calm = (Segment(0.0, end, "calm"),)
        notes += ("no vibration in this run: labelled calm throughout",)
    else:
        vibrating = (Segment(onset, end, "vibrating"),)
    return LabelledCase(
        name=f"{scenario} ({plant}, without controller, seed {seed})",
        time=t,
        signal=run["measured_velocity"],
        force=run["measured_force"],
        velocity=run["measured_velocity"],
        calm=calm,
        vibrating=vibrating,
        sample_period=SAMPLE_PERIOD,
        signal_name="measured_velocity",
        notes=notes,
    )
