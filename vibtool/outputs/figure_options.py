"""How a timeline figure is drawn: extrema markers on or off, and the stretch of time it shows.

:class:`FigureOptions` is validated on construction, as every configuration of
vibtool is; :meth:`FigureOptions.window` finds the samples a figure draws. Times
are the log's, as its summary, timeline and ``T0:T1`` segments give them (the
time model of :mod:`vibtool.series.clock`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError, arg, number

__all__ = ["FigureOptions", "Window"]


@dataclass(frozen=True)
class Window:
    """The samples a figure draws of one timeline.

    Attributes
    ----------
    inner : slice
        The samples inside the shown stretch (extrema are counted and marked there).
    drawn : slice
        ``inner`` and one sample more on each side, so that lines reach the axes' edges.
    """

    inner: slice
    drawn: slice


@dataclass(frozen=True)
class FigureOptions:
    """How to draw a timeline figure.

    Attributes
    ----------
    extrema : bool
        Mark the detected maxima and minima (thinned where markers would
        pile up on one another).
    start, end : float or None
        The stretch to show, in the log's times (s); None: from the first / to
        the last sample.

    Raises
    ------
    ConfigError
        If ``start`` or ``end`` is not finite, or ``start`` is not before ``end``.
    """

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

    @property
    def zoomed(self) -> bool:
        """Whether a stretch was asked for."""
        return self.start is not None or self.end is not None

    def limits(self, duration: float, first: float = 0.0) -> tuple[float, float]:
        """The time axis's limits (s) for a log of ``duration`` s from ``first``.

        Parameters
        ----------
        duration : float
            Seconds from the first to the last sample.
        first : float
            The first sample's time.

        Returns
        -------
        (float, float)
            ``start`` (or the first sample) and ``end`` (or the last), never past the log.
        """
        last = first + duration
        return (
            first if self.start is None else self.start,
            last if self.end is None else min(last, self.end),
        )

    def window(self, time: np.ndarray, origin: float = 0.0, name: str = "the signal") -> Window:
        """The samples of ``time`` that the figure draws.

        Parameters
        ----------
        time : ndarray
            The timeline's sample times (s), increasing.
        origin : float
            The time ``start`` and ``end`` count from (0: they are the log's times).
        name : str
            The signal's name, for the error.

        Returns
        -------
        Window

        Raises
        ------
        ConfigError
            If fewer than two samples lie between ``start`` and ``end``.
        """
        n = time.shape[0]
        if not self.zoomed:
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
            asked = " and ".join(arg(k, v) for k, v in given)
            count = max(i1 - i0, 0)
            raise ConfigError(
                f"{asked} leave{'s' if len(given) == 1 else ''} "
                f"{'no samples' if count == 0 else '1 sample'} of {name} to draw (at least 2 "
                f"are needed); it runs {runs}"
            )
        return Window(slice(i0, i1), slice(max(i0 - 1, 0), min(i1 + 1, n)))
