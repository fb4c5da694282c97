"""Can the observer see this log? Its rate (:func:`check_rate`), and the :func:`caveats`
of a run: too short, constant, an index above ``V_max`` from the start."""

from __future__ import annotations

import math
import shlex

from ..errors import ConfigError, arg, number
from .config import ObserverConfig

__all__ = [
    "EARLY_FRACTION",
    "HELD_FRACTION",
    "caveats",
    "check_rate",
    "fitting_band",
    "watched_band",
]

#: An index "held above V_max from the first wide window": above it for this share of
#: the two wide windows after the first (a recording starts before contact, a wrong
#: scale or unrejected noise is there from the start) ...
EARLY_FRACTION = 0.8
#: ... and for at least this share of the whole log after the first wide window
#: ("most of the log": a burst is short, a wrong scale is everywhere).
HELD_FRACTION = 0.5


def watched_band(config: ObserverConfig) -> tuple[float, float]:
    """The band ``(f_l, f_h)`` (Hz) a config watches, as Table 1 made its windows: ``3 / T_w``, ``1 / (2 T_n)``."""
    return 3.0 / config.wide_window, 1.0 / (2.0 * config.narrow_window)


def _round_down(x: float, digits: int = 2) -> float:
    """``x`` cut (never raised) to ``digits`` significant digits: a band edge people type."""
    if x <= 0 or not math.isfinite(x):
        return x
    step = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    return math.floor(x / step + 1e-9) * step


def fitting_band(config: ObserverConfig, sample_period: float) -> tuple[float, float]:
    """The band nearest ``config``'s that a log sampled every ``sample_period`` holds (Hz,
    rounded down to two digits).

    ``f_h`` is kept if it is at most a quarter of the sample rate (half of Nyquist: the
    narrow window then spans at least two samples each side), else lowered to that; ``f_l``
    is kept if it is below a quarter of the new ``f_h``, else lowered to that, so the band
    stays wider than two octaves.
    """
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


def caveats(
    duration: float,
    constant: float | None,
    held_fraction: float,
    early_fraction: float,
    typical_index: float,
    config: ObserverConfig,
    *,
    signal: str = "value",
    unit: str | None = None,
    source: str = "LOG",
) -> tuple[tuple[str, ...], bool]:
    """What makes a run's figures untrustworthy (too little data, no change, a wrong scale), one
    sentence each, and whether the run is judged at all (not too short, not constant).

    ``held_fraction`` is the share of the samples after the first wide window whose raw
    index is above ``V_max`` (nan for a run shorter than that window), ``early_fraction``
    the same over the two wide windows after the first, ``typical_index`` their mean raw
    index; ``constant`` the signal's only value if it never changed. ``signal``, ``unit``
    and ``source`` (the log as a command line names it) go into the advice.
    """
    messages = []
    too_short = duration < config.wide_window
    if too_short:
        messages.append(
            f"{signal}: the log lasts {number(duration, 3)} s, shorter than the wide window "
            f"T_w = {number(config.wide_window)} s ({arg('wide_window')}): the index never saw "
            "a whole window, so it cannot say whether the signal vibrates"
        )
    if constant is not None:
        messages.append(
            f"{signal}: the signal is constant ({number(constant)} throughout): "
            "there is nothing to observe"
        )
    if held_fraction >= HELD_FRACTION and early_fraction >= EARLY_FRACTION and constant is None:
        said = f" (the log says {unit})" if unit else ""
        messages.append(
            f"{signal}: raw index over V_max = {number(config.v_max)} ({arg('v_max')}) from the "
            f"start, {number(100 * held_fraction, 3)} % of the log (mean "
            f"{number(typical_index, 3)}): other units than the tuning's{said}, or noise the "
            f"narrow window passes. Tune on it: vibtool tune --from "
            f"{source} --signal {shlex.quote(signal)} (or set {arg('scale')})"
        )
    return tuple(messages), not (too_short or constant is not None)
