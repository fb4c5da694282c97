"""Lines of delimited text logs: blank and comment lines, the header, the delimiter.

Shared by the offline reader (:mod:`vibtool.readers.tabular.csv`), the stream
(:mod:`vibtool.readers.tabular.csv_stream`) and ``ros2 topic echo --csv`` input
(:mod:`vibtool.readers.tabular.ros2_csv`), so that they read the same lines alike
(the bytes became these lines in :mod:`~vibtool.readers.tabular.decoding`).
Leading blank lines and lines starting with ``#`` are skipped; the next line is
the header, and the delimiter is decided from it and at most
:data:`SNIFF_LINES` lines after it.
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Sequence

from ...errors import InputError

__all__ = [
    "COMMENT",
    "DELIMITERS",
    "SNIFF_LINES",
    "detect_delimiter",
    "find_delimiter",
    "find_header",
    "head",
    "header_delimiters",
    "is_blank",
    "is_comment",
    "no_header_error",
    "sample_lines",
]

#: The candidate field delimiters (besides runs of whitespace).
DELIMITERS = ",;\t|"
#: Non-blank lines after the header that an ambiguous delimiter is guessed from.
SNIFF_LINES = 64
#: Leading lines starting with this (after spaces) are comments, skipped.
COMMENT = "#"
_QUOTED = re.compile(r'"[^"]*"')


# --------------------------------------------------------------------------- lines


def is_blank(line: str) -> bool:
    """True for a line the CSV parser skips: nothing but spaces, tabs and line ends.

    Parameters
    ----------
    line : str

    Returns
    -------
    bool
    """
    return not line.strip(" \t\r\n")


def is_comment(line: str) -> bool:
    """True for a comment line: its first non-space character is ``#``.

    Parameters
    ----------
    line : str

    Returns
    -------
    bool
    """
    return line.lstrip(" \t").startswith(COMMENT)


def find_header(lines: Sequence[str]) -> int | None:
    """Index in ``lines`` of the header: the first line neither blank nor a comment.

    Parameters
    ----------
    lines : sequence of str
        The first lines of a log; a byte-order mark at the start of the first
        is ignored.

    Returns
    -------
    int or None
        None if there is no such line (yet).
    """
    for i, line in enumerate(lines):
        text = line.lstrip("\ufeff") if i == 0 else line
        if not is_blank(text) and not is_comment(text):
            return i
    return None


def sample_lines(lines: Sequence[str]) -> list[str]:
    """The first :data:`SNIFF_LINES` non-blank ``lines``, without their line ends.

    Parameters
    ----------
    lines : sequence of str

    Returns
    -------
    list of str
    """
    return [line.rstrip("\r\n") for line in lines if not is_blank(line)][:SNIFF_LINES]


def no_header_error(source: str, *, comments: bool) -> InputError:
    """The error for a log without a header row (empty, or comments only).

    Parameters
    ----------
    source : str
        File name for the message.
    comments : bool
        Whether the log had comment lines.

    Returns
    -------
    InputError
    """
    if comments:
        return InputError(f"{source} has only comment lines (starting with #), no header row")
    return InputError(f"{source} is empty")


# --------------------------------------------------------------------------- delimiter


def header_delimiters(header: str) -> list[str]:
    """The candidate delimiters ``,;\\t|`` found in ``header`` outside double quotes.

    Parameters
    ----------
    header : str
        The header line.

    Returns
    -------
    list of str
    """
    outside = _QUOTED.sub("", header)
    return [d for d in DELIMITERS if d in outside]


def find_delimiter(header: str, after: Sequence[str]) -> str | None:
    """The delimiter of a file with this header and these (non-blank) lines after it.

    Parameters
    ----------
    header : str
        The header line, without its line end.
    after : sequence of str
        Lines after it (see :func:`sample_lines`), used only when the header
        holds several candidates.

    Returns
    -------
    str or None
        None for runs of whitespace.
    """
    found = header_delimiters(header)
    if len(found) == 1:
        return found[0]
    if not found:
        return None if len(header.split()) > 1 else ","
    # Several candidates in the header, e.g. "time;vel, m/s": the lines decide.
    sample = "\n".join([header, *after])
    try:
        sniffed = csv.Sniffer().sniff(sample, delimiters=DELIMITERS).delimiter
    except csv.Error:
        sniffed = None
    if sniffed in found:
        return sniffed
    outside = _QUOTED.sub("", header)
    return max(found, key=outside.count)


def detect_delimiter(text: str) -> str | None:
    """The field delimiter of ``text``, or None for runs of whitespace.

    Only the header (the first line neither blank nor a ``#`` comment) and the
    :data:`SNIFF_LINES` non-blank lines after it are looked at. If exactly one
    of ``,;\\t|`` appears in the header outside quotes, that is it; if several
    do, ``csv.Sniffer`` picks among them from those lines (else the one found
    most often in the header wins); a header with none is split on whitespace
    if that gives several names.

    Parameters
    ----------
    text : str
        A whole log, or its start.

    Returns
    -------
    str or None
    """
    found = head(text)
    if found is None:
        return ","
    _, header, after = found
    return find_delimiter(header.lstrip("\ufeff").rstrip("\r\n"), sample_lines(after))


def head(text: str) -> tuple[int, str, list[str]] | None:
    """Where the header of ``text`` is, and the lines after it that the dialect is read from.

    Parameters
    ----------
    text : str
        A whole log.

    Returns
    -------
    tuple of (int, str, list of str), or None
        ``(offset, header line, up to SNIFF_LINES non-blank lines after it)``:
        ``offset`` is where the header line starts in ``text``; lines keep their
        ends. None if ``text`` has no header line.
    """
    lines = io.StringIO(text)
    offset = 0
    for line in lines:
        if find_header([line.lstrip("\ufeff") if offset == 0 else line]) == 0:
            break
        offset += len(line)
    else:
        return None
    after: list[str] = []
    for more in lines:
        if not is_blank(more):
            after.append(more)
            if len(after) >= SNIFF_LINES:
                break
    return offset, line, after
