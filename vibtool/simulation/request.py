"""What a ``simulate`` run is asked to do, and the checks of a request before it runs."""

from __future__ import annotations

import dataclasses
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ..errors import ConfigError, arg, number, quote
from ..observer.config import ObserverConfig, finite_number
from .names import PLANTS, SCENARIOS, STRATEGIES, unknown_choice
from .plants import Section5Plant


@dataclass(frozen=True)
class SimulationRequest:
    """Everything a ``simulate`` run needs.

    Checked on construction (numbers, names, combinations; a scenario of None is
    filled in), the duration against the memory budget when it runs.

    Attributes
    ----------
    plant : str
        One of :data:`~vibtool.simulation.names.PLANTS`: ``slider``, ``iad`` or
        ``section5`` (Fig. 7, scenario ``profile`` only).
    scenario : str or None
        One of :data:`~vibtool.simulation.names.SCENARIOS`; None: ``profile``
        for ``section5``, else ``stiff-hold`` (filled in on construction).
    strategy : str
        One of :data:`~vibtool.simulation.names.STRATEGIES`.
    config : ObserverConfig
        The observer's parameters.
    axis : str
        IAD axis, one of :data:`~vibtool.simulation.names.AXES`.
    duration : float or None
        Seconds; None: the scenario's default.
    seed : int
        Seed of the sensor noise and tremor.
    control : bool
        False: only the run without the controller.
    check : bool
        Also run stiff-hold and free-move and judge the tuning.
    plant_overrides, arm_overrides : mapping
        Plant and arm fields to change (None values are ignored).
    admittance_ratio : float
        High/low ratio of ``m`` and ``c`` for the admittance strategy.
    eta_delay : int
        Control periods between a sample and the step that applies its ``eta``
        (1: from the next sample, as over DDS in lock-step).
    """

    plant: str
    scenario: str | None
    strategy: str
    config: ObserverConfig
    axis: str = "y"
    duration: float | None = None
    seed: int = 0
    control: bool = True
    check: bool = False
    plant_overrides: Mapping[str, Any] = field(default_factory=dict)
    arm_overrides: Mapping[str, Any] = field(default_factory=dict)
    admittance_ratio: float = 10.0
    eta_delay: int = 0

    def __post_init__(self) -> None:
        if self.duration is not None:
            object.__setattr__(self, "duration", finite_number("duration", self.duration))
        for name in ("seed", "eta_delay"):  # numpy's seeds are >= 0
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
                raise ConfigError(f"{arg(name)} must be a whole number >= 0, was {quote(value)}")
        ratio = finite_number("admittance_ratio", self.admittance_ratio)
        if not ratio > 0:
            raise ConfigError(f"{arg('admittance_ratio')} must be > 0, was {number(ratio)}")
        object.__setattr__(self, "admittance_ratio", ratio)
        scenario = self.scenario
        if scenario is None:
            scenario = "profile" if self.plant == "section5" else "stiff-hold"
            object.__setattr__(self, "scenario", scenario)
        for what, value, valid in (
            ("plant", self.plant, PLANTS),
            ("scenario", scenario, SCENARIOS),
            ("strategy", self.strategy, STRATEGIES),
        ):
            if value not in valid:
                raise unknown_choice(what, value, valid)
        if self.plant == "section5" and scenario != "profile":
            raise ConfigError(
                f"plant 'section5' (Fig. 7) has no person in the loop; scenario "
                f"{scenario!r} needs plant slider or iad "
                f"(section5 runs scenario 'profile')"
            )
        if self.check and self.plant == "section5":
            raise ConfigError(
                "the check runs stiff-hold and free-move, which need plant slider or iad, "
                "not section5"
            )
        given = any(v is not None for v in self.arm_overrides.values())
        if given and scenario == "profile" and not self.check:
            raise ConfigError(
                "arm parameters do not apply to scenario 'profile': its force is "
                "the open-loop profile of Fig. 8, no arm holds the handle"
            )
        if self.check and not self.control:
            raise ConfigError(
                f"the check compares runs with and without the controller; drop {arg('control')}"
            )


def section5_plant(overrides: Mapping[str, Any]) -> Section5Plant:
    """The Fig. 7 plant with a request's plant overrides."""
    given = {k: v for k, v in overrides.items() if v is not None}
    known = [f.name for f in dataclasses.fields(Section5Plant)][:-1]  # not sample_period
    foreign = sorted(set(given) - set(known))
    if foreign:
        raise ConfigError(
            f"plant section5 takes no {', '.join(arg('plant.' + k) for k in foreign)}; it "
            f"takes {', '.join(arg('plant.' + k) for k in known)}"
        )
    return Section5Plant().replace(**given)
