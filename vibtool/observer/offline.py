"""The offline observer: whole arrays in, an :class:`ObserverResult` out, in one pass of
the C kernel; also what it and the streaming observer share (input checks, parameters)."""

from __future__ import annotations

import math

import numpy as np

from ..errors import DataError, arg, number
from .budget import check_budget
from .config import ObserverConfig
from .kernel import new_state, run, state_bytes
from .timeline import ObserverResult
from .windows import WindowSizes, check_rate, count_text, window_sizes
from .windows import sample_period as median_period


def control_ratio(
    index: np.ndarray | float, v_min: float, v_max: float, eta_min: float
) -> np.ndarray | float:
    """Eqs. 12-13: ``eta' = 1`` up to ``v_min``, 0 from ``v_max``, linear between;
    ``eta = max(eta', eta_min)``, of the shape of ``index``."""
    v = np.asarray(index, dtype=np.float64)
    ramp = (v_max - v) / (v_max - v_min)
    eta = np.where(v <= v_min, 1.0, np.where(v >= v_max, 0.0, ramp))
    eta = np.maximum(eta, eta_min)
    return eta if eta.ndim else float(eta)


def kernel_params(config: ObserverConfig, sample_period: float) -> tuple[float, ...]:
    """``scale, saturation, rise_step, fall_step, v_min, v_max, eta_min, min_amp, relative``;
    a step (``inf``: off) is the most the index changes in a sample (``relative``: times it)."""

    def step(limit: float | None) -> float:
        if limit is None:
            return math.inf
        if config.limit_unit == "per-sample":
            return limit
        if config.limit_unit == "scaled":
            limit = limit * config.scale
        return limit * sample_period

    return (
        config.scale,
        math.inf if config.saturation is None else config.saturation,
        step(config.rise_limit),
        step(config.fall_limit),
        config.v_min,
        config.v_max,
        config.eta_min,
        config.min_amplitude,
        1.0 if config.limit_unit == "relative" else 0.0,
    )


def kernel_windows(windows: WindowSizes, samples: int | None = None) -> tuple[int, int]:
    """``(h, w)`` for the kernel's state within the memory budget, capped at the log's
    ``samples`` when known: that changes no result (a longer narrow window decides no
    extremum, a wide window of ``samples`` holds every pair) and allocates nothing more."""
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
    """``t, y`` as contiguous float64 arrays, or a DataError: different lengths, a value not
    finite, times that do not strictly increase (0-based sample)."""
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
    t, y : array_like
        Sample times (s, strictly increasing) and the observed signal, of one length.
    config : ObserverConfig
    sample_period : float, optional
        ``T_s`` (s); by default :func:`~vibtool.sample_period` of ``t``.
    signal_name, signal_unit : str
        The signal's name and unit (None: unknown), for the summary and the figure.

    Returns
    -------
    ObserverResult
        The timeline, one entry per sample, with the extrema.

    Raises
    ------
    DataError
        If the samples break the input contract (:func:`check_samples`).
    ConfigError
        If the windows do not fit the sample period (:func:`~vibtool.observer.windows.window_sizes`).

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
