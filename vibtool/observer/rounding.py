"""Tunings rounded to what matters: six significant digits, no float noise.

``tune`` rounds a tuning when it makes it, so the values in its file, those it
was judged with and those ``analyze --config`` runs are the same numbers.
"""

from __future__ import annotations

import math
from dataclasses import fields

from .config import ObserverConfig

__all__ = ["SIGNIFICANT_DIGITS", "rounded", "significant"]

#: Significant digits of the values a tuning file carries.
SIGNIFICANT_DIGITS = 6


def significant(value: float, digits: int = SIGNIFICANT_DIGITS) -> float:
    """``value`` to ``digits`` significant digits (``0.9099999999999999`` is ``0.91``); not finite: as is."""
    return float(f"{value:.{digits}g}") if math.isfinite(value) else value


def rounded(config: ObserverConfig, digits: int = SIGNIFICANT_DIGITS) -> ObserverConfig:
    """``config`` with every number to ``digits`` significant digits."""
    changes = {
        f.name: significant(v, digits)
        for f in fields(config)
        if isinstance(v := getattr(config, f.name), float)
    }
    return config.replace(**changes)
