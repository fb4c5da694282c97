"""Table 1 of the paper: observer parameters from the band to watch (docs/tuning.md)."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

from ..errors import ConfigError, VibtoolWarning, arg, number
from ..observer.config import (
    ObserverConfig,
    config_to_json,
    config_to_toml,
    finite_number,
    rounded,
    significant,
)
from ..observer.windows import WindowSizes, window_sizes

__all__ = ["Tuning", "tune_bands"]

#: Largest relative change of a window by rounding to samples before a warning.
ROUNDING_TOLERANCE = 0.10


@dataclass(frozen=True)
class Tuning:
    """A tuning: the parameters, the band ``[f_l, f_h]`` they came from, and (with a rate) the
    window sizes in samples; ``report`` holds extra ``[report]`` entries (``tune --from``:
    what the tuning rests on), replacing the defaults of the same name."""

    config: ObserverConfig
    f_low_hz: float
    f_high_hz: float
    rate_hz: float | None = None
    windows: WindowSizes | None = None
    report: tuple[tuple[str, object], ...] = ()

    def tables(self) -> dict[str, dict[str, object]]:
        tables: dict[str, dict[str, object]] = {
            "report": {
                "method": "Table 1",
                "f_low_hz": significant(self.f_low_hz),
                "f_high_hz": significant(self.f_high_hz),
            },
        }
        tables["report"].update(self.report)
        if self.windows is not None and self.rate_hz is not None:
            win = self.windows
            tables["samples"] = {
                "rate_hz": self.rate_hz,
                "half_narrow": win.half_narrow,
                "narrow": win.narrow,
                "wide": win.wide,
                "narrow_window_s": significant(2 * win.half_narrow * win.sample_period),
                "wide_window_s": significant(win.wide * win.sample_period),
            }
        return tables

    def to_toml(self) -> str:
        """The tuning as TOML that ``analyze --config`` reads."""
        return config_to_toml(self.config, self.tables())

    def to_json(self) -> str:
        """The tuning as JSON (same keys as the TOML)."""
        return config_to_json(self.config, self.tables())


def table1(f_low: float, f_high: float, scale: float = 20.0) -> ObserverConfig:
    """The paper's Table 1 parameters for the band ``[f_low, f_high]`` (Hz); ConfigError for a bad band or scale."""
    for name, f in (("f_low", f_low), ("f_high", f_high)):
        if not (math.isfinite(f) and f > 0):
            raise ConfigError(f"{name} must be a positive frequency in Hz, was {f!r}")
    if f_low >= f_high:
        raise ConfigError(f"f_low ({f_low!r} Hz) must be below f_high ({f_high!r} Hz)")
    scale = finite_number("scale", scale)
    if not scale > 0:
        raise ConfigError(f"{arg('scale')} must be > 0, was {number(scale)}")
    wide = 3.0 / f_low
    if not math.isfinite(wide * scale * 1.5):  # L_r = T_w lambda and V_max = 1.5 lambda
        raise ConfigError(
            f"{arg('f_low')} {number(f_low)} Hz and {arg('scale')} {number(scale)} give "
            f"T_w = 3/f_l = {number(wide)} s and L_r = T_w lambda = {number(wide * scale)}, "
            "beyond what a float holds; give a higher f_low or a smaller scale"
        )
    v_min = scale / 2.0
    return ObserverConfig(
        wide_window=wide,
        narrow_window=1.0 / (2.0 * f_high),
        scale=scale,
        rise_limit=wide * scale,
        fall_limit=wide * scale / 20.0,
        v_min=v_min,
        v_max=v_min + scale,
        eta_min=0.02,
    )


def tune_bands(
    f_low: float, f_high: float, *, scale: float = 20.0, rate: float | None = None
) -> Tuning:
    """Table 1 parameters, checked against a sample rate when one is given.

    With ``rate`` it warns (:class:`~vibtool.errors.VibtoolWarning`) when the wide
    window, in whole samples, is not longer than ``1 / f_low`` (eq. 1) or rounding
    moves a window by more than 10 %.

    Parameters
    ----------
    f_low, f_high : float
        The band's edges (Hz), ``0 < f_low < f_high``.
    scale : float
        ``lambda``, the index scaling factor (Table 1: 20).
    rate : float, optional
        The sample rate (Hz) the parameters are for.

    Returns
    -------
    Tuning
        With window sizes in samples when ``rate`` is given.

    Raises
    ------
    ConfigError
        On a bad band or scale, a rate that is not positive and finite, ``f_high``
        at or above Nyquist, or a window shorter than a sample.
    """
    config = rounded(table1(f_low, f_high, scale))  # what the file will carry
    if rate is None:
        return Tuning(config, f_low, f_high)
    if not (math.isfinite(rate) and rate > 0):
        raise ConfigError(f"rate must be a positive frequency in Hz, was {rate!r}")
    if f_high >= rate / 2.0:
        raise ConfigError(
            f"f_high ({f_high!r} Hz) is at or above the Nyquist frequency {rate / 2.0!r} Hz "
            f"of {rate!r} Hz sampling; lower f_high or sample faster"
        )
    ts = 1.0 / rate
    win = window_sizes(config.wide_window, config.narrow_window, ts)
    _warn_about_rounding(config, win, f_low)
    return Tuning(config, f_low, f_high, rate, win)


def _warn_about_rounding(config: ObserverConfig, win: WindowSizes, f_low: float) -> None:
    ts = win.sample_period
    wide_s = win.wide * ts
    if wide_s <= 1.0 / f_low:
        warnings.warn(
            f"the wide window is {win.wide} samples = {wide_s!r} s, not longer than "
            f"1/f_low = {1.0 / f_low!r} s (eq. 1): the lowest frequency may be missed",
            VibtoolWarning,
            stacklevel=3,
        )
    # the narrow window of 2h+1 samples spans 2h sample periods (the paper's j = T_n/T_s + 1)
    for name, wanted, got, samples in (
        ("narrow", config.narrow_window, 2 * win.half_narrow * ts, win.narrow),
        ("wide", config.wide_window, wide_s, win.wide),
    ):
        change = abs(got - wanted) / wanted
        if change > ROUNDING_TOLERANCE:
            warnings.warn(
                f"rounding the {name} window to {samples} samples makes it {got!r} s instead "
                f"of {wanted!r} s ({100 * change:.0f} % change); consider a higher rate",
                VibtoolWarning,
                stacklevel=3,
            )
