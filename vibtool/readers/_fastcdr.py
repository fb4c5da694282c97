"""Fast extraction of one numeric field from raw ROS 2 CDR messages.

Placeholder: the real implementation reads fixed-length messages at a fixed
byte offset with numpy and verifies against full deserialisation.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["FastField", "fast_field"]


@dataclass(frozen=True)
class FastField:
    """One field of every message of a topic, in storage order.

    Attributes
    ----------
    log_ns : ndarray of int64
        When each message was logged (ns since the epoch).
    header_ns : ndarray of int64 or None
        ``header.stamp`` of each message in ns, when the type has a header.
    values : ndarray of float64
        The field of each message.
    """

    log_ns: np.ndarray
    header_ns: np.ndarray | None
    values: np.ndarray


def fast_field(
    storage: Path, topic: str, msgtype: str, path: tuple[str | int, ...], typestore: Any
) -> FastField | None:
    """The field at ``path`` of every message on ``topic`` of a ``.db3`` or ``.mcap`` file.

    Returns None when the fast path does not apply (messages of different byte
    lengths, compression it cannot read, a path through a sequence, ...); the
    caller then deserialises every message.
    """
    return None
