"""What to read from a message log (ROS 1 bag, ROS 2 bag, MCAP), and how to say what went wrong.

* the topic and field of ``signal="/topic.field.path"``, with errors that list
  what exists;
* the options that message logs have no use for (a time column, a rate);
* the errors for a message log read as a table, and for a damaged file.
"""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Any

from ...errors import InputError, arg
from ...series.request import SignalRequest
from ..base import STDIN_NAME

__all__ = [
    "check_request",
    "choose_topic",
    "damaged",
    "format_topics",
    "refuse_table",
    "single_numeric_field",
]

_MAX_TOPICS = 40
_SIGNAL_FORM = "/topic.field.path"


def format_topics(topics: dict[str, str]) -> str:
    """The topics of a log for error messages.

    Parameters
    ----------
    topics : dict
        Topic name to message type.

    Returns
    -------
    str
        ``/a (type), /b (type)``, sorted, at most 40 of them.
    """
    items = [f"{name} ({msgtype})" for name, msgtype in sorted(topics.items())]
    more = len(items) - _MAX_TOPICS
    return ", ".join(items[:_MAX_TOPICS]) + (f", ... ({more} more)" if more > 0 else "")


def choose_topic(signal: str | None, topics: dict[str, str], source: str) -> tuple[str, str]:
    """Split ``/topic.field.path`` into a topic of the log and the field path text.

    The longest topic that ``signal`` starts with (followed by ``.`` or the end)
    wins, since MCAP topics may themselves hold dots. A missing leading ``/`` is
    forgiven.

    Parameters
    ----------
    signal : str or None
        What the request asks for.
    topics : dict
        Topic name to message type, of the log.
    source : str
        Name of the log for messages.

    Returns
    -------
    tuple of str
        The topic, and the field text (``""`` when only a topic is given).

    Raises
    ------
    InputError
        If no signal is given, or it names no topic; the message lists the
        topics with their types.
    """
    if not topics:
        raise InputError(f"{source} holds no topics (no messages), so there is no signal to read")
    if not signal:
        example = next(iter(sorted(topics)))
        raise InputError(
            f"{source} is a message log; choose the signal with {arg('signal', _SIGNAL_FORM)} "
            f"(e.g. {arg('signal', f'{example}.<field>')}; `vibtool topics {source}` lists the "
            f"fields). Its topics are: {format_topics(topics)}"
        )
    text = signal.strip()
    for candidate in (text, "/" + text):
        for topic in sorted(topics, key=len, reverse=True):
            if candidate == topic or candidate.startswith(topic + "."):
                return topic, candidate[len(topic) + 1 :]
    wanted = text.split(".", 1)[0]
    close = difflib.get_close_matches(wanted, list(topics), n=2)
    hint = f" (did you mean {' or '.join(close)}?)" if close else ""
    raise InputError(
        f"{source} has no topic {wanted!r}{hint}; its topics are: {format_topics(topics)}. "
        f"Pass {arg('signal', _SIGNAL_FORM)}"
    )


def single_numeric_field(names: list[str], topic: str, msgtype: str) -> str:
    """The one numeric scalar field of a message (``std_msgs/Float64.data``) for a bare topic.

    Parameters
    ----------
    names : list of str
        The numeric scalar field paths of the message type (header left out).
    topic, msgtype : str
        For the message.

    Returns
    -------
    str
        The only name.

    Raises
    ------
    InputError
        If there is not exactly one; the message lists the numeric fields.
    """
    if len(names) == 1:
        return names[0]
    raise InputError(
        f"topic {topic} ({msgtype}) has {len(names) or 'no'} numeric fields, so {arg('signal')} "
        f"must name one after the topic, e.g. {topic}.{names[0] if names else 'field'}; its "
        f"numeric fields are: {', '.join(names) if names else '(none)'}"
    )


def refuse_table(source: Path | Any, kind: str) -> InputError:
    """The error for reading a message log as a table: it is no table.

    Parameters
    ----------
    source : Path or str
        Name of the log (``"<stdin>"`` for standard input).
    kind : str
        What the log is, e.g. ``"ROS 1 bag"``.

    Returns
    -------
    InputError
    """
    if str(source) == STDIN_NAME:
        return InputError(f"a {kind} cannot be read from standard input; pass the file name")
    return InputError(
        f"{source} is a {kind}, which holds messages on topics, not one table; choose a signal "
        f"with {arg('signal', _SIGNAL_FORM)} (`vibtool topics {source}` lists them)"
    )


def check_request(request: SignalRequest, source: str) -> None:
    """Refuse the CSV time options, which message logs have no use for.

    Parameters
    ----------
    request : SignalRequest
        What is asked for.
    source : str
        Name of the log for messages.

    Raises
    ------
    InputError
        If ``request`` names a time column, a rate or a time unit.
    """
    if request.time is not None or request.rate is not None or request.time_unit != "auto":
        raise InputError(
            f"{source} is a message log: its times come from header.stamp or the log time "
            f"(choose with {arg('time_source')}), so {arg('time')}, {arg('rate')} and "
            f"{arg('time_unit')} do not apply"
        )


# What the storage libraries' messages about damaged files mean, in the user's words.
_DAMAGE_HINTS = (
    (
        "end magic is invalid",
        "the file ends early (no MCAP footer): it is truncated, or was still being written",
    ),
    (
        "index looks damaged",
        "the bag index is damaged or missing: the file is truncated, or was "
        "still being recorded (`rosbag reindex` can repair a ROS 1 bag)",
    ),
    ("malformed", "the SQLite database is damaged or truncated"),
    ("not a database", "the file is not an SQLite database (damaged, or another format)"),
    ("magic", "the file does not start like this format: it is damaged or another format"),
)


def damaged(source: str, exc: BaseException, done: int | None = None) -> InputError:
    """An error naming ``source`` and what is wrong with it.

    Parameters
    ----------
    source : str
        Name of the log.
    exc : BaseException
        What the storage library raised.
    done : int, optional
        How many messages were read before it.

    Returns
    -------
    InputError
    """
    text = str(exc) or type(exc).__name__
    hint = next((h for key, h in _DAMAGE_HINTS if key in text.lower()), None)
    where = f" after {done} messages" if done else ""
    what = f"{hint} ({text})" if hint else text
    return InputError(f"cannot read {source}{where}: {what}")
