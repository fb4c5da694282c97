"""The observer's timeline: a whole run (:class:`ObserverResult`) or a piece of a stream
(:class:`StreamChunk`, which carries the ``h`` samples before it to place its extrema)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .config import ObserverConfig
from .summary import Summary, SummaryBuilder
from .windows import WindowSizes

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

#: Columns of a timeline, in output order: s, signal units, index units, index units, -.
TIMELINE_COLUMNS = ("time", "value", "index_raw", "index", "eta")
#: Columns of the extrema: s, signal units, ``max`` or ``min``.
EXTREMA_COLUMNS = ("time", "value", "kind")


@dataclass(frozen=True)
class _Timeline:
    """What both timelines have, so writers and the summary take either."""

    time: np.ndarray
    value: np.ndarray
    index_raw: np.ndarray
    index: np.ndarray
    eta: np.ndarray
    kind: np.ndarray
    windows: WindowSizes

    def __len__(self) -> int:
        return int(self.time.shape[0])

    @property
    def sample_period(self) -> float:
        """``T_s`` (s) the windows were sized for."""
        return self.windows.sample_period

    def _extrema(self) -> tuple[np.ndarray, np.ndarray]:
        """Times and values of the placed extrema."""
        at = np.flatnonzero(self.kind)
        return self.time[at], self.value[at]

    @property
    def extrema_kind(self) -> np.ndarray:
        """Kinds of the extrema, in time order: 1 maximum, -1 minimum."""
        return self.kind[self.kind != 0]

    def columns(self) -> dict[str, np.ndarray]:
        """The timeline's columns :data:`TIMELINE_COLUMNS`, in output order."""
        return {name: getattr(self, name) for name in TIMELINE_COLUMNS}

    def extrema_columns(self) -> dict[str, np.ndarray]:
        """The extrema as columns ``time,value,kind`` (kind ``max``/``min``), in time order."""
        time, value = self._extrema()
        return {"time": time, "value": value, "kind": np.where(self.extrema_kind > 0, "max", "min")}


@dataclass(frozen=True)
class ObserverResult(_Timeline):
    """The observer's timeline over a whole run, one entry per input sample.

    Like every timeline result: ``columns``, ``to_frame``, ``to_text``, ``plot``.

    Attributes
    ----------
    time, value : ndarray
        The input samples (s, signal units).
    index_raw : ndarray
        Eq. (6) before saturation and rate limiting (pairs inside the amplitude
        deadband ``config.min_amplitude``, if set, add 0).
    index : ndarray
        The index after saturation and the rate limiter: what drives ``eta``.
    eta : ndarray
        The control ratio (eqs. 12-13), in ``[eta_min, 1]``.
    kind : ndarray of int8
        1 where the sample is a maximum, -1 a minimum, 0 neither.
    windows : WindowSizes
    config : ObserverConfig
    signal_name : str
        The signal's name, for the summary and the figure.
    signal_unit : str or None
        Its unit where the log says it (``"N"``), for the figure and the caveats.
    """

    config: ObserverConfig = field(kw_only=True)
    signal_name: str = field(default="value", kw_only=True)
    signal_unit: str | None = field(default=None, kw_only=True)

    def to_frame(self) -> pd.DataFrame:
        """The timeline as a DataFrame with columns ``time,value,index_raw,index,eta``."""
        import pandas as pd

        return pd.DataFrame(self.columns())

    def summary(self, *, unit: str | None = None, source: str = "LOG") -> Summary:
        """Key figures of the run (peak index, extrema, spans of ``eta < 1``, caveats).

        ``unit`` (by default :attr:`signal_unit`) and ``source`` (the log) go into
        the caveats' advice.
        """
        builder = SummaryBuilder(
            self.signal_name,
            self.sample_period,
            self.config,
            unit=unit or self.signal_unit,
            source=source,
        )
        builder.add(
            self.time, self.index_raw, self.index, self.eta, self.extrema_kind, value=self.value
        )
        return builder.summary()

    def to_text(self) -> str:
        """The summary as the terminal shows it (``analyze`` on a terminal)."""
        return self.summary().to_text()

    def extrema_indices(self) -> np.ndarray:
        """Sample numbers of the detected extrema, in time order."""
        return np.flatnonzero(self.kind)

    def plot(self, path: str | Path | None = None, **kwargs: Any) -> Figure:
        """Draw the signal with extrema, the index with V_min/V_max, and eta.

        Delegates to :func:`vibtool.outputs.plotting.plot_result` (``path``:
        save there too; ``kwargs``: its options).
        """
        from ..outputs.plotting import plot_result

        return plot_result(self, path, **kwargs)


@dataclass(frozen=True)
class StreamChunk(_Timeline):
    """Consecutive timeline rows of a stream, and the extrema decided while computing them.

    What :meth:`vibtool.StreamingObserver.process` returns for a chunk. The
    columns are as in :class:`ObserverResult`, one per sample of the chunk, but
    ``kind[i]`` is the kind of the sample ``h`` (``windows.half_narrow``) samples
    before the i-th one: an extremum is known ``h`` samples after it happened.
    ``lead_time`` and ``lead_value`` are the last ``h`` samples before the chunk
    (fewer at the start of the stream), where the extrema decided early in it lie.
    """

    lead_time: np.ndarray = field(repr=False, kw_only=True)
    lead_value: np.ndarray = field(repr=False, kw_only=True)

    def _extrema(self) -> tuple[np.ndarray, np.ndarray]:
        at = np.flatnonzero(self.kind) + (self.lead_time.size - self.windows.half_narrow)
        time = np.concatenate((self.lead_time, self.time))
        return time[at], np.concatenate((self.lead_value, self.value))[at]
