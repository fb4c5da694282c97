"""One simulated run as a result: its timeline (one row per control period) and origin."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..observer.config import ObserverConfig

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["TIMELINE_COLUMNS", "SimulationRun"]

#: Timeline columns: s, N, N, m/s, m/s, m/s, m, N, index units, index units, -.
TIMELINE_COLUMNS = (
    "time",
    "force",
    "measured_force",
    "desired_velocity",
    "velocity",
    "measured_velocity",
    "position",
    "actuator_force",
    "index_raw",
    "index",
    "eta",
)


@dataclass(frozen=True)
class SimulationRun:
    """One simulated run: a timeline and what produced it.

    Attributes
    ----------
    plant : str
        ``slider``, ``iad-x``, ``iad-y`` or ``section5``.
    scenario, strategy : str
        What the person did and what ``eta`` adapted.
    controlled : bool
        Whether the observer's ``eta`` was applied.
    config : ObserverConfig
        The observer's parameters.
    columns : mapping of str to numpy.ndarray
        :data:`TIMELINE_COLUMNS`, one value per 2 ms step (SI: s, N, m/s, m;
        index units; ``eta`` dimensionless, the ratio applied, 1 throughout when
        ``controlled`` is false while ``index`` still shows what the observer
        saw).
    held_eta : float or None
        The ratio applied without the controller (None with it).
    """

    plant: str
    scenario: str
    strategy: str
    controlled: bool
    config: ObserverConfig
    columns: Mapping[str, np.ndarray]
    held_eta: float | None = 1.0

    def __len__(self) -> int:
        return int(self.columns["time"].shape[0])

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def to_frame(self) -> pd.DataFrame:
        """The timeline as a DataFrame with :data:`TIMELINE_COLUMNS`."""
        import pandas as pd

        return pd.DataFrame({name: self.columns[name] for name in TIMELINE_COLUMNS})
