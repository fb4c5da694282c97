"""ROS 1 bags (``.bag``, format 2.0): uncompressed, bz2 or lz4 chunks, read with rosbags."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from .reader import MessageReader

if TYPE_CHECKING:
    from .bagread import RosbagsLog

__all__ = ["Rosbag1Reader"]

#: The first line of every ROS 1 bag of format 2.0 (the only one rosbags reads).
MAGIC = b"#ROSBAG V2.0\n"


class Rosbag1Reader(MessageReader):
    """ROS 1 bags; types come from the definitions every bag embeds."""

    name = "rosbag1"
    kind = "ROS 1 bag"
    magic = MAGIC
    suffixes = (".bag",)
    stdin_refusal = "a ROS 1 bag cannot be read from standard input; pass the file name"

    def sniff(self, head: bytes) -> bool:
        """ROS 1 bags start with ``#ROSBAG V`` (format 2.0 is the one read; others are refused)."""
        return head.startswith(b"#ROSBAG V")

    def log(self, path: Path) -> RosbagsLog:
        """The bag, read through rosbags."""
        from .bagread import RosbagsLog  # here: only a bag loads it

        return RosbagsLog(path)
