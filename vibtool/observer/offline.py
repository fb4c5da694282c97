"""The offline vibration observer: whole arrays in, an :class:`ObserverResult` out.

This is the paper's observer (section 3, eqs. 4-6) followed by saturation, the
rate limiter and the control ratio (eqs. 12-13), computed in one O(N) pass of
the C kernel (:mod:`vibtool.observer.kernel`).
:class:`vibtool.observer.streaming.StreamingObserver` gives bit-identical
results one sample or one chunk at a time. Also here: the input contract both
check (:func:`check_samples`), the kernel's limits for a config
(:func:`kernel_limits`) and the window sizes it is given (:func:`kernel_windows`:
sized to the log when a window is longer, and held to the memory budget). The
result types are in :mod:`vibtool.observer.timeline`
(``ObserverResult`` is re-exported here, where it has always been imported from).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import DataError, arg, number
from .budget import check_budget
from .config import ObserverConfig
from .kernel import new_state, run, state_bytes
from .timeline import EXTREMA_COLUMNS, TIMELINE_COLUMNS, ObserverResult, extrema_columns
from .visibility import check_rate
from .windows import WindowSizes, count_text, window_sizes
from .windows import sample_period as median_period

# Re-exported: imported from here by the analysis pipeline and older code.
__all__ = [
    "EXTREMA_COLUMNS",
    "TIMELINE_COLUMNS",
    "ObserverResult",
    "extrema_columns",
    "check_samples",
    "control_ratio",
    "kernel_limits",
    "kernel_params",
    "kernel_windows",
    "observe",
]


def control_ratio(
    index: np.ndarray | float, v_min: float, v_max: float, eta_min: float
) -> np.ndarray | float:
    """Return the control ratio ``eta`` for index values (eqs. 12-13).

    ``eta' = 1`` at or below ``v_min``, 0 at or above ``v_max``, linear between;
    ``eta = max(eta', eta_min)``.

    Parameters
    ----------
    index : ndarray or float
        Index values (index units).
    v_min, v_max : float
        ``V_min`` and ``V_max`` (index units).
    eta_min : float
        The smallest control ratio.

    Returns
    -------
    ndarray or float
        ``eta``, of the shape of ``index`` (a float for a scalar).
    """
    v = np.asarray(index, dtype=np.float64)
    ramp = (v_max - v) / (v_max - v_min)
    eta = np.where(v <= v_min, 1.0, np.where(v >= v_max, 0.0, ramp))
    eta = np.maximum(eta, eta_min)
    return eta if eta.ndim else float(eta)


def kernel_limits(config: ObserverConfig, sample_period: float) -> tuple[float, float, float]:
    """``(saturation, rise_step, fall_step)`` for the kernel; ``inf`` means off.

    Steps are the largest change of the index in one sample: ``L T_s`` (``per-second``
    and ``relative``, whose kernel multiplies them by the index), ``L`` (``per-sample``),
    ``(L lambda) T_s`` (``scaled``: the same steps as ``per-second`` limits of ``L lambda``).

    Parameters
    ----------
    config : ObserverConfig
        Its ``saturation``, ``rise_limit``, ``fall_limit`` (None: off) and ``limit_unit``.
    sample_period : float
        ``T_s`` (s).

    Returns
    -------
    tuple of float
        ``(V_sat, rise_step, fall_step)``, each ``inf`` when off.
    """

    def step(limit: float | None) -> float:
        if limit is None:
            return math.inf
        if config.limit_unit == "per-sample":
            return limit
        if config.limit_unit == "scaled":
            limit = limit * config.scale
        return limit * sample_period

    sat = math.inf if config.saturation is None else config.saturation
    return sat, step(config.rise_limit), step(config.fall_limit)


def kernel_params(config: ObserverConfig, sample_period: float) -> tuple[float, ...]:
    """The kernel's nine parameters for ``config`` at ``T_s = sample_period``.

    Parameters
    ----------
    config : ObserverConfig
        The observer's parameters.
    sample_period : float
        ``T_s`` (s).

    Returns
    -------
    tuple of float
        ``scale, saturation, rise_step, fall_step, v_min, v_max, eta_min, min_amp,
        relative`` (:func:`kernel_limits` for the middle three; ``relative`` 1.0 or 0.0).
    """
    return (
        config.scale,
        *kernel_limits(config, sample_period),
        config.v_min,
        config.v_max,
        config.eta_min,
        config.min_amplitude,
        1.0 if config.limit_unit == "relative" else 0.0,
    )


def kernel_windows(windows: WindowSizes, samples: int | None = None) -> tuple[int, int]:
    """``(h, w)`` to size the kernel with: capped at the log's length, within the budget.

    With the log's length known, ``h`` is capped at ``ceil(samples / 2)`` and
    ``w`` at ``samples``, which changes no result: a narrow window of more than
    ``samples`` samples decides no extremum either way, and a wide window of
    ``samples`` already holds every pair. So a window longer than the log
    allocates nothing of its own length. Without it (a stream), the windows are
    what the state must hold.

    Parameters
    ----------
    windows : WindowSizes
        The windows in samples.
    samples : int, optional
        How many samples the run has, when known.

    Returns
    -------
    tuple of int
        ``h`` and ``w`` for the kernel's state (:func:`~vibtool.observer.kernel.new_state`).

    Raises
    ------
    ConfigError
        If that state would take more than
        :data:`~vibtool.observer.budget.MEMORY_BUDGET` (the message names the
        window and its length in samples).
    """
    h, w = windows.half_narrow, windows.wide
    if samples is not None:
        h, w = min(h, (samples + 1) // 2), min(w, samples)
    ts = windows.sample_period
    name, size = ("narrow_window", 2 * h + 1) if 2 * h + 1 > w else ("wide_window", w)
    seconds = 2 * windows.half_narrow * ts if name == "narrow_window" else windows.wide * ts
    check_budget(
        state_bytes(h, w),
        f"the observer's state for {arg(name)} {number(seconds)} s ({count_text(size)} "
        f"samples at T_s = {number(ts)} s)",
        f"give a shorter {arg(name)}",
    )
    return h, w


def check_samples(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return ``t, y`` as float64 arrays after checking the observer's input contract.

    Parameters
    ----------
    t : array_like
        Sample times (s).
    y : array_like
        Signal values, as many as ``t``.

    Returns
    -------
    tuple of ndarray
        ``t`` and ``y`` as contiguous float64 arrays (not copied if they are already).

    Raises
    ------
    DataError
        On different lengths, non-finite values or times that do not strictly
        increase (the message gives the 0-based sample number).
    """
    t = np.ascontiguousarray(t, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    if t.ndim != 1 or y.ndim != 1 or t.shape != y.shape:
        raise DataError(f"time and signal must be 1-D of equal length, got {t.shape} and {y.shape}")
    for name, a in (("time", t), ("signal", y)):
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise DataError(
                f"{name} value {float(a[bad[0]])!r} at sample {int(bad[0])} is not finite"
            )
    if t.size > 1:
        bad = np.flatnonzero(np.diff(t) <= 0)
        if bad.size:
            k = int(bad[0]) + 1
            raise DataError(
                f"times must strictly increase: sample {k} has t = {float(t[k])!r} s after "
                f"t = {float(t[k - 1])!r} s"
            )
    return t, y


def observe(
    t: np.ndarray,
    y: np.ndarray,
    config: ObserverConfig,
    *,
    sample_period: float | None = None,
    signal_name: str = "value",
    signal_unit: str | None = None,
) -> ObserverResult:
    """Run the vibration observer and control ratio over whole arrays.

    Parameters
    ----------
    t : array_like
        Sample times in seconds, strictly increasing.
    y : array_like
        The observed signal (velocity, force, ...), same length as ``t``.
    config : ObserverConfig
        Windows, scale, limits and thresholds.
    sample_period : float, optional
        ``T_s`` (s); by default the median of ``diff(t)``
        (:func:`vibtool.observer.windows.sample_period`).
    signal_name, signal_unit : str
        The signal's name and its unit (None: unknown), for the summary and the figure.

    Returns
    -------
    ObserverResult
        The timeline, one entry per sample, with the extrema.

    Raises
    ------
    DataError
        If the samples break the input contract (:func:`check_samples`).
    ConfigError
        If the windows do not fit the sample period (:func:`~vibtool.window_sizes`).

    Examples
    --------
    >>> import numpy as np
    >>> from vibtool import observe, preset
    >>> t = np.arange(1000) / 500.0
    >>> r = observe(t, np.sin(2 * np.pi * 20 * t), preset("slider"))
    >>> bool(r.index_raw.max() > r.config.v_max)
    True
    """
    t, y = check_samples(t, y)
    ts = median_period(t) if sample_period is None else float(sample_period)
    check_rate(config, ts)  # before the windows: its message says what fits the log
    win = window_sizes(config.wide_window, config.narrow_window, ts)
    h, w = kernel_windows(win, t.shape[0])
    state = new_state(h, w, kernel_params(config, ts))
    raw, index, eta, decided = run(state, t, y)
    # decided[i] is the kind of sample i - h, known at sample i
    kind = np.zeros(t.shape[0], dtype=np.int8)
    kind[: max(t.shape[0] - h, 0)] = decided[h:]
    return ObserverResult(
        time=t,
        value=y,
        index_raw=raw,
        index=index,
        eta=eta,
        kind=kind,
        config=config,
        windows=win,
        signal_name=signal_name,
        signal_unit=signal_unit,
    )
