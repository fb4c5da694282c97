"""The observer's fields as ROS parameters: which may change while the node runs, and why not.

Every :class:`~vibtool.observer.config.ObserverConfig` field is a parameter of the node, of
the same name, holding the first signal's value (a limit that is off is unset). ``v_min``,
``v_max`` and ``eta_min`` map the index to η and nothing else, so they may be set at run time
(``ros2 param set /vibtool v_min 20``); the change applies to every signal from its next
sample, after the new values pass the config's checks (``v_min < v_max``, ``eta_min`` in
[0, 1]). The other fields size the observer's windows and its rate limits when it starts,
so setting one is refused with the reason; restart the node with the flag instead.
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
    """Why the parameter ``name`` cannot be set now, or None if it can.

    Parameters
    ----------
    name : str
        A parameter's name.

    Returns
    -------
    str or None
    """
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
    """Apply ``(name, value)`` changes to every tracker, all or none.

    Parameters
    ----------
    trackers : sequence of SignalTracker
        The node's signals.
    changes : iterable of (str, object)
        Parameter names and their new values.

    Returns
    -------
    str or None
        Why they were refused (nothing changed), or None once applied.
    """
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
