"""What to read from a message log (ROS 1 bag, ROS 2 bag, MCAP), and how to say what went wrong."""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Any

from ...errors import InputError, arg, quote
from ...series.request import SignalRequest
from ..base import STDIN_NAME

__all__ = []

_SIGNAL_FORM = "/topic.field.path"
#: Characters of a listing (topics, fields) in one message: with the rest, it fits a terminal.
LISTING_CHARS = 150
#: Characters of one listed item (a name from a damaged log can be any length).
_ITEM_CHARS = 80


def cut_list(items: list[str], budget: int = LISTING_CHARS) -> str:
    """``items`` joined with commas, as many as fit ``budget`` characters, then how many more."""
    shown: list[str] = []
    used = 0
    for item in items:
        text = _item(item)
        if shown and used + len(text) + 2 > budget:
            break
        shown.append(text)
        used += len(text) + 2
    more = len(items) - len(shown)
    return ", ".join(shown) + (f", … ({more} more)" if more else "")


def _item(text: str, limit: int = _ITEM_CHARS) -> str:
    """``text`` as it is, or quoted (and cut) when long or unprintable (a damaged log's name)."""
    return text if len(text) <= limit and text.isprintable() else quote(text, limit)


def format_topics(topics: dict[str, str], budget: int = LISTING_CHARS) -> str:
    """The topics of a log for error messages."""
    return cut_list([f"{name} ({msgtype})" for name, msgtype in sorted(topics.items())], budget)


#: Characters of a whole message that lists topics (the CLI adds ``Error: ``).
_MESSAGE_CHARS = 360


def _budget(source: str) -> int:
    """What a listing may take in a message that names ``source`` twice."""
    return max(60, LISTING_CHARS + 100 - 2 * len(source))


def choose_topic(signal: str | None, topics: dict[str, str], source: str) -> tuple[str, str]:
    """Split ``/topic.field.path`` into a topic of the log and the field path text."""
    if not topics:
        raise InputError(f"{source} holds no topics (no messages), so there is no signal to read")
    if not signal:
        example = next(iter(sorted(topics)))
        raise InputError(
            f"{source} is a message log; choose the signal with {arg('signal', _SIGNAL_FORM)} "
            f"(e.g. {arg('signal', f'{example}.<field>')}; `vibtool topics {source}` lists the "
            f"fields). Its topics are: {format_topics(topics, _budget(source))}"
        )
    text = signal.strip()
    for candidate in (text, "/" + text):
        for topic in sorted(topics, key=len, reverse=True):
            if candidate == topic or candidate.startswith(topic + "."):
                return topic, candidate[len(topic) + 1 :]
    wanted = text.split(".", 1)[0]
    close = difflib.get_close_matches(wanted, list(topics), n=2)
    hint = f" (did you mean {' or '.join(_item(c, 40) for c in close)}?)" if close else ""
    head = f"{source} has no topic {quote(wanted, 40)}{hint}"
    every = f"`vibtool topics {source}` lists them all"
    tail = f". Pass {arg('signal', _SIGNAL_FORM)}"
    # what is left of a terminal-wide line for the listing
    budget = _MESSAGE_CHARS - len(head) - len(tail) - len(every) - 25
    if budget < 40:
        raise InputError(f"{head}; it has {len(topics)} topics ({every}){tail}")
    listed = format_topics(topics, budget)
    every = f" ({every})" if "more)" in listed else ""
    raise InputError(f"{head}; its topics are: {listed}{every}{tail}")


def single_numeric_field(names: list[str], topic: str, msgtype: str) -> str:
    """The one numeric scalar field of a message (``std_msgs/Float64.data``) for a bare topic."""
    if len(names) == 1:
        return names[0]
    raise InputError(
        f"topic {topic} ({msgtype}) has {len(names) or 'no'} numeric fields, so {arg('signal')} "
        f"must name one after the topic, e.g. {topic}.{names[0] if names else 'field'}; its "
        f"numeric fields are: {cut_list(names) or '(none)'}"
    )


def refuse_table(source: Path | Any, kind: str) -> InputError:
    """The error for reading a message log as a table: it is no table."""
    if str(source) == STDIN_NAME:
        return InputError(f"a {kind} cannot be read from standard input; pass the file name")
    return InputError(
        f"{source} is a {kind}, which holds messages on topics, not one table; choose a signal "
        f"with {arg('signal', _SIGNAL_FORM)} (`vibtool topics {source}` lists them)"
    )


def check_request(request: SignalRequest, source: str) -> None:
    """Refuse the CSV time options, which message logs have no use for."""
    if request.time is not None or request.rate is not None or request.time_unit != "auto":
        raise InputError(
            f"{source} is a message log: its times come from header.stamp or the log time "
            f"(choose with {arg('time_source')}), so {arg('time')}, {arg('rate')} and "
            f"{arg('time_unit')} do not apply"
        )
