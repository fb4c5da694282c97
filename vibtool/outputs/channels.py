"""The channels vibtool publishes a result on, in a file (MCAP, ROS 2 bag) or live (Foxglove).

One place names them so that a result written to a file and the same result
served live line up in a viewer: per signal a channel ``/vibtool/<signal>``
whose messages carry :data:`FIELDS` at each sample, and ``/vibtool/<signal>/spans``
with one message per span of η < 1.

Files that carry message definitions (MCAP, the live view) type them with
:data:`SAMPLE_TYPE` and :data:`SPAN_TYPE`, whose ROS 2 ``.msg`` definitions
(:data:`SAMPLE_DEFINITION`, :data:`SPAN_DEFINITION`) ship in the file, so a
viewer decodes them without any package installed. A ROS 2 bag, which
``ros2 bag play`` can only publish with installed types, carries the same
numbers as ``std_msgs`` (see :mod:`vibtool.outputs.bagout`).
"""

from __future__ import annotations

import re

from .plotting import index_unit

__all__ = [
    "DIMENSIONLESS",
    "FIELDS",
    "PREFIX",
    "SAMPLE_DEFINITION",
    "SAMPLE_TYPE",
    "SPAN_DEFINITION",
    "SPAN_FIELDS",
    "SPAN_TYPE",
    "field_units",
    "sample_metadata",
    "spans_topic",
    "topic_of",
]

#: Every vibtool channel's topic starts here.
PREFIX = "/vibtool"
#: What a sample message carries, in this order (signal units, index units, index units, -).
FIELDS = ("value", "index_raw", "index", "eta")
#: What a span message carries: start and end (s, the timeline's time: from the log's first
#: sample for a bag or MCAP), least η, and the recovery time (s) after the raw index fell
#: back below V_min (see :mod:`vibtool.outputs.spans`).
SPAN_FIELDS = ("start", "end", "eta_min", "recovery")

#: The unit vibtool writes for η, which has none.
DIMENSIONLESS = "dimensionless"

#: The ROS 2 type of a sample message (its definition ships in the file).
SAMPLE_TYPE = "vibtool_msgs/msg/ObserverSample"
#: The ROS 2 type of a span message.
SPAN_TYPE = "vibtool_msgs/msg/EtaSpan"
#: ``SAMPLE_TYPE``'s definition: :data:`FIELDS` as float64, in order.
SAMPLE_DEFINITION = (
    "# One sample of vibtool's time-domain vibration observer; its time is the log time.\n"
    "float64 value      # the signal, in its unit (the channel's metadata 'unit')\n"
    "float64 index_raw  # the vibration index before saturation and rate limits\n"
    "float64 index      # the index that drives eta\n"
    "float64 eta        # the control ratio, in [eta_min, 1]\n"
)
#: ``SPAN_TYPE``'s definition: :data:`SPAN_FIELDS` as float64, in order.
SPAN_DEFINITION = (
    "# One span of eta < 1, sent at its start.\n"
    "float64 start      # s, time of its first sample (the timeline's time)\n"
    "float64 end        # s, time of its last sample\n"
    "float64 eta_min    # the least eta in it\n"
    "float64 recovery   # s, time it went on after the raw index fell to V_min (NaN: at the end)\n"
)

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


def field_units(unit: str | None) -> dict[str, str]:
    """The unit of each of :data:`FIELDS`, given the signal's.

    Parameters
    ----------
    unit : str or None
        The signal's unit, where the log says it.

    Returns
    -------
    dict of str to str
        ``value`` the signal's unit, ``index_raw`` and ``index`` its unit per
        second (:func:`~vibtool.outputs.plotting.index_unit`; both empty when
        the signal's unit is unknown), ``eta`` :data:`DIMENSIONLESS`.

    Examples
    --------
    >>> field_units("N")
    {'value': 'N', 'index_raw': 'N/s', 'index': 'N/s', 'eta': 'dimensionless'}
    >>> field_units(None)["index"]
    ''
    """
    index = index_unit(unit) if unit else ""
    return {"value": unit or "", "index_raw": index, "index": index, "eta": DIMENSIONLESS}


def sample_metadata(signal: str, unit: str | None, *, absolute: bool) -> dict[str, str]:
    """What a viewer shows of a signal's channels: the signal, its units and the time base.

    One definition for the files (MCAP, a merged copy) and the live view.

    Parameters
    ----------
    signal : str
        The signal's name.
    unit : str or None
        Its unit, where the log says it.
    absolute : bool
        Whether the log times are absolute (the log knew when its first sample was).

    Returns
    -------
    dict of str to str
        ``signal``, ``unit`` (the signal's, empty when unknown), ``index_unit``
        (that of ``index_raw`` and ``index``: :func:`field_units`) and ``time``
        (``absolute``, or ``timeline`` when the log had no absolute time).
    """
    return {
        "signal": signal,
        "unit": unit or "",
        "index_unit": field_units(unit)["index"],
        "time": "absolute" if absolute else "timeline",
    }
