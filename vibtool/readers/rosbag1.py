"""ROS 1 bags (``.bag``, format 2.0): uncompressed, bz2 or lz4 chunks, read with rosbags."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

from ..errors import InputError
from ..series.timeseries import Signal, SignalRequest
from . import _messages as msgs
from .base import source_name

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["MAGIC", "Rosbag1Reader"]

#: The first line of every ROS 1 bag of format 2.0 (the only one rosbags reads).
MAGIC = b"#ROSBAG V2.0\n"


class Rosbag1Reader:
    """ROS 1 bags; types come from the definitions every bag embeds."""

    name = "rosbag1"
    suffixes = (".bag",)

    def sniff(self, head: bytes) -> bool:
        """ROS 1 bags start with ``#ROSBAG V2.0``."""
        return head.startswith(MAGIC)

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:
        """A bag holds messages, not a table: always raises :class:`InputError`."""
        raise msgs.refuse_table(source_name(source), "ROS 1 bag")

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """Read ``request.signal`` (``/topic.field.path``) from the bag.

        Raises
        ------
        InputError
            Unknown topic or field (the message lists what exists), a damaged
            or truncated bag.
        """
        if not isinstance(source, Path):
            raise InputError("a ROS 1 bag cannot be read from standard input; pass the file name")
        return msgs.read_rosbags_signal([source], request, source=str(source))
