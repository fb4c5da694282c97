"""Uniform sampling: jitter, gaps and resampling onto a uniform grid.

The observer assumes a uniform rate. A step further than
:data:`JITTER_TOLERANCE` ``T_s`` from the median step ``T_s`` is jitter, and
steps longer than :data:`GAP_FACTOR` ``T_s`` are gaps (samples missing): one
warning says so and points to ``resample``, which interpolates linearly onto
``t0 + k T_s`` (a grid no larger than :data:`~vibtool.series.bounds.MAX_SAMPLES`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import VibtoolWarning, arg
from ..observer.windows import sample_period
from .bounds import check_sample_count
from .cleaning import Samples
from .request import SignalRequest

__all__ = [
    "GAP_FACTOR",
    "JITTER_TOLERANCE",
    "Gaps",
    "check_timing",
    "jitter_message",
    "sample_rate",
]

#: A step further than this fraction of ``T_s`` from ``T_s`` counts as jitter.
JITTER_TOLERANCE = 0.05
#: A step longer than this many ``T_s`` is a gap (samples missing), named in the warning.
GAP_FACTOR = 1.5


@dataclass(frozen=True)
class Gaps:
    """Steps longer than :data:`GAP_FACTOR` ``T_s`` in a log, for the jitter warning.

    Attributes
    ----------
    count : int
        How many such steps.
    largest : float
        The longest step, in s.
    where, first : str
        Where the longest and the first gap end, e.g. ``"before row 40"``.
    """

    count: int
    largest: float
    where: str
    first: str


def sample_rate(t: np.ndarray) -> float | None:
    """The rate a log is analysed at: ``1 / T_s``, ``T_s`` the median step.

    The one definition ``analyze`` (its summary's rate) and ``topics`` share
    (:func:`~vibtool.observer.windows.sample_period`, whole hertz snapped alike).

    Parameters
    ----------
    t : ndarray
        Sample times (s), in order.

    Returns
    -------
    float or None
        None for fewer than 2 times or a median step that is not positive.
    """
    steps = np.diff(t)
    if steps.size == 0 or not float(np.median(steps)) > 0:
        return None
    return 1.0 / sample_period(t)


def _jitter(s: Samples) -> tuple[float, float, float, int]:
    """``(T_s, worst step, its |step - T_s|, index of the sample after that step)``."""
    ts = sample_period(s.t)
    steps = np.diff(s.t)
    deviation = np.abs(steps - ts)
    k = int(np.argmax(deviation))
    return ts, float(steps[k]), float(deviation[k]), k + 1


def _resample(s: Samples, ts: float, worst: float, source: str) -> str:
    """Interpolate linearly onto ``t0 + k T_s``; return the note.

    The grid's size is checked against the memory budget before it is made.
    """
    n_in = s.t.size
    # The tolerance keeps the last sample when (t_end - t0) / T_s is a whole
    # number give or take rounding.
    span = float(s.t[-1] - s.t[0])
    steps = span / ts + 1e-9
    check_sample_count(
        math.floor(steps) + 1.0 if math.isfinite(steps) else steps,
        what=(
            f"resampling {n_in} samples over {span:.6g} s onto a uniform grid at the median "
            f"step T_s = {ts:.6g} s"
        ),
        fix=(
            f"the longest step is {float(np.max(np.diff(s.t))):.6g} s: analyse the parts "
            f"before and after it apart, or run without {arg('resample', True)}"
        ),
        source=source,
    )
    count = int(math.floor(steps)) + 1
    # Interpolating in time since the first sample keeps one rounding, not two,
    # when t holds epoch seconds (~1.7e9 s, so 2.4e-7 s per ulp).
    offset = np.arange(count, dtype=np.float64) * ts
    s.y = np.interp(offset, s.t - s.t[0], s.y)
    s.t = s.t[0] + offset
    s.rows = np.full(count, -1)
    return (
        f"resampled {n_in} samples onto a uniform grid of {count} at {1 / ts:.6g} Hz "
        f"(T_s = {ts:.6g} s, the median step; the largest deviation was {worst:.3g} s)"
    )


def _gaps(s: Samples, ts: float) -> Gaps | None:
    """The steps longer than :data:`GAP_FACTOR` ``T_s``: how many, the largest, where."""
    steps = np.diff(s.t)
    long = np.flatnonzero(steps > GAP_FACTOR * ts)
    if not long.size:
        return None
    k = int(long[np.argmax(steps[long])])
    return Gaps(int(long.size), float(steps[k]), _place(s, k + 1), _place(s, int(long[0]) + 1))


def _place(s: Samples, k: int) -> str:
    """Where sample ``k`` is, by row and by time into the log (epoch times are unreadable)."""
    return f"before row {int(s.rows[k])} ({float(s.t[k] - s.t[0]):.6g} s in)"


def check_timing(s: Samples, request: SignalRequest, source: str) -> list[str]:
    """Resample ``s`` if ``request.resample``, else warn once if its steps are irregular.

    Parameters
    ----------
    s : Samples
        At least 2 samples with strictly increasing times; resampled in place.
    request : SignalRequest
        ``resample`` says what to do.
    source : str
        File name, for the warning.

    Returns
    -------
    list of str
        The note on resampling, if any.

    Raises
    ------
    DataError
        If the grid would hold more than :data:`~vibtool.series.bounds.MAX_SAMPLES`.

    Warns
    -----
    VibtoolWarning
        When a step is further than :data:`JITTER_TOLERANCE` ``T_s`` from ``T_s``
        and ``request.resample`` is false.
    """
    ts, step, worst, after = _jitter(s)
    if request.resample:
        return [_resample(s, ts, worst, source)]
    if worst > JITTER_TOLERANCE * ts:
        gaps = _gaps(s, ts)
        fix = f"pass {arg('resample', True)} to interpolate onto a uniform grid"
        # Attributed to signal_from_frame (which calls this through its finish).
        warnings.warn(
            jitter_message(source, _place(s, after), step, ts, fix, gaps=gaps),
            VibtoolWarning,
            stacklevel=3,
        )
    return []


def jitter_message(
    source: str, where: str, step: float, ts: float, fix: str, *, gaps: Gaps | None = None
) -> str:
    """The warning for a step further than ``JITTER_TOLERANCE`` from ``T_s`` (offline and stream).

    With ``gaps``, the warning says how many steps are longer than
    :data:`GAP_FACTOR` ``T_s``, the largest and where, instead of the worst step
    alone (which is then usually the largest gap).

    Parameters
    ----------
    source : str
        File name, or ``"stream"``.
    where : str
        Where the worst step ends, e.g. ``"before row 40 (0.39 s in)"``.
    step : float
        The worst step, in s.
    ts : float
        The sample period ``T_s`` (the median step), in s.
    fix : str
        What to do about it, the end of the message.
    gaps : Gaps, optional
        The gaps, if there are any.

    Returns
    -------
    str
    """
    if gaps is None:
        return (
            f"{source}: sample times are irregular: the step {where} is {step:.6g} s, "
            f"{100 * abs(step - ts) / ts:.3g}% off the sample period T_s = {ts:.6g} s (more "
            f"than {100 * JITTER_TOLERANCE:g}%); the observer assumes a uniform rate, so {fix}"
        )
    first = "" if gaps.count == 1 else f", the first {gaps.first}"
    other = "" if gaps.where == where else f"; the most irregular step is {step:.6g} s {where}"
    return (
        f"{source}: sample times are irregular: {gaps.count} "
        f"{'gap' if gaps.count == 1 else 'gaps'} (steps longer than {GAP_FACTOR:g} T_s, "
        f"T_s = {ts:.6g} s the median step): the largest is {gaps.largest:.6g} s "
        f"({gaps.largest / ts:.3g} T_s) {gaps.where}{first}{other}; the observer assumes a "
        f"uniform rate, so {fix}"
    )
