"""ROS 1 bags (``.bag``, format 2.0): uncompressed, bz2 or lz4 chunks, read with rosbags.

Before rosbags reads a bag, its framing is checked against the file's size
(:func:`~vibtool.readers.messages.bag1frame.check_bag1`), so a damaged length
is an error saying so, not a ``MemoryError``.
"""

from __future__ import annotations

from pathlib import Path

from .bag1frame import MAGIC, check_bag1
from .bagread import RosbagsLog
from .reader import MessageReader

__all__ = ["MAGIC", "Rosbag1Reader"]

#: What every ROS 1 bag's first line starts with, whatever its format version.
_ANY_VERSION = b"#ROSBAG V"


class Rosbag1Reader(MessageReader):
    """ROS 1 bags; types come from the definitions every bag embeds."""

    name = "rosbag1"
    kind = "ROS 1 bag"
    magic = MAGIC
    suffixes = (".bag",)
    stdin_refusal = "a ROS 1 bag cannot be read from standard input; pass the file name"

    def sniff(self, head: bytes) -> bool:
        """ROS 1 bags start with ``#ROSBAG V`` (format 2.0 is the one read; others are refused)."""
        return head.startswith(_ANY_VERSION)

    def log(self, path: Path) -> RosbagsLog:
        """The bag, its framing checked, read through rosbags.

        Raises
        ------
        DamagedLogError
            If a length or position the bag declares does not fit the file.
        """
        check_bag1(path)
        return RosbagsLog(path)
