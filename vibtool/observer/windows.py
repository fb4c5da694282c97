"""Sampling period, window sizes in samples (counted, not allocated) and whether a log's
rate fits the band a tuning watches."""

from __future__ import annotations

import math
from dataclasses import dataclass
from decimal import ROUND_CEILING, Decimal

import numpy as np

from ..errors import ConfigError, DataError, arg, number
from .config import ObserverConfig

#: A value within this relative distance of ``k + 0.5`` counts as the half and rounds up.
HALF_TOLERANCE = 1e-9


def round_half_up(x: float) -> int:
    """Round to the nearest integer, halves (within 1e-9 relative) up: ``0.03 / (2 * 0.002)``
    is ``7.499999999999999`` in binary, and a person computing by hand expects ``h = 8``."""
    floor = math.floor(x)
    if abs(x - (floor + 0.5)) <= HALF_TOLERANCE * abs(x):
        return int(floor) + 1
    return int(math.floor(x + 0.5))


#: A median step within this relative distance of ``1 / f`` for a whole number of
#: hertz ``f`` is taken as exactly ``1 / f``.
SNAP_TOLERANCE = 1e-9


def sample_period(t: np.ndarray) -> float:
    """The sample period ``T_s``.

    Parameters
    ----------
    t : array_like
        Sample times (s); DataError for fewer than two or a median step not positive.

    Returns
    -------
    float
        The median of ``diff(t)`` (s); within ``SNAP_TOLERANCE`` (relative) of ``1 / f``
        for a whole number of hertz, exactly that, so a stream's start and its whole log agree.
    """
    t = np.asarray(t, dtype=np.float64)
    if t.size < 2:
        raise DataError(f"need at least 2 samples to find the sample period, got {t.size}")
    ts = float(np.median(np.diff(t)))
    if not ts > 0.0 or not math.isfinite(ts):
        raise DataError(f"the median time step is {number(ts)} s; times must increase")
    rate = 1.0 / ts
    if not math.isfinite(rate):  # a step so small its rate overflows: nothing to snap to
        return ts
    hertz = round(rate)
    if hertz >= 1 and abs(rate - hertz) <= SNAP_TOLERANCE * hertz:
        return 1.0 / hertz
    return ts


@dataclass(frozen=True)
class WindowSizes:
    """Window sizes in samples for one sample period ``T_s`` (s)."""

    half_narrow: int  # h: the narrow window is the 2h + 1 samples centred on the tested one
    wide: int  # w: at sample n the extrema at n - w <= k <= n - h count
    sample_period: float

    @property
    def narrow(self) -> int:
        """``j = 2h + 1``, the narrow window's length in samples."""
        return 2 * self.half_narrow + 1


def count_text(n: int) -> str:
    """A count for a message: whole up to a trillion, then ``5e+14``, beyond floats ``2**1100``."""
    if n < 10**12:
        return str(n)
    if n.bit_length() <= 1000:
        return number(float(n))
    return f"about 2**{n.bit_length() - 1}"


def shown_at_least(x: float, digits: int = 6) -> str:
    """``x`` (positive, finite) in at most ``digits`` significant digits, rounded up (to 1e-10
    relative): a message naming the smallest valid value must name a valid one."""
    text = number(x, digits)
    if float(text) >= x * (1.0 - 1e-10):
        return text
    exact = Decimal(repr(x))
    step = Decimal(1).scaleb(exact.adjusted() - (digits - 1))
    return number(float(exact.quantize(step, rounding=ROUND_CEILING)), digits)


def _samples(duration: float, per: float, name: str, sample_period: float) -> int:
    """``round_half_up(duration / per)``, refusing a count no float can hold."""
    ratio = duration / per
    if not math.isfinite(ratio):
        raise ConfigError(
            f"{arg(name)} {number(duration)} s is more samples at T_s = "
            f"{number(sample_period)} s than can be counted; give a shorter window"
        )
    return round_half_up(ratio)


def window_sizes(wide_window: float, narrow_window: float, sample_period: float) -> WindowSizes:
    """``h = round(T_n / (2 T_s))``, ``w = round(T_w / T_s)`` (halves up) as Python integers
    (nothing is allocated); ConfigError for a bad ``T_s``, ``h < 1`` or ``w <= h``."""
    if not (sample_period > 0.0 and math.isfinite(sample_period)):
        raise ConfigError(
            f"sample period must be a positive, finite number of s, was {sample_period!r}"
        )
    h = _samples(narrow_window, 2.0 * sample_period, "narrow_window", sample_period)
    if h < 1:
        raise ConfigError(
            f"narrow window {number(narrow_window)} s is shorter than one sample period at "
            f"T_s = {number(sample_period)} s (h = {h}); the smallest valid narrow window is "
            f"{shown_at_least(sample_period)} s"
        )
    w = _samples(wide_window, sample_period, "wide_window", sample_period)
    if w <= h:
        raise ConfigError(
            f"wide window {number(wide_window)} s is {count_text(w)} samples at T_s = "
            f"{number(sample_period)} s, not more than half the narrow window "
            f"({count_text(h)} samples); make it longer than {number(narrow_window)} s"
        )
    return WindowSizes(half_narrow=h, wide=w, sample_period=sample_period)


def watched_band(config: ObserverConfig) -> tuple[float, float]:
    """The band ``(f_l, f_h)`` (Hz) a config watches, as Table 1 sizes its windows."""
    return 3.0 / config.wide_window, 1.0 / (2.0 * config.narrow_window)


def _round_down(x: float, digits: int = 2) -> float:
    """``x`` cut (never raised) to ``digits`` significant digits: a band edge people type."""
    if x <= 0 or not math.isfinite(x):
        return x
    step = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    return math.floor(x / step + 1e-9) * step


def fitting_band(config: ObserverConfig, sample_period: float) -> tuple[float, float]:
    """The band nearest ``config``'s that a log sampled every ``sample_period`` holds (Hz, two
    digits rounded down): ``f_h`` at most a quarter of the rate (the narrow window two
    samples each side), ``f_l`` at most a quarter of ``f_h`` (two octaves)."""
    f_low, f_high = watched_band(config)
    rate = 1.0 / sample_period
    f_high = _round_down(min(f_high, rate / 4.0))
    f_low = _round_down(min(f_low, f_high / 4.0))
    return f_low, f_high


def check_rate(config: ObserverConfig, sample_period: float) -> None:
    """Refuse (a ConfigError with a ``vibtool tune`` command that fits) a log sampled too
    slowly for the band ``config`` watches: ``T_n`` under ``T_s``, or ``f_h`` at or above Nyquist."""
    rate = 1.0 / sample_period
    nyquist = rate / 2.0
    f_low, f_high = watched_band(config)
    if f_high < nyquist and config.narrow_window >= sample_period:
        return
    fit_low, fit_high = fitting_band(config, sample_period)
    raise ConfigError(
        f"the log is sampled at {number(rate, 4)} Hz (T_s = {number(sample_period, 4)} s, "
        f"Nyquist {number(nyquist, 4)} Hz), too slowly for the band this tuning watches: "
        f"its narrow window T_n = {number(config.narrow_window)} s ({arg('narrow_window')}) looks for "
        f"{number(f_low, 3)}-{number(f_high, 3)} Hz (it must be longer than T_s). Make a "
        f"tuning that fits the log: "
        f"vibtool tune --fl {number(fit_low, 3)} --fh {number(fit_high, 3)} --rate "
        f"{number(rate, 6)} -o tuning.toml, then pass {arg('config', 'tuning.toml')}"
    )
