"""ROS 2 bags: a folder with ``metadata.yaml``, or a bare ``.db3`` (sqlite3) storage file.

Bare ``.mcap`` storage files are MCAP files; :mod:`vibtool.readers.messages.mcap` reads
them (through rosbags too when every channel is CDR). Bags without type
definitions (old sqlite3 bags) use the ``ros_distro`` type store.
"""

from __future__ import annotations

from pathlib import Path

from ...errors import InputError
from ...series.request import Signal, SignalRequest
from ._cdrstore import SQLITE_MAGIC
from .bagio import storage_files as folder_storage
from .bagread import RosbagsLog
from .reader import MessageReader

__all__ = ["SQLITE_MAGIC", "Rosbag2Reader", "is_bag_folder", "read_rosbag2", "storage_files"]

#: The file every ROS 2 bag folder holds.
METADATA = "metadata.yaml"


def is_bag_folder(path: Path) -> bool:
    """True if ``path`` is a folder holding a ROS 2 bag's ``metadata.yaml``.

    Parameters
    ----------
    path : Path
        Any path.

    Returns
    -------
    bool
    """
    return path.is_dir() and (path / METADATA).is_file()


def storage_files(path: Path) -> list[Path]:
    """The storage files of a ROS 2 bag.

    Parameters
    ----------
    path : Path
        A bag folder or a storage file.

    Returns
    -------
    list of Path
        A folder's storage files (as its metadata.yaml lists them), or ``[path]``.
    """
    return folder_storage(path) if path.is_dir() else [path]


def read_rosbag2(path: Path, request: SignalRequest) -> Signal:
    """Read ``request.signal`` from a ROS 2 bag folder or storage file.

    Parameters
    ----------
    path : Path
        A bag folder or a ``.db3`` file.
    request : SignalRequest
        The signal (``/topic.field.path``) and the cleaning options.

    Returns
    -------
    Signal

    Raises
    ------
    InputError
        Unknown topic or field (the message lists what exists), a damaged
        file, a folder without metadata.yaml.
    """
    return Rosbag2Reader().read_signal(path, request)


class Rosbag2Reader(MessageReader):
    """ROS 2 bags: folders (see :func:`is_bag_folder`) and ``.db3`` files."""

    name = "rosbag2"
    kind = "ROS 2 bag"
    suffixes = (".db3",)
    folder_marker = METADATA
    stdin_refusal = "a ROS 2 bag cannot be read from standard input; pass its path"

    def sniff(self, head: bytes) -> bool:
        """sqlite3 storage files start with the SQLite header."""
        return head.startswith(SQLITE_MAGIC)

    def log(self, path: Path) -> RosbagsLog:
        """The bag, read through rosbags, with its storage files for the fast path.

        Raises
        ------
        InputError
            If ``path`` is a folder without metadata.yaml.
        """
        if path.is_dir() and not is_bag_folder(path):
            raise InputError(f"{path} is a folder without metadata.yaml, so it is not a ROS 2 bag")
        return RosbagsLog(path, storage_files(path))
