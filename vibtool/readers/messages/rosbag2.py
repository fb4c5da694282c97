"""ROS 2 bags: a folder with ``metadata.yaml``, or a bare ``.db3`` (sqlite3) storage file."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ...errors import InputError
from ..base import DamagedLogError
from ._cdrstore import SQLITE_MAGIC
from .reader import MessageReader

if TYPE_CHECKING:
    from .bagread import RosbagsLog

__all__ = ["Rosbag2Reader"]

#: The file every ROS 2 bag folder holds.
METADATA = "metadata.yaml"
#: Every SQLite database starts with a header of this many bytes.
_SQLITE_HEADER = 100


def is_bag_folder(path: Path) -> bool:
    """True if ``path`` is a folder holding a ROS 2 bag's ``metadata.yaml``."""
    return path.is_dir() and (path / METADATA).is_file()


class Rosbag2Reader(MessageReader):
    """ROS 2 bags: folders (see :func:`is_bag_folder`) and ``.db3`` files."""

    name = "rosbag2"
    kind = "ROS 2 bag"
    magic = SQLITE_MAGIC
    suffixes = (".db3",)
    folder_marker = METADATA
    stdin_refusal = "a ROS 2 bag cannot be read from standard input; pass its path"

    def sniff(self, head: bytes) -> bool:
        """sqlite3 storage files start with the SQLite header."""
        return head.startswith(SQLITE_MAGIC)

    def log(self, path: Path) -> RosbagsLog:
        """The bag, read through rosbags."""
        from .bagread import RosbagsLog  # here: only a bag loads it

        if path.is_dir():
            if not is_bag_folder(path):
                raise InputError(
                    f"{path} is a folder without metadata.yaml, so it is not a ROS 2 bag"
                )
            return RosbagsLog(path)
        size = path.stat().st_size
        if size < _SQLITE_HEADER:
            raise DamagedLogError(
                f"cannot read {path}: it is {size} bytes, shorter than the {_SQLITE_HEADER}-byte "
                f"header every SQLite database starts with: the file is truncated"
            )
        if path.suffix.lower() != ".db3":
            raise InputError(
                f"{path} is a ROS 2 bag's SQLite storage file, which rosbags reads only under a "
                f"name ending .db3: copy or link it as {path.with_suffix('.db3').name}"
            )
        return RosbagsLog(path)
