"""The observer's fields as ROS parameters: ``v_min``, ``v_max`` and ``eta_min`` may change while
the node runs (they only map the index to η); the others size the observer when it starts.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from ..errors import ConfigError
from ..observer.config import FIELD_NAMES
from .tracker import SignalTracker

__all__ = ["LIVE_FIELDS", "refusal", "set_live"]

#: The fields that may be set while the node runs.
LIVE_FIELDS = ("v_min", "v_max", "eta_min")


def refusal(name: str) -> str | None:
    """Why the parameter ``name`` cannot be set now, or None if it can."""
    if name in LIVE_FIELDS:
        return None
    flag = "--" + name.replace("_", "-")
    if name in FIELD_NAMES:
        return (
            f"{name} fixes the observer's windows and rate limits when it starts; "
            f"restart the node with {flag} (or --config) to change it"
        )
    return f"{name} is not an observer parameter; the settable ones are {', '.join(LIVE_FIELDS)}"


def set_live(trackers: Sequence[SignalTracker], changes: Iterable[tuple[str, Any]]) -> str | None:
    """Apply ``(name, value)`` changes to every tracker, all or none: why not, or None."""
    fields: dict[str, float] = {}
    for name, value in changes:
        why = refusal(name)
        if why is not None:
            return why
        if isinstance(value, bool) or not isinstance(value, int | float):
            return f"{name} must be a number, was {value!r}"
        fields[name] = float(value)
    try:  # each config checked before any changes, so a refusal leaves all as they were
        for tracker in trackers:
            tracker.config.replace(**fields)
    except ConfigError as exc:
        return str(exc)
    for tracker in trackers:
        tracker.set_ratio(**fields)
    return None
