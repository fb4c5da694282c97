"""ROS 2 bags: a folder with ``metadata.yaml``, or a bare ``.db3`` (sqlite3) storage file.

Bare ``.mcap`` storage files are MCAP files; :mod:`vibtool.readers.mcap` reads
them and hands pure-CDR files back to :func:`read_rosbag2`. Bags without type
definitions (old sqlite3 bags) use the ``--ros-distro`` type store.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

from ..errors import InputError
from ..series.timeseries import Signal, SignalRequest
from . import _messages as msgs
from .base import source_name

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["SQLITE_MAGIC", "Rosbag2Reader", "is_bag_folder", "read_rosbag2", "storage_files"]

#: The first bytes of every SQLite 3 database.
SQLITE_MAGIC = b"SQLite format 3\x00"


def is_bag_folder(path: Path) -> bool:
    """True if ``path`` is a folder holding a ROS 2 bag's ``metadata.yaml``."""
    return path.is_dir() and (path / "metadata.yaml").is_file()


def storage_files(path: Path) -> list[Path]:
    """The storage files of a bag folder (as its metadata.yaml lists them), or ``[path]``."""
    return msgs.storage_files(path) if path.is_dir() else [path]


def read_rosbag2(path: Path, request: SignalRequest) -> Signal:
    """Read ``request.signal`` from a ROS 2 bag folder or storage file.

    Raises
    ------
    InputError
        Unknown topic or field (the message lists what exists), a damaged
        file, a folder without metadata.yaml.
    """
    if path.is_dir() and not is_bag_folder(path):
        raise InputError(f"{path} is a folder without metadata.yaml, so it is not a ROS 2 bag")
    return msgs.read_rosbags_signal([path], request, source=str(path), storage=storage_files(path))


class Rosbag2Reader:
    """ROS 2 bags: folders (see :func:`is_bag_folder`) and ``.db3`` files."""

    name = "rosbag2"
    suffixes = (".db3",)

    def sniff(self, head: bytes) -> bool:
        """sqlite3 storage files start with the SQLite header."""
        return head.startswith(SQLITE_MAGIC)

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:
        """A bag holds messages, not a table: always raises :class:`InputError`."""
        raise msgs.refuse_table(source_name(source), "ROS 2 bag")

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """Read ``request.signal`` (``/topic.field.path``); see :func:`read_rosbag2`."""
        if not isinstance(source, Path):
            raise InputError("a ROS 2 bag cannot be read from standard input; pass its path")
        return read_rosbag2(source, request)
