"""ROS 2 CDR payloads of messages that are a row of float64: built for all rows at once.

The messages vibtool writes (its sample and span types, ``std_msgs/msg/Float64``)
are float64 fields only. Their CDR is the 4-byte encapsulation header (little-endian
CDR) and the fields in order, each at an offset that is a multiple of 8 from
the data's start, so no padding: numpy builds every payload in one pass
instead of a serializer call per message. Tests decode them with rosbags and
``mcap-ros2-support``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CDR_LE_HEADER", "float64_payloads"]

#: Encapsulation: plain CDR, little-endian, no options.
CDR_LE_HEADER = b"\x00\x01\x00\x00"


def float64_payloads(rows: np.ndarray) -> list[bytes]:
    """The CDR payload of each row of ``rows`` (a message of that many float64 fields).

    Parameters
    ----------
    rows : ndarray
        ``(n, k)`` values, or ``(n,)`` for one field.

    Returns
    -------
    list of bytes
        ``n`` payloads of ``4 + 8 k`` bytes.
    """
    values = np.asarray(rows, dtype="<f8")
    if values.ndim == 1:
        values = values[:, None]
    n, k = values.shape
    size = len(CDR_LE_HEADER) + 8 * k
    buffer = np.empty((n, size), dtype=np.uint8)
    buffer[:, : len(CDR_LE_HEADER)] = np.frombuffer(CDR_LE_HEADER, dtype=np.uint8)
    buffer[:, len(CDR_LE_HEADER) :] = np.ascontiguousarray(values).view(np.uint8).reshape(n, 8 * k)
    blob = buffer.tobytes()
    return [blob[i : i + size] for i in range(0, n * size, size)]
