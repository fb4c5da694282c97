"""The offline vibration observer: whole arrays in, an :class:`ObserverResult` out.

This is the paper's observer (section 3, eqs. 4-6) followed by saturation, the
rate limiter and the control ratio (eqs. 12-13), computed in one compiled O(N)
pass. :class:`vibtool.streaming.StreamingObserver` gives bit-identical results
one sample or one chunk at a time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..errors import DataError
from .config import ObserverConfig
from .windows import WindowSizes, window_sizes
from .windows import sample_period as median_period

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "ObserverResult",
    "check_samples",
    "control_ratio",
    "kernel_limits",
    "observe",
]

TIMELINE_COLUMNS = ("time", "value", "index_raw", "index", "eta")
EXTREMA_COLUMNS = ("time", "value", "kind")


def extrema_columns(time: np.ndarray, value: np.ndarray, kind: np.ndarray) -> dict[str, np.ndarray]:
    """Extrema as the columns ``time,value,kind``, kind spelt ``max`` or ``min``."""
    return {"time": time, "value": value, "kind": np.where(kind > 0, "max", "min")}


def control_ratio(index: np.ndarray | float, v_min: float, v_max: float, eta_min: float):
    """Return the control ratio ``eta`` for index values (eqs. 12-13).

    ``eta' = 1`` at or below ``v_min``, 0 at or above ``v_max``, linear between;
    ``eta = max(eta', eta_min)``.
    """
    v = np.asarray(index, dtype=np.float64)
    ramp = (v_max - v) / (v_max - v_min)
    eta = np.where(v <= v_min, 1.0, np.where(v >= v_max, 0.0, ramp))
    eta = np.maximum(eta, eta_min)
    return eta if eta.ndim else float(eta)


def kernel_limits(config: ObserverConfig, ts: float) -> tuple[float, float, float]:
    """``(saturation, rise_step, fall_step)`` for the kernel; ``inf`` means off.

    Steps are the largest change of the index in one sample: ``L * T_s``.
    """
    sat = math.inf if config.saturation is None else config.saturation
    rise = math.inf if config.rise_limit is None else config.rise_limit * ts
    fall = math.inf if config.fall_limit is None else config.fall_limit * ts
    return sat, rise, fall


def check_samples(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return ``t, y`` as float64 arrays after checking the observer's input contract.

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


@dataclass(frozen=True)
class ObserverResult:
    """The observer's timeline, one entry per input sample.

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
    config : ObserverConfig
    windows : WindowSizes
    """

    time: np.ndarray
    value: np.ndarray
    index_raw: np.ndarray
    index: np.ndarray
    eta: np.ndarray
    kind: np.ndarray
    config: ObserverConfig
    windows: WindowSizes
    signal_name: str = field(default="value")

    def __len__(self) -> int:
        return int(self.time.shape[0])

    def to_frame(self) -> pd.DataFrame:
        """The timeline as a DataFrame with columns ``time,value,index_raw,index,eta``."""
        import pandas as pd

        return pd.DataFrame({name: getattr(self, name) for name in TIMELINE_COLUMNS})

    def extrema_indices(self) -> np.ndarray:
        """Sample numbers of the detected extrema, in time order."""
        return np.flatnonzero(self.kind)

    def extrema_columns(self) -> dict[str, np.ndarray]:
        """Detected extrema as columns ``time,value,kind`` (kind ``max``/``min``)."""
        k = self.extrema_indices()
        return extrema_columns(self.time[k], self.value[k], self.kind[k])

    def extrema_frame(self) -> pd.DataFrame:
        """Detected extrema as a DataFrame ``time,value,kind`` (kind ``max``/``min``)."""
        import pandas as pd

        return pd.DataFrame(self.extrema_columns())

    def plot(self, path=None, **kwargs):
        """Draw the signal with extrema, the index with V_min/V_max, and eta.

        Delegates to :func:`vibtool.plotting.plot_result`.
        """
        from ..outputs.plotting import plot_result

        return plot_result(self, path, **kwargs)


def observe(
    t: np.ndarray,
    y: np.ndarray,
    config: ObserverConfig,
    *,
    sample_period: float | None = None,
    signal_name: str = "value",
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
        ``T_s``; by default the median of ``diff(t)``.

    Returns
    -------
    ObserverResult

    Examples
    --------
    >>> import numpy as np
    >>> from vibtool import observe, preset
    >>> t = np.arange(1000) / 500.0
    >>> r = observe(t, np.sin(2 * np.pi * 20 * t), preset("slider"))
    >>> bool(r.index_raw.max() > r.config.v_max)
    True
    """
    from .kernel import KernelState, run_kernel

    t, y = check_samples(t, y)
    ts = median_period(t) if sample_period is None else float(sample_period)
    win = window_sizes(config.wide_window, config.narrow_window, ts)
    h, w = win.half_narrow, win.wide
    raw, index, eta, decided = run_kernel(
        KernelState(h, w),
        t,
        y,
        h,
        w,
        config.scale,
        *kernel_limits(config, ts),
        config.v_min,
        config.v_max,
        config.eta_min,
        config.min_amplitude,
    )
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
    )
