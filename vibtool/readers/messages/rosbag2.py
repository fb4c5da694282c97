"""ROS 2 bags: a folder with ``metadata.yaml``, or a bare ``.db3`` (sqlite3) storage file.

Bare ``.mcap`` storage files are MCAP files; :mod:`vibtool.readers.messages.mcap` reads
them (through rosbags too when every channel is CDR). Bags without type
definitions (old sqlite3 bags) use the ``ros_distro`` type store.

Before rosbags reads a folder, its ``metadata.yaml`` is loaded safely and
checked field by field (:mod:`~vibtool.readers.messages.bagmeta`), and the
framing of its MCAP storage files is checked against their sizes
(:mod:`~vibtool.readers.messages.mcapframe`).
"""

from __future__ import annotations

from pathlib import Path

from ...errors import InputError
from ...series.request import Signal, SignalRequest
from ..base import DamagedLogError
from ._cdrstore import SQLITE_MAGIC
from .bagio import storage_files as folder_storage
from .bagmeta import METADATA, bag_metadata
from .bagread import RosbagsLog
from .mcapframe import MAGIC as MCAP_MAGIC
from .mcapframe import check_mcap
from .reader import MessageReader

__all__ = ["SQLITE_MAGIC", "Rosbag2Reader", "is_bag_folder", "read_rosbag2", "storage_files"]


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
    magic = SQLITE_MAGIC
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
        DamagedLogError
            If its metadata.yaml or the framing of an MCAP storage file is damaged.
        """
        if path.is_dir() and not is_bag_folder(path):
            raise InputError(f"{path} is a folder without metadata.yaml, so it is not a ROS 2 bag")
        if path.is_dir():
            bag_metadata(path)
        else:
            _check_storage_file(path)
        storage = storage_files(path)
        for file in storage:
            if file.suffix == ".mcap" or _head(file) == MCAP_MAGIC:
                check_mcap(file)
        return RosbagsLog(path, storage)


def _head(path: Path) -> bytes:
    try:
        with path.open("rb") as handle:
            return handle.read(len(MCAP_MAGIC))
    except OSError as exc:
        raise DamagedLogError(f"cannot read {path}: {exc.strerror or exc}") from exc


#: Every SQLite database starts with a header of this many bytes.
_SQLITE_HEADER = 100


def _check_storage_file(path: Path) -> None:
    """A bare storage file rosbags can open: a whole SQLite header, and a ``.db3`` name."""
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise DamagedLogError(f"cannot read {path}: {exc.strerror or exc}") from exc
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
