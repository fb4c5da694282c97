"""Write small ROS bags and MCAP files with the real writers, and find the real fixtures.

Bags are written with rosbags' writers and serialisers; MCAP files with
``mcap``'s Writer and its ROS 2 / protobuf writers. Nothing here reads logs:
the tests decode independently with rosbags or mcap.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

#: The larger fixture set beside the repository (CI has it; a clone may not). A test of named
#: logs reaches it through :func:`realdata`; one of every shared log lists it (nothing without it).
REALDATA = Path(__file__).resolve().parents[2] / "shared" / "realdata"
#: The few real logs the repository carries, under the same relative paths (tests/data/SOURCES.md).
DATA = Path(__file__).resolve().parent / "data"
#: Set (by .ci/run) where ``REALDATA`` must be present: a missing fixture fails, not skips.
REQUIRE_SHARED = bool(os.environ.get("VIBTOOL_REQUIRE_SHARED"))
STIFF_CSV = Path(__file__).resolve().parents[1] / "sample_data" / "stiff_interaction.csv"

#: 2023-11-14T22:13:20 UTC: epoch times where float seconds lose sub-µs digits.
EPOCH_NS = 1_700_000_000_000_000_000


def realdata(relative: str = "") -> Path:
    """A real log by its path under ``REALDATA``; skip the test if it is not here.

    The shared one where ``../shared`` is beside the repository (CI), else the
    repository's copy in ``DATA`` if it carries one. With no argument, the shared folder
    itself (for a test of all of it). The one way a test reaches ``../shared``, so that a
    clone without it passes with skips; under ``VIBTOOL_REQUIRE_SHARED`` a miss fails.
    """
    for path in (REALDATA / relative, DATA / relative if relative else None):
        if path is not None and path.exists():
            return path
    if REQUIRE_SHARED:
        pytest.fail(f"real fixture {relative or '.'} is missing from {REALDATA}")
    pytest.skip(f"real fixture {relative or REALDATA} is not here (nor in tests/data)")


def humble():
    """The rosbags type store for ROS 2 Humble."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def noetic():
    """The rosbags type store for ROS 1 Noetic."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS1_NOETIC)


def stiff_frame() -> pd.DataFrame:
    """The stiff-interaction sample log (500 Hz): time, force, velocity, desired_velocity."""
    return pd.read_csv(STIFF_CSV)


def _stamp(store, ns: int):
    time_type = store.types["builtin_interfaces/msg/Time"]
    return time_type(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def wrench_message(store, ns: int, fx: float, *, ros1: bool = False):
    """A WrenchStamped with header.stamp ``ns`` and force.x ``fx`` (others fixed)."""
    t = store.types
    header_kw = {"seq": 0} if ros1 else {}
    header = t["std_msgs/msg/Header"](**header_kw, stamp=_stamp(store, ns), frame_id="tool")
    vec = t["geometry_msgs/msg/Vector3"]
    wrench = t["geometry_msgs/msg/Wrench"](
        force=vec(x=fx, y=1.0, z=2.0), torque=vec(x=0.1, y=0.2, z=0.3)
    )
    return t["geometry_msgs/msg/WrenchStamped"](header=header, wrench=wrench)


def joint_state_message(store, ns: int, names: list[str], velocity: list[float], *, ros1=False):
    """A JointState with the joints ``names`` and their ``velocity``."""
    t = store.types
    header_kw = {"seq": 0} if ros1 else {}
    header = t["std_msgs/msg/Header"](**header_kw, stamp=_stamp(store, ns), frame_id="")
    n = len(names)
    return t["sensor_msgs/msg/JointState"](
        header=header,
        name=list(names),
        position=np.arange(n, dtype=np.float64),
        velocity=np.asarray(velocity, dtype=np.float64),
        effort=np.zeros(n),
    )


def stiff_messages(store, *, ros1: bool, log_offset_ns: int):
    """(topic, msgtype, log_ns, message) for the stiff log: /wrench (force), /twist (velocity)."""
    frame = stiff_frame()
    t = store.types
    for time_s, force, velocity in zip(frame["time"], frame["force"], frame["velocity"]):
        ns = EPOCH_NS + round(time_s * 1e9)
        yield (
            "/wrench",
            "geometry_msgs/msg/WrenchStamped",
            ns + log_offset_ns,
            wrench_message(store, ns, float(force), ros1=ros1),
        )
        header_kw = {"seq": 0} if ros1 else {}
        header = t["std_msgs/msg/Header"](**header_kw, stamp=_stamp(store, ns), frame_id="")
        vec = t["geometry_msgs/msg/Vector3"]
        twist = t["geometry_msgs/msg/Twist"](
            linear=vec(x=float(velocity), y=0.0, z=0.0), angular=vec(x=0.0, y=0.0, z=0.0)
        )
        yield (
            "/twist",
            "geometry_msgs/msg/TwistStamped",
            ns + log_offset_ns,
            t["geometry_msgs/msg/TwistStamped"](header=header, twist=twist),
        )


def write_ros2_bag(path: Path, messages, *, storage: str = "sqlite3") -> Path:
    """Write ``(topic, msgtype, log_ns, message)`` tuples as a ROS 2 bag folder at ``path``."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    store = humble()
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    connections = {}
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        for topic, msgtype, log_ns, message in messages:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=store)
            writer.write(connections[topic], log_ns, store.serialize_cdr(message, msgtype))
    return path


def write_ros1_bag(path: Path, messages, *, compression: str | None = None) -> Path:
    """Write ``(topic, msgtype, log_ns, message)`` tuples as a ROS 1 bag at ``path``."""
    from rosbags.rosbag1 import Writer

    store = noetic()
    connections = {}
    writer = Writer(path)
    if compression:
        writer.set_compression(getattr(Writer.CompressionFormat, compression.upper()))
    with writer:
        for topic, msgtype, log_ns, message in messages:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=store)
            writer.write(connections[topic], log_ns, store.serialize_ros1(message, msgtype))
    return path


def stiff_ros2_bag(path: Path, *, storage: str = "sqlite3", log_offset_ns: int = 150_000) -> Path:
    """The stiff-interaction log as a ROS 2 bag (log time = header stamp + ``log_offset_ns``)."""
    return write_ros2_bag(
        path, stiff_messages(humble(), ros1=False, log_offset_ns=log_offset_ns), storage=storage
    )


def stiff_ros1_bag(path: Path, *, log_offset_ns: int = 150_000) -> Path:
    """The stiff-interaction log as a ROS 1 bag."""
    return write_ros1_bag(path, stiff_messages(noetic(), ros1=True, log_offset_ns=log_offset_ns))


def write_json_mcap(path: Path, records: list[tuple[str, int, dict]]) -> Path:
    """An MCAP of JSON messages: ``(topic, log_ns, object)`` each."""
    from mcap.well_known import MessageEncoding, SchemaEncoding
    from mcap.writer import Writer

    with path.open("wb") as handle:
        writer = Writer(handle)
        writer.start(profile="", library="vibtool tests")
        channels: dict[str, int] = {}
        for topic, log_ns, obj in records:
            if topic not in channels:
                schema = writer.register_schema(
                    name=f"{topic.strip('/')}_json",
                    encoding=SchemaEncoding.JSONSchema,
                    data=json.dumps({"type": "object"}).encode(),
                )
                channels[topic] = writer.register_channel(
                    topic=topic, message_encoding=MessageEncoding.JSON, schema_id=schema
                )
            writer.add_message(
                channel_id=channels[topic],
                log_time=log_ns,
                publish_time=log_ns,
                data=json.dumps(obj).encode(),
            )
        writer.finish()
    return path
