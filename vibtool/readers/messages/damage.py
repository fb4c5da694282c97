"""Damaged message logs: the exceptions each decoder raises on bad bytes, and the error vibtool gives."""

from __future__ import annotations

import functools
import struct
from collections.abc import Iterable, Iterator
from typing import TypeVar

from ...errors import quote
from ..base import DamagedLogError

__all__ = []

_T = TypeVar("_T")

#: Characters of a library's own message that an error quotes.
LIBRARY_TEXT_LIMIT = 80
#: Longer topic names and message types are no ROS names (ROS 2 allows 255 characters):
#: a damaged log's, which messages would otherwise quote whole.
MAX_NAME_CHARS = 1024

#: What pure-Python parsers raise when the bytes they index do not hold what they expect.
BUILTIN_PARSE_ERRORS: tuple[type[Exception], ...] = (
    struct.error,
    UnicodeDecodeError,
    EOFError,
    AssertionError,
    IndexError,
    KeyError,
    ValueError,
    TypeError,
    OverflowError,
)


_NOT_YAML = (
    "its metadata.yaml is not valid YAML: rewrite it, or read the storage file in its folder "
    "directly"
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
    (
        "bag version",
        "vibtool (through rosbags) reads ROS 1 bags of format 2.0 only (`rosbag fix` "
        "converts older ones)",
    ),
    ("could not load yaml", _NOT_YAML),
    (
        "storage plugin",
        "its metadata.yaml names a storage other than sqlite3 or mcap (the two rosbags "
        "reads): fix its storage_identifier",
    ),
    (
        "bag metadata",
        "its metadata.yaml is damaged: fix it, or read the storage file in its folder directly",
    ),
    (
        "metadata key is missing",
        "its metadata.yaml lacks a field: fix it, or read the storage file in its folder directly",
    ),
    ("not a database", "the file is not an SQLite database (damaged, or another format)"),
    ("magic", "the file does not start like this format: it is damaged or another format"),
)


def library_text(exc: BaseException) -> str:
    """What a library said about ``exc``, cut to fit a message."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= LIBRARY_TEXT_LIMIT else quote(text, LIBRARY_TEXT_LIMIT)


def damaged(source: str, exc: BaseException, done: int | None = None) -> DamagedLogError:
    """An error naming ``source`` and what is wrong with it."""
    text = library_text(exc)
    raw = " ".join(str(exc).split()).lower()
    hint = next((h for key, h in _DAMAGE_HINTS if key in raw), None)
    if _from_yaml(exc):  # what ruamel's constructors raise (rosbags catches only YAMLError)
        why = str(exc).split(";")[0]
        if "integer string conversion" in why:
            why = "an integer of more than 4300 digits"
        text, hint = quote(why), _NOT_YAML
    where = f" after {done} messages" if done else ""
    what = (
        f"{hint} ({text})" if hint else f"it is damaged or truncated: {type(exc).__name__}: {text}"
    )
    return DamagedLogError(f"cannot read {source}{where}: {what}")


def _from_yaml(exc: BaseException) -> bool:
    """``exc`` was raised inside ruamel.yaml (loading a metadata.yaml)."""
    tb = exc.__traceback__
    while tb is not None:
        if "ruamel" in tb.tb_frame.f_code.co_filename:
            return True
        tb = tb.tb_next
    return False


def guarded(
    items: Iterable[_T], source: str, errors: tuple[type[BaseException], ...]
) -> Iterator[_T]:
    """``items``, with the decoder ``errors`` raised while producing one made a :class:`DamagedLogError`."""
    iterator = iter(items)
    done = 0
    while True:
        try:
            item = next(iterator)
        except StopIteration:
            return
        except errors as exc:
            raise damaged(source, exc, done) from exc
        done += 1
        yield item


def _decompression_errors() -> list[type[Exception]]:
    errors: list[type[Exception]] = [OSError, RuntimeError]  # bz2 and lz4 raise these
    try:
        import zstandard

        errors.append(zstandard.ZstdError)
    except ImportError:  # then nothing decodes zstd chunks, and nothing raises its error
        pass
    try:
        from backports import zstd  # what rosbags decompresses zstd with before Python 3.14

        errors.append(zstd.ZstdError)
    except ImportError:
        pass
    return errors


@functools.cache
def rosbags_errors() -> tuple[type[Exception], ...]:
    """What rosbags (and apsw, the decompressors under it) raise on a damaged bag or MCAP."""
    import apsw
    from rosbags.highlevel import AnyReaderError
    from rosbags.rosbag1 import ReaderError as Rosbag1Error
    from rosbags.rosbag2 import ReaderError as Rosbag2Error
    from rosbags.serde import SerdeError
    from rosbags.typesys import TypesysError

    own = (AnyReaderError, Rosbag1Error, Rosbag2Error, SerdeError, TypesysError)
    return (*own, apsw.Error, *_decompression_errors(), *BUILTIN_PARSE_ERRORS)


@functools.cache
def cdr_errors() -> tuple[type[Exception], ...]:
    """What deserialising one message's bytes with rosbags raises when they do not fit its type."""
    from rosbags.highlevel import AnyReaderError
    from rosbags.serde import SerdeError

    return (AnyReaderError, SerdeError, *BUILTIN_PARSE_ERRORS)


@functools.cache
def mcap_errors() -> tuple[type[Exception], ...]:
    """What ``mcap`` and its message decoders (ROS 1, ROS 2, protobuf, JSON) raise on bad bytes."""
    from google.protobuf.message import DecodeError  # type: ignore[import-untyped]
    from mcap.exceptions import McapError

    # mcap-ros1's, mcap-ros2's and mcap-protobuf's own errors derive from McapError
    return (McapError, DecodeError, *_decompression_errors(), *BUILTIN_PARSE_ERRORS)
