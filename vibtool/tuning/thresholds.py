"""V_min, V_max and the rate limits fitted to the chosen narrow window and deadband.

Table 1's ``V_min`` and ``V_max`` are kept where they respect the margins
(:data:`~vibtool.tuning.search.MARGIN` above the calm index, below the
vibrating one, :data:`~vibtool.tuning.search.MIN_RAMP` apart) and centred
between the calm and vibrating index otherwise; the rise limit follows
``V_max``; the saturation and fall limit follow the recovery time.
"""

from __future__ import annotations

import math
import sys

from ..errors import ConfigError, arg, number
from ..observer.config import ObserverConfig
from ..observer.rounding import significant
from .search import MARGIN, MIN_RAMP, Candidate

__all__ = ["RISE_WINDOWS", "fitted_config", "rate_limits", "recovery_limits", "thresholds"]

#: The rise limit lets the index reach V_max within this many wide windows.
RISE_WINDOWS = 0.25


def thresholds(cand: Candidate, table: ObserverConfig) -> tuple[float, float]:
    """V_min and V_max: Table 1's where they keep the margins, else centred between the data.

    Centred: ``V_max = MIN_RAMP V_min`` and both the same factor from the data,
    ``V_min / calm_high = vibrating_typical / V_max``, so another recording has
    as much room for louder calm noise as for weaker vibration.

    Parameters
    ----------
    cand : Candidate
        The index statistics of the chosen narrow window and deadband.
    table : ObserverConfig
        Table 1's parameters.

    Returns
    -------
    tuple of float
        ``(v_min, v_max)``, to three significant digits rounded away from the margin.
    """
    lowest_vmin = MARGIN * cand.calm_high
    highest_vmax = cand.vibrating_typical / MARGIN
    if lowest_vmin <= table.v_min and MIN_RAMP * table.v_min <= table.v_max <= highest_vmax:
        return table.v_min, table.v_max
    room = math.sqrt(cand.vibrating_typical / (MIN_RAMP * cand.calm_high))
    v_min = _round_sig(cand.calm_high * room, up=True)
    return v_min, _round_sig(MIN_RAMP * v_min, up=True)


def _round_sig(x: float, *, up: bool) -> float:
    """Three significant digits, rounded away from the side the margin protects."""
    if not x >= sys.float_info.min:  # zero, or subnormal: 10**e below would be 0
        return x
    e = math.floor(math.log10(x)) - 2
    q = 10.0**e
    return float(f"{(math.ceil(x / q) if up else math.floor(x / q)) * q:.3g}")


def rate_limits(table: ObserverConfig, v_max: float) -> tuple[float | None, float | None]:
    """``L_r, L_f``: Table 1's, in the index units of the fitted V_max, and fast enough.

    Table 1's limits are in the index units its thresholds assume, so they are
    scaled by ``v_max / V_max(Table 1)``; and ``L_r`` is raised, if need be, so
    the index can climb from 0 to ``v_max`` within :data:`RISE_WINDOWS` wide
    windows (Table 1's ``L_r = T_w lambda`` needs ``V_max / L_r = 1.5 / T_w =
    f_l / 2`` seconds: 10 s for a 20 Hz band). ``L_f`` keeps Table 1's ratio
    ``L_r / 20``.

    Parameters
    ----------
    table : ObserverConfig
        Table 1's parameters.
    v_max : float
        The fitted ``V_max``.

    Returns
    -------
    tuple
        ``(rise_limit, fall_limit)``; Table 1's (None: off) when they need no change.
    """
    if table.rise_limit is None or table.fall_limit is None:
        return table.rise_limit, table.fall_limit
    rise = table.rise_limit * v_max / table.v_max
    rise = max(rise, v_max / (RISE_WINDOWS * table.wide_window))
    if math.isclose(rise, table.rise_limit, rel_tol=1e-12):
        return table.rise_limit, table.fall_limit
    rise = _round_sig(rise, up=True)
    return rise, rise * table.fall_limit / table.rise_limit


def recovery_limits(v_min: float, v_max: float, recovery: float) -> tuple[float, float]:
    """``V_sat`` and ``L_f`` that bring the index from ``V_sat`` back to ``V_min`` in ``recovery``.

    ``V_sat = V_max + (V_max - V_min)``: the index can go one ramp beyond full
    suppression, so a strong vibration holds ``eta = eta_min`` through short
    dips, but no further, so that it comes back within ``recovery`` seconds once
    the raw index has fallen to ``V_min``: ``L_f = (V_sat - V_min) / recovery``.

    Parameters
    ----------
    v_min, v_max : float
        The fitted thresholds.
    recovery : float
        Seconds from the raw index at ``V_min`` to ``eta`` back at 1, at most.

    Returns
    -------
    tuple of float
        ``(saturation, fall_limit)``, to six significant digits.
    """
    saturation = significant(2.0 * v_max - v_min)
    return saturation, significant((saturation - v_min) / recovery)


#: The index's calm and vibrating figures a tuning is fitted to lie within these, or the
#: thresholds and limits made from them underflow or overflow a double.
INDEX_RANGE = (1e-100, 1e100)


def _check_index_scale(cand: Candidate, table: ObserverConfig) -> None:
    """Refuse a scale that puts the log's index where no tuning can be fitted."""
    low, high = cand.calm_high, cand.vibrating_typical
    if 0 < low < INDEX_RANGE[0] or not INDEX_RANGE[0] <= high <= INDEX_RANGE[1]:
        raise ConfigError(
            f"with {arg('scale', table.scale)} this log's index is {number(low)} when calm "
            f"and {number(high)} when vibrating, beyond what a tuning can hold "
            f"({number(INDEX_RANGE[0])} to {number(INDEX_RANGE[1])}); leave out "
            f"{arg('scale')} (Table 1's) or give one nearer 1"
        )


def fitted_config(
    cand: Candidate,
    table: ObserverConfig,
    sample_period: float,
    *,
    keep_narrow: bool,
    recovery: float,
) -> ObserverConfig:
    """Table 1's parameters with the chosen narrow window, deadband, thresholds and limits.

    Parameters
    ----------
    cand : Candidate
        The chosen narrow window and deadband, with their index statistics.
    table : ObserverConfig
        Table 1's parameters.
    sample_period : float
        ``T_s`` (s): ``cand``'s narrow window is ``2 h T_s``.
    keep_narrow : bool
        Keep Table 1's narrow window (``cand`` has its ``h``) rather than ``2 h T_s``.
    recovery : float
        Seconds the index may take from ``V_sat`` to ``V_min``
        (:func:`recovery_limits` sets the saturation and the fall limit).

    Returns
    -------
    ObserverConfig
        Every value to six significant digits, so the file written and the
        parameters judged are the same.
    """
    _check_index_scale(cand, table)
    v_min, v_max = thresholds(cand, table)
    rise, _ = rate_limits(table, v_max)
    saturation, fall = recovery_limits(v_min, v_max, recovery)
    narrow = table.narrow_window if keep_narrow else 2 * cand.half_narrow * sample_period
    return table.replace(
        wide_window=significant(table.wide_window),
        narrow_window=significant(narrow),
        rise_limit=None if rise is None else significant(rise),
        fall_limit=fall,
        saturation=saturation,
        v_min=v_min,
        v_max=v_max,
        min_amplitude=cand.min_amplitude,
    )
