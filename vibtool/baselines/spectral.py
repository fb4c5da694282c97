"""The sliding-FFT observer (ref. [19]'s family; docs/baselines.md)."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from itertools import accumulate
from typing import ClassVar

import numpy as np

from ..errors import ConfigError, arg, number, quote
from ..observer.budget import check_budget
from ..observer.config import finite_number
from ..observer.windows import count_text
from .passivity import Timeline, check_period

__all__ = ["SPECTRAL_COLUMNS", "SpectralConfig", "SpectralResult", "spectral_observer"]

#: Timeline columns: s, signal units, signal units, Hz, signal units.
SPECTRAL_COLUMNS = ("time", "value", "index_raw", "frequency", "index")
WINDOWS = ("hann", "rectangular")
#: Rows of the sliding view transformed at a time, at most (and at most BLOCK_BYTES).
BLOCK_ROWS = 4096
#: Bytes of one block's transforms: bounds the memory whatever N is.
BLOCK_BYTES = 2**26
#: Longest FFT window: frequencies are computed in floats, exact for counts up to 2**53.
MAX_WINDOW_SAMPLES = 2**53


@dataclass(frozen=True)
class SpectralConfig:
    """Parameters of the frequency-domain observer.

    Attributes
    ----------
    window_samples : int
        ``N``, samples in the sliding FFT (>= 4).
    cutoff : float
        ``f_c`` (Hz): bins below it are the human's motion and are ignored (4 Hz:
        the Hann main lobe of a motion below 1 Hz spans 3.9 Hz at N = 256, 500 Hz).
    smoothing : float
        ``β`` in ``(0, 1]``; 1 means no smoothing.
    window : str
        ``hann`` or ``rectangular``.
    threshold : float
        Index above which the observer detects a vibration (signal units; 0.01 is
        the simulation's vibration threshold for a velocity in m/s).
    """

    window_samples: int = 256
    cutoff: float = 4.0
    smoothing: float = 0.1
    window: str = "hann"
    threshold: float = 0.01

    def __post_init__(self) -> None:
        given: object = self.window_samples
        n = None
        if isinstance(given, numbers.Integral) and not isinstance(given, bool):
            n = int(given)
        elif isinstance(given, float) and given.is_integer():
            n = int(given)
        if n is None or not 4 <= n <= MAX_WINDOW_SAMPLES:
            raise ConfigError(
                f"{arg('window_samples')} must be a whole number of samples from 4 to 2**53, "
                f"got {quote(given)}"
            )
        object.__setattr__(self, "window_samples", n)
        for name in ("cutoff", "smoothing", "threshold"):
            object.__setattr__(self, name, finite_number(name, getattr(self, name)))
        if not self.cutoff >= 0.0:
            raise ConfigError(
                f"{arg('cutoff')} must be a finite number >= 0 of Hz, got {number(self.cutoff)}"
            )
        if not (0.0 < self.smoothing <= 1.0):
            raise ConfigError(f"{arg('smoothing')} must be in (0, 1], got {number(self.smoothing)}")
        if self.window not in WINDOWS:
            raise ConfigError(
                f"unknown FFT window {quote(self.window)}; valid: {', '.join(WINDOWS)}"
            )

    def first_bin(self, sample_period: float) -> int:
        """Lowest bin ``k`` with ``k f_s / N >= f_c``; ConfigError if the cut-off is above the highest."""
        n = int(self.window_samples)
        # a cut-off that is a bin centre up to rounding counts as that bin
        k = math.ceil(self.cutoff * n * sample_period * (1.0 - 1e-9))
        if self.cutoff > 0.0:
            k = max(k, 1)  # a cut-off so small its product underflows still excludes 0 Hz
        if k > n // 2:
            top = (n // 2) / (n * sample_period)
            raise ConfigError(
                f"{arg('cutoff', self.cutoff)} Hz is above the highest FFT bin, {top:.6g} Hz "
                f"(N = {n} at {1.0 / sample_period:.6g} Hz); no bin to watch"
            )
        return k


@dataclass(frozen=True)
class SpectralResult(Timeline):
    """The spectral observer's timeline.

    Attributes
    ----------
    time, value : ndarray
        The input samples (s, signal units).
    index_raw : ndarray
        Largest single-sided amplitude at or above the cut-off (signal units).
    frequency : ndarray
        Centre of that bin (Hz); NaN before the window is full.
    index : ndarray
        ``index_raw`` exponentially smoothed.
    config : SpectralConfig
    sample_period : float
    """

    time: np.ndarray
    value: np.ndarray
    index_raw: np.ndarray
    frequency: np.ndarray
    index: np.ndarray
    config: SpectralConfig
    sample_period: float
    COLUMNS: ClassVar[tuple[str, ...]] = SPECTRAL_COLUMNS

    @property
    def detected(self) -> np.ndarray:
        """Where the index is above the config's threshold."""
        return self.index > self.config.threshold

    def to_text(self, signal_name: str = "value") -> str:
        """A few lines for a terminal: the settings, the peak index, when above the threshold."""
        c = self.config
        n = int(c.window_samples)
        t = self.time
        top = int(np.argmax(self.index))
        above = self.detected
        lines = [
            f"observer      spectral, signal {signal_name!r}: N = {n} "
            f"({n * self.sample_period:.4g} s, bins {1.0 / (n * self.sample_period):.4g} Hz), "
            f"{c.window} window, cut-off {c.cutoff:.4g} Hz, smoothing {c.smoothing:.4g}",
            f"samples       {len(self)} over {float(t[-1] - t[0]):.3f} s",
            f"peak index    {float(self.index[top]):.4g} at t = {float(t[top]):.3f} s "
            f"(raw peak {float(self.index_raw.max()):.4g}, at {float(self.frequency[top]):.4g} Hz)",
        ]
        if above.any():
            lines.append(
                f"above {c.threshold:.4g}    first at t = {float(t[int(np.argmax(above))]):.3f} s, "
                f"{np.count_nonzero(above) * self.sample_period:.3f} s in all"
            )
        else:
            lines.append(f"above {c.threshold:.4g}    never")
        return "\n".join(lines) + "\n"


def spectral_observer(
    t: np.ndarray,
    y: np.ndarray,
    config: SpectralConfig | None = None,
    *,
    sample_period: float | None = None,
) -> SpectralResult:
    """Run the frequency-domain observer over whole arrays (``rfft`` in blocks of bounded memory).

    Parameters
    ----------
    t : array_like
        Sample times (s), strictly increasing.
    y : array_like
        The observed signal.
    config : SpectralConfig, optional
        Defaults: ``N = 256``, ``f_c = 4`` Hz, ``β = 0.1``, Hann window.
    sample_period : float, optional
        ``T_s`` (s); by default the median step of ``t``.

    Returns
    -------
    SpectralResult
        A window longer than the log is no error: the index is then 0 throughout.

    Raises
    ------
    DataError
        On unequal lengths, non-finite values or non-increasing times.
    ConfigError
        If ``sample_period`` is not positive, the cut-off is above the highest
        FFT bin, or a window would take more than the memory budget.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(512) / 512.0
    >>> r = spectral_observer(t, 0.3 * np.sin(2 * np.pi * 20 * t), SpectralConfig(cutoff=5))
    >>> round(float(r.index[-1]), 12), float(r.frequency[-1])
    (0.3, 20.0)
    """
    from numpy.lib.stride_tricks import sliding_window_view

    from ..observer.offline import check_samples
    from ..observer.windows import sample_period as median_period

    config = config or SpectralConfig()
    t, y = check_samples(t, y)
    ts = median_period(t) if sample_period is None else float(sample_period)
    check_period(ts)
    k0 = config.first_bin(ts)  # a cut-off above the top bin is refused whatever the log's length
    raw = np.zeros(t.size)
    freq = np.full(t.size, np.nan)
    n = int(config.window_samples)
    if t.size >= n:  # else nothing of the window's length is made: the index is 0
        check_budget(
            8 * 6 * n,  # bytes of one window's samples, taper, spectrum and scale
            f"the FFT of {arg('window_samples')} {count_text(n)} samples ({number(n * ts)} s)",
            f"give a shorter {arg('window_samples')}",
        )
        # periodic Hann: a bin-centred sine leaks into its two neighbours only
        hann = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)
        taper = np.ones(n) if config.window == "rectangular" else hann
        scale = np.full(n // 2 + 1, 2.0)
        scale[0] = 1.0
        if n % 2 == 0:
            scale[-1] = 1.0
        scale = scale[k0:] / float(np.sum(taper))
        centres = np.arange(k0, n // 2 + 1) / (n * ts)
        rows = max(1, min(BLOCK_ROWS, BLOCK_BYTES // (32 * n)))
        view = sliding_window_view(y, n)  # row r is samples r .. r + N - 1: no copy
        for start in range(0, view.shape[0], rows):
            amp = np.abs(np.fft.rfft(view[start : start + rows] * taper, axis=-1)[:, k0:]) * scale
            top = np.argmax(amp, axis=-1)
            raw[n - 1 + start : n - 1 + start + top.size] = amp[np.arange(top.size), top]
            freq[n - 1 + start : n - 1 + start + top.size] = centres[top]
    index = np.zeros(t.size)
    beta = float(config.smoothing)
    # s_0 = raw_0, s_n = s_{n-1} + β (raw_n - s_{n-1}), in that order of operations
    index[n - 1 :] = list(accumulate(raw[n - 1 :].tolist(), lambda s, r: s + beta * (r - s)))
    return SpectralResult(t, y, raw, freq, index, config, ts)
