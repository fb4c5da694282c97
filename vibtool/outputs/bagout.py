"""Timelines as a ROS 2 bag (mcap storage) that ``ros2 bag play`` publishes with stock types:
each sample field a ``std_msgs/msg/Float64`` topic ``/vibtool/<signal>/<field>``, the spans
``std_msgs/msg/Float64MultiArray`` on ``/vibtool/<signal>/spans`` (``data``: the
:data:`~vibtool.outputs.timelines.SPAN_FIELDS`). Metadata version 8, Jazzy's."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Final, Literal

import numpy as np

from .._version import __version__
from .timelines import (
    FIELDS,
    SPAN_FIELDS,
    SignalTimeline,
    field_units,
    float64_payloads,
    interleave,
)

#: rosbag2 metadata version written (ROS 2 Jazzy's; rosbags writes 8 or 9).
BAG_VERSION: Final[Literal[8]] = 8
#: The type of each sample field's topic.
FLOAT64 = "std_msgs/msg/Float64"
#: The type of the spans' topic.
MULTIARRAY = "std_msgs/msg/Float64MultiArray"


def _qos() -> list:
    from rosbags import interfaces as ros

    zero = ros.QosTime(0, 0)  # 0: the middleware's default (infinite)
    history, reliability = ros.QosHistory.KEEP_LAST, ros.QosReliability.RELIABLE
    durability, liveliness = ros.QosDurability.VOLATILE, ros.QosLiveliness.AUTOMATIC
    return [ros.Qos(history, 10, reliability, durability, zero, zero, liveliness, zero, False)]


def _span_payloads(store, rows: np.ndarray) -> list[bytes]:
    types = store.types
    layout = types["std_msgs/msg/MultiArrayLayout"](
        dim=[
            types["std_msgs/msg/MultiArrayDimension"](
                label=",".join(SPAN_FIELDS), size=len(SPAN_FIELDS), stride=len(SPAN_FIELDS)
            )
        ],
        data_offset=0,
    )
    message = types[MULTIARRAY]
    return [
        bytes(store.serialize_cdr(message(layout=layout, data=row.copy()), MULTIARRAY))
        for row in rows
    ]


def write_bag(
    path: str | Path,
    timelines: Sequence[SignalTimeline],
    *,
    metadata: Mapping[str, str] | None = None,
) -> None:
    """Write ``timelines`` as a ROS 2 bag folder ``path`` (which rosbags creates; the caller
    makes it atomic), ``metadata`` in its ``custom_data`` as ``vibtool.<key>``."""
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    qos = _qos()
    writer = Writer(Path(path), version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
    # zstd chunks inside the MCAP, as `ros2 bag record --storage-preset-profile zstd_fast`:
    # the storage plugin reads them itself, and the bag is a third of the size
    writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    with writer:
        connections = []
        streams: list[tuple[np.ndarray, list[bytes]]] = []
        signals: dict[str, dict[str, str]] = {}
        for timeline in timelines:
            times, samples = timeline.log_times(), timeline.samples()
            units = field_units(timeline.unit)
            for k, field in enumerate(FIELDS):
                topic = f"{timeline.topic}/{field}"
                signals[topic] = {"signal": timeline.signal, "unit": units[field]}
                connections.append(
                    writer.add_connection(topic, FLOAT64, typestore=store, offered_qos_profiles=qos)
                )
                streams.append((times, float64_payloads(samples[:, k])))
            connections.append(
                writer.add_connection(
                    timeline.spans_topic, MULTIARRAY, typestore=store, offered_qos_profiles=qos
                )
            )
            signals[timeline.spans_topic] = {
                "signal": timeline.signal,
                "fields": "|".join(SPAN_FIELDS),
            }
            streams.append(
                (timeline.log_times(spans=True), _span_payloads(store, timeline.span_rows()))
            )
        writer.set_custom_data("vibtool.version", __version__)
        writer.set_custom_data("vibtool.topics", json.dumps(signals, sort_keys=True))
        for key, value in (metadata or {}).items():
            writer.set_custom_data(f"vibtool.{key}", value)
        stamps, owners, payloads = interleave(streams)
        for stamp, who, payload in zip(stamps.tolist(), owners.tolist(), payloads):
            writer.write(connections[who], stamp, payload)
