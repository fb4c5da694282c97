"""The channels vibtool publishes a result on, in a file (MCAP, ROS 2 bag) or live (Foxglove).

One place names them so that a result written to a file and the same result
served live line up in a viewer: per signal a channel ``/vibtool/<signal>``
whose messages carry :data:`FIELDS` at each sample, and ``/vibtool/<signal>/spans``
with one message per span of η < 1.
"""

from __future__ import annotations

import re

__all__ = ["FIELDS", "PREFIX", "SPAN_FIELDS", "spans_topic", "topic_of"]

#: Every vibtool channel's topic starts here.
PREFIX = "/vibtool"
#: What a sample message carries, in this order (signal units, index units, index units, -).
FIELDS = ("value", "index_raw", "index", "eta")
#: What a span message carries: start and end (s from the log's first sample), least η,
#: and the recovery time (s) after the raw index fell back below V_min.
SPAN_FIELDS = ("start", "end", "eta_min", "recovery")

_SEPARATOR = re.compile(r"[.\[\]/]+")
_OTHER = re.compile(r"[^A-Za-z0-9_/]+")


def topic_of(signal: str) -> str:
    """The ROS-valid topic of ``signal``'s channel.

    Parameters
    ----------
    signal : str
        The signal's name as vibtool reports it: a column (``Fx (N)``) or
        ``/topic.field.path`` of a message log.

    Returns
    -------
    str
        ``/vibtool/`` and the name with field separators as ``/`` and other
        characters as ``_`` (ROS 2 names allow letters, digits, ``_`` and ``/``,
        and no token may start with a digit).

    Examples
    --------
    >>> topic_of("/wrench.wrench.force.x")
    '/vibtool/wrench/wrench/force/x'
    >>> topic_of("/joint_states.velocity[elbow_joint]")
    '/vibtool/joint_states/velocity/elbow_joint'
    >>> topic_of("Fx (N)")
    '/vibtool/Fx_N'
    >>> topic_of("2")
    '/vibtool/_2'
    """
    path = _OTHER.sub("_", _SEPARATOR.sub("/", signal))
    tokens = [re.sub("_+", "_", t).strip("_") or "_" for t in path.split("/") if t]
    tokens = [f"_{t}" if t[0].isdigit() else t for t in tokens] or ["signal"]
    return "/".join((PREFIX, *tokens))


def spans_topic(signal: str) -> str:
    """The topic of ``signal``'s spans of η < 1: :func:`topic_of` and ``/spans``.

    Parameters
    ----------
    signal : str
        As :func:`topic_of`.

    Returns
    -------
    str
        E.g. ``/vibtool/wrench/wrench/force/x/spans``.
    """
    return f"{topic_of(signal)}/spans"
