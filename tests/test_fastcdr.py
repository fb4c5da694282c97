"""The fast CDR path reads exactly what full rosbags deserialisation reads, or declines.

Every check compares the fast path (through the reader's open log, as a run reads it) with a plain loop of rosbags
``AnyReader`` + ``deserialize`` over the same file: on the real logs in
``shared/realdata`` and on logs written here with the real writers (rosbags'
rosbag2 Writer, sqlite3 and mcap storage; mcap's Writer, chunked with each
compression). Where the fast path must apply (all messages of one
layout), it must not return None.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from bag_helpers import realdata
from hypothesis import given, settings
from hypothesis import strategies as st
from rosbags.highlevel import AnyReader
from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from vibtool.readers.messages._fastcdr import FastField, fast_fields
from vibtool.readers.messages.files import keep_open
from vibtool.readers.messages.rosbag import open_rosbags

HUMBLE = get_typestore(Stores.ROS2_HUMBLE)
WRENCH = "geometry_msgs/msg/WrenchStamped"
FEW = min(40, settings().max_examples)  # each example writes a bag: fewer than the profile's


# --- the reference: rosbags, message by message -------------------------------------------


def reference(storage: Path, default=HUMBLE) -> tuple[dict[str, tuple[list, list]], object]:
    """Per topic, the log times and deserialised messages; and the reader's typestore."""
    topics: dict[str, tuple[list, list]] = {}
    with AnyReader([storage], default_typestore=default) as reader:
        for conn, t, raw in reader.messages():
            times, messages = topics.setdefault(conn.topic, ([], []))
            times.append(t)
            messages.append(reader.deserialize(raw, conn.msgtype))
        return topics, reader.typestore


def fast_field(storage: Path, topic, msgtype, path, typestore) -> FastField | None:
    """The fast path's field of ``storage``, opened as a run opens it."""
    with keep_open(), open_rosbags(storage, str(storage), None) as reader:
        return fast_fields(reader, topic, msgtype, [path], typestore)[0]


def follow(message, path):
    for step in path:
        message = message[step] if isinstance(step, int) else getattr(message, step)
    return message


def numeric_paths(typestore, message, here=()) -> list[tuple]:
    """Every numeric leaf of a deserialised message, arrays element by element."""
    if isinstance(message, (bool, int, float, np.generic)):
        return [here]
    if isinstance(message, np.ndarray):
        return [(*here, i) for i in range(len(message))] if message.dtype.kind in "biuf" else []
    if isinstance(message, list):
        return [p for i, m in enumerate(message) for p in numeric_paths(typestore, m, (*here, i))]
    if hasattr(message, "__msgtype__"):  # the definition's fields, not the constants
        names = [name for name, _ in typestore.get_msgdef(message.__msgtype__).fields]
        return [
            p
            for name in names
            for p in numeric_paths(typestore, getattr(message, name), (*here, name))
        ]
    return []  # strings


def same_floats(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


def assert_matches(got: FastField, times: list[int], messages: list, path: tuple) -> None:
    expected = np.array([float(follow(m, path)) for m in messages])
    log_ns, header_ns, values = got
    assert log_ns.dtype == np.int64 and values.dtype == np.float64
    assert log_ns.tolist() == times
    assert same_floats(values, expected), path
    if type(messages[0]).__dataclass_fields__.get("header") is not None:
        stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in messages]
        assert header_ns.tolist() == stamps
    else:
        assert not header_ns.any()


def check_topics(storage: Path, default=HUMBLE, *, must: bool | set[str] = False) -> dict[str, int]:
    """Compare every numeric leaf of every topic; return how many leaves the fast path read.

    For the topics in ``must`` (all topics when ``must`` is True) it must read every leaf.
    """
    topics, typestore = reference(storage, default)
    fast = {}
    with keep_open(), open_rosbags(storage, str(storage), None) as reader:
        for topic, (times, messages) in topics.items():
            msgtype = type(messages[0]).__msgtype__
            required = must if isinstance(must, bool) else topic in must
            fast[topic] = 0
            for path in numeric_paths(typestore, messages[0]):
                got = fast_fields(reader, topic, msgtype, [path], typestore)[0]
                if got is None:
                    assert not required, (topic, path)
                    continue
                assert_matches(got, times, messages, path)
                fast[topic] += 1
    return fast


# --- real logs ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name",
    [
        "rosbags-rs/test_bag_mcap/test_bag_mcap.mcap",
        "rosbags-rs/test_bag_sqlite3/test_bag_sqlite3.db3",
    ],
)
def test_every_topic_of_the_rosbags_test_bags(name):
    fixed = {
        "/test/geometry_msgs/wrench_stamped",
        "/test/geometry_msgs/twist_stamped",
        "/test/std_msgs/float64",
        "/test/sensor_msgs/imu",
        "/test/sensor_msgs/joint_state",
        "/test/nav_msgs/odometry",
    }
    read = check_topics(realdata(name), must=fixed)
    assert len(read) == 94
    assert read["/test/geometry_msgs/wrench_stamped"] == 2 + 6  # the stamp, force and torque
    assert read["/test/sensor_msgs/joint_state"] == 2 + 9


def test_odometry_in_zstd_chunks():
    read = check_topics(realdata("evo/nav2_turtlebot.mcap"))
    assert read["/odom"] == 2 + 3 + 4 + 36 + 3 + 3 + 36
    assert read["/amcl_pose"] == 2 + 3 + 4 + 36


def test_old_db3_schema_without_definitions():
    storage = realdata("plotjuggler/rosbag2_test/rosbag2_test_0.db3")
    read = check_topics(storage, get_typestore(Stores.ROS2_FOXY), must={"/imu", "/pose"})
    assert read["/imu"] == 2 + 4 + 9 + 3 + 9 + 3 + 9


@pytest.mark.parametrize(
    "name",
    [
        "rosbag2/mcap/cdr_test/cdr_test_0.mcap",
        "rosbag2/sqlite3/cdr_test/cdr_test_0.db3",
        "rosbag2parquet/array_msgs/array_msgs_0.mcap",
        "rosbag2parquet/base_msgs/base_msgs_0.mcap",
        "evo/tf_example/tf_example.db3",
    ],
)
def test_other_real_logs_are_exact_or_declined(name):
    assert check_topics(realdata(name))


def test_declines_what_it_cannot_read():
    storage = realdata("rosbags-rs/test_bag_mcap/test_bag_mcap.mcap")
    twist, kind = "/test/geometry_msgs/twist_stamped", "geometry_msgs/msg/TwistStamped"
    assert fast_field(storage, twist, kind, ("twist", "linear", "x"), HUMBLE) is not None
    assert fast_field(storage, twist, WRENCH, ("wrench", "force", "x"), HUMBLE) is None
    assert fast_field(storage, "/no/such/topic", kind, ("twist", "linear", "x"), HUMBLE) is None
    assert fast_field(storage, twist, kind, ("twist", "linear", "w"), HUMBLE) is None
    assert fast_field(storage, twist, kind, ("header", "frame_id"), HUMBLE) is None
    assert fast_field(storage, twist, kind, ("twist",), HUMBLE) is None
    joints, kind = "/test/sensor_msgs/joint_state", "sensor_msgs/msg/JointState"
    assert fast_field(storage, joints, kind, ("velocity", 2), HUMBLE) is not None
    assert fast_field(storage, joints, kind, ("velocity", 3), HUMBLE) is None  # 3 joints
    assert fast_field(storage, joints, kind, ("velocity", -1), HUMBLE) is None


# --- generated logs ---------------------------------------------------------------------------

TYPES = [
    "std_msgs/msg/Float64",
    "std_msgs/msg/Float32",
    "std_msgs/msg/Int8",
    "std_msgs/msg/Bool",
    "std_msgs/msg/UInt64",
    WRENCH,
    "geometry_msgs/msg/TwistStamped",
    "geometry_msgs/msg/Vector3Stamped",
    "sensor_msgs/msg/Imu",
    "sensor_msgs/msg/JointState",
    "nav_msgs/msg/Odometry",
    "sensor_msgs/msg/BatteryState",
    "tf2_msgs/msg/TFMessage",
    "std_msgs/msg/Float64MultiArray",
]
INTS = {"int8": 8, "int16": 16, "int32": 32, "int64": 64}
ASCII = st.characters(min_codepoint=32, max_codepoint=126)


class Shapes:
    """Lengths of strings and sequences: the same in every message, or drawn anew each time."""

    def __init__(self, draw, fixed: bool):
        self.draw, self.fixed, self.seen = draw, fixed, {}

    def length(self, here: tuple, most: int) -> int:
        if not self.fixed or here not in self.seen:
            self.seen[here] = self.draw(st.integers(0, most))
        return self.seen[here]


def primitive(typ: str, draw):
    if typ == "float64":
        return draw(st.floats(width=64))
    if typ == "float32":
        return draw(st.floats(width=32))
    if typ == "bool":
        return draw(st.booleans())
    if typ.lstrip("u") in INTS:
        bits = INTS[typ.lstrip("u")]
        low, high = (
            (0, 2**bits - 1) if typ.startswith("u") else (-(2 ** (bits - 1)), 2 ** (bits - 1) - 1)
        )
        return draw(st.integers(low, high))
    return draw(st.integers(0, 255))  # byte, char


def random_value(typestore, desc, shapes: Shapes, here: tuple):
    kind, rest = desc
    if kind == Nodetype.BASE:
        if rest[0] == "string":
            size = shapes.length(here, 12)
            return shapes.draw(st.text(ASCII, min_size=size, max_size=size))
        return primitive(rest[0], shapes.draw)
    if kind == Nodetype.NAME:
        return random_message(typestore, rest, shapes, here)
    count = rest[1] if kind == Nodetype.ARRAY else shapes.length(here, 3)
    items = [random_value(typestore, rest[0], shapes, (*here, i)) for i in range(count)]
    sub = rest[0]
    if sub[0] == Nodetype.BASE and sub[1][0] != "string":
        dtype = {"bool": bool, "char": np.uint8, "byte": np.int8}.get(sub[1][0], sub[1][0])
        return np.array(items, dtype=dtype)
    return items


def random_message(typestore, typename: str, shapes: Shapes, here: tuple = ()):
    fields = typestore.get_msgdef(typename).fields
    values = [random_value(typestore, desc, shapes, (*here, name)) for name, desc in fields]
    return typestore.types[typename](*values)


def write_log(
    folder: Path,
    kind: str,
    msgtype: str,
    messages: list,
    typestore=HUMBLE,
    *,
    little_endian: bool = True,
) -> Path:
    """Write ``messages`` on topic ``/t`` with a real writer; return the storage file."""
    payloads = [
        bytes(typestore.serialize_cdr(m, msgtype, little_endian=little_endian)) for m in messages
    ]
    return write_payloads(folder, kind, msgtype, payloads, typestore)


def write_payloads(
    folder: Path,
    kind: str,
    msgtype: str,
    payloads: list[bytes],
    typestore=HUMBLE,
    topic: str = "/t",
) -> Path:
    """Write CDR ``payloads`` on ``topic`` with a real writer; return the storage file."""
    times = [1_600_000_000 * 10**9 + 2_000_000 * i for i in range(len(payloads))]
    if kind.startswith("rosbag2"):
        from rosbags.rosbag2 import StoragePlugin, Writer

        plugin = StoragePlugin.MCAP if kind == "rosbag2-mcap" else StoragePlugin.SQLITE3
        with Writer(folder / "bag", version=9, storage_plugin=plugin) as writer:
            conn = writer.add_connection(topic, msgtype, typestore=typestore)
            for t, data in zip(times, payloads):
                writer.write(conn, t, data)
        return next(p for p in (folder / "bag").iterdir() if p.suffix in (".db3", ".mcap"))
    from mcap.writer import CompressionType, Writer

    path = folder / "log.mcap"
    compression = {"mcap-zstd": CompressionType.ZSTD, "mcap-lz4": CompressionType.LZ4}.get(
        kind, CompressionType.NONE
    )
    with open(path, "wb") as f:
        writer = Writer(f, chunk_size=256, compression=compression)
        writer.start(profile="ros2", library="vibtool tests")
        schema = writer.register_schema(
            msgtype, "ros2msg", typestore.generate_msgdef(msgtype, ros_version=2)[0].encode()
        )
        channel = writer.register_channel(topic, "cdr", schema)
        for seq, (t, data) in enumerate(zip(times, payloads)):
            writer.add_message(channel, log_time=t, data=data, publish_time=t, sequence=seq)
        writer.finish()
    return path


# (unchunked MCAP has no chunk index: the fast path declines it, test_mcap_index_variants)
KINDS = ["rosbag2-sqlite3", "rosbag2-mcap", "mcap-zstd", "mcap-lz4", "mcap-none"]


@settings(max_examples=FEW)
@given(
    data=st.data(),
    msgtype=st.sampled_from(TYPES),
    kind=st.sampled_from(KINDS),
    fixed=st.booleans(),
    count=st.integers(1, 12),
)
def test_generated_logs(tmp_path_factory, data, msgtype, kind, fixed, count):
    shapes = Shapes(data.draw, fixed)
    messages = [random_message(HUMBLE, msgtype, shapes) for _ in range(count)]
    storage = write_log(tmp_path_factory.mktemp("log"), kind, msgtype, messages)
    check_topics(storage, must=fixed)


def wrenches(frames: list[str]) -> list:
    types = HUMBLE.types
    vector, time = types["geometry_msgs/msg/Vector3"], types["builtin_interfaces/msg/Time"]
    return [
        types[WRENCH](
            types["std_msgs/msg/Header"](time(i, 7 * i), frame),
            types["geometry_msgs/msg/Wrench"](
                vector(i + 0.5, -i, 2.0), vector(0.0, 1e-3 * i, -1.0)
            ),
        )
        for i, frame in enumerate(frames)
    ]


@settings(max_examples=FEW)
@given(
    before=st.integers(0, 12),
    after=st.integers(0, 12),
    switch=st.integers(1, 9),
    kind=st.sampled_from(KINDS),
)
def test_frame_id_that_changes_length_mid_topic(tmp_path_factory, before, after, switch, kind):
    messages = wrenches(["f" * before] * switch + ["g" * after] * 10)
    storage = write_log(tmp_path_factory.mktemp("log"), kind, WRENCH, messages)
    read = check_topics(storage, must=before == after)
    assert read["/t"] == (8 if before == after else 0)


@pytest.mark.parametrize("kind", KINDS)
def test_same_length_different_offsets(tmp_path, kind):
    """A string, then a uint8, then padding: one message length, two offsets of the uint8."""
    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register(
        get_types_from_msg("std_msgs/Header header\nuint8 level\n", "test_msgs/msg/Tail")
    )
    tail, header = store.types["test_msgs/msg/Tail"], store.types["std_msgs/msg/Header"]
    stamp = store.types["builtin_interfaces/msg/Time"]
    messages = [tail(header(stamp(i, 0), "a" if i < 5 else "ab"), i) for i in range(10)]
    # rosbags reads up to 3 bytes of padding after the last field: pad to a multiple of 4
    payloads = [bytes(store.serialize_cdr(m, "test_msgs/msg/Tail")) for m in messages]
    payloads = [p + bytes(-len(p) % 4) for p in payloads]
    assert {len(p) for p in payloads} == {20}  # the trap: equal lengths
    storage = write_payloads(tmp_path, kind, "test_msgs/msg/Tail", payloads, store)
    assert fast_field(storage, "/t", "test_msgs/msg/Tail", ("level",), store) is None
    check_topics(storage, store)


@settings(max_examples=FEW)
@given(data=st.data(), index=st.integers(0, 8))
def test_imu_covariance_element(tmp_path_factory, data, index):
    imu = random_message(HUMBLE, "sensor_msgs/msg/Imu", Shapes(data.draw, True))
    messages = [
        type(imu)(
            imu.header,
            imu.orientation,
            np.arange(9.0) * i,
            imu.angular_velocity,
            np.arange(9.0) - i,
            imu.linear_acceleration,
            np.full(9, i / 3),
        )
        for i in range(150)
    ]
    storage = write_log(
        tmp_path_factory.mktemp("log"), "mcap-zstd", "sensor_msgs/msg/Imu", messages
    )
    kind = "sensor_msgs/msg/Imu"
    got = fast_field(storage, "/t", kind, ("orientation_covariance", index), HUMBLE)
    assert got is not None and got[2].tolist() == [float(index * i) for i in range(150)]
    got = fast_field(storage, "/t", kind, ("linear_acceleration_covariance", index), HUMBLE)
    assert got is not None and got[2].tolist() == [i / 3 for i in range(150)]
    assert fast_field(storage, "/t", kind, ("orientation_covariance", 9), HUMBLE) is None


@pytest.mark.parametrize("kind", ["rosbag2-sqlite3", "mcap-none"])
def test_big_endian_cdr_is_declined(tmp_path, kind):
    float64 = "std_msgs/msg/Float64"
    messages = [HUMBLE.types[float64](float(i)) for i in range(5)]
    storage = write_log(tmp_path, kind, float64, messages, little_endian=False)
    assert fast_field(storage, "/t", float64, ("data",), HUMBLE) is None
    topics, _ = reference(storage)
    assert [m.data for m in topics["/t"][1]] == [float(i) for i in range(5)]  # readable


def test_compressed_messages_are_declined(tmp_path):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2.enums import CompressionFormat, CompressionMode

    writer = Writer(tmp_path / "bag", version=9, storage_plugin=StoragePlugin.SQLITE3)
    writer.set_compression(CompressionMode.MESSAGE, CompressionFormat.ZSTD)
    float64 = "std_msgs/msg/Float64"
    with writer:
        conn = writer.add_connection("/t", float64, typestore=HUMBLE)
        for i in range(5):
            writer.write(conn, i, bytes(HUMBLE.serialize_cdr(HUMBLE.types[float64](i), float64)))
    storage = next((tmp_path / "bag").glob("*.db3"))
    assert fast_field(storage, "/t", float64, ("data",), HUMBLE) is None


def test_wrench_topic_among_others_in_one_mcap(tmp_path):
    """Interleaved topics in shared chunks: each topic's own messages, in log-time order."""
    from mcap.writer import CompressionType, Writer

    path, float64 = tmp_path / "two.mcap", "std_msgs/msg/Float64"
    with open(path, "wb") as f:
        writer = Writer(f, chunk_size=1000, compression=CompressionType.LZ4)
        writer.start(profile="ros2", library="vibtool tests")
        channels = {}
        for topic, msgtype in (("/w", WRENCH), ("/f", float64)):
            text = HUMBLE.generate_msgdef(msgtype, ros_version=2)[0].encode()
            schema = writer.register_schema(msgtype, "ros2msg", text)
            channels[topic] = writer.register_channel(topic, "cdr", schema)
        for i, message in enumerate(wrenches(["sensor"] * 200)):
            writer.add_message(
                channels["/w"],
                log_time=10 * i,
                publish_time=0,
                sequence=i,
                data=bytes(HUMBLE.serialize_cdr(message, WRENCH)),
            )
            scalar = HUMBLE.types[float64](-float(i))
            writer.add_message(
                channels["/f"],
                log_time=10 * i + 3,
                publish_time=0,
                sequence=i,
                data=bytes(HUMBLE.serialize_cdr(scalar, float64)),
            )
        writer.finish()
    read = check_topics(path, must=True)
    assert read == {"/w": 8, "/f": 1}
    got = fast_field(path, "/f", float64, ("data",), HUMBLE)
    assert got is not None and got[2].tolist() == [-float(i) for i in range(200)]


@pytest.mark.parametrize(
    ("options", "fast"),
    [
        (
            {
                "index_types": "NONE",
                "repeat_schemas": False,
                "repeat_channels": False,
                "use_statistics": False,
                "use_summary_offsets": False,
            },
            False,
        ),  # no summary
        ({"index_types": "CHUNK"}, False),  # chunk indexes without message indexes
        ({"index_types": "MESSAGE"}, False),  # message indexes, no chunk index: declined
        ({"use_statistics": False}, True),
    ],
)
def test_mcap_index_variants(tmp_path, options, fast):
    """However the MCAP is indexed, fast_field is exact, or declines where it must."""
    from mcap.reader import make_reader
    from mcap.writer import IndexType, Writer

    options = dict(options)
    options["index_types"] = getattr(IndexType, options.pop("index_types", "ALL"))
    path = tmp_path / "log.mcap"
    with open(path, "wb") as f:
        writer = Writer(f, chunk_size=500, **options)
        writer.start(profile="ros2", library="vibtool tests")
        text = HUMBLE.generate_msgdef(WRENCH, ros_version=2)[0].encode()
        channel = writer.register_channel(
            "/t", "cdr", writer.register_schema(WRENCH, "ros2msg", text)
        )
        for i, message in enumerate(wrenches(["base_link"] * 50)):
            writer.add_message(
                channel,
                log_time=1000 * i,
                publish_time=0,
                sequence=i,
                data=bytes(HUMBLE.serialize_cdr(message, WRENCH)),
            )
        writer.finish()
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    assert (summary is None) == ("use_summary_offsets" in options)
    got = fast_field(path, "/t", WRENCH, ("wrench", "force", "x"), HUMBLE)
    assert (got is not None) == fast
    if got is not None:
        assert got[2].tolist() == [i + 0.5 for i in range(50)]
        assert got[0].tolist() == [1000 * i for i in range(50)]


def test_one_topic_on_two_mcap_channels(tmp_path):
    """Two channels (say two publishers) of one topic: their messages merged in log-time order."""
    from mcap.writer import Writer

    path = tmp_path / "two.mcap"
    with open(path, "wb") as f:
        writer = Writer(f, chunk_size=700)
        writer.start(profile="ros2", library="vibtool tests")
        text = HUMBLE.generate_msgdef(WRENCH, ros_version=2)[0].encode()
        schema = writer.register_schema(WRENCH, "ros2msg", text)
        first, second = (writer.register_channel("/w", "cdr", schema) for _ in range(2))
        for i, message in enumerate(wrenches(["left"] * 120)):
            channel, t = (first, 100 + 10 * i) if i % 3 else (second, 85 + 10 * i)
            writer.add_message(
                channel,
                log_time=t,
                publish_time=0,
                sequence=i,
                data=bytes(HUMBLE.serialize_cdr(message, WRENCH)),
            )
        writer.finish()
    assert check_topics(path, must=True) == {"/w": 8}
