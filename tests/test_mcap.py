"""Plain MCAP files: ros2 (CDR), ros1, json and protobuf encodings.

Files are written with the real writers (``mcap``'s Writer, ``mcap_ros2`` and
``mcap_protobuf``; ROS 1 payloads serialised by rosbags); expected values are
the ones written, or decoded here directly with ``mcap``'s decoders.
"""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from bag_helpers import EPOCH_NS, humble, noetic, realdata, wrench_message, write_json_mcap

from vibtool.errors import InputError, VibtoolWarning
from vibtool.readers import open_source, read_signal
from vibtool.series.request import SignalRequest


def read_table(source):
    """A tabular log as its reader reads it (the library has no other way in for tables)."""
    handle, reader = open_source(source)
    return reader.read_table(handle)


def read(path, signal: str, **options):
    return read_signal(path, SignalRequest(signal=signal, **options))


def _json_records(n: int):
    for k in range(n):
        ns = EPOCH_NS + k * 2_000_000
        yield (
            "/wrench",
            ns + 300_000,
            {
                "header": {
                    "stamp": {"sec": ns // 10**9, "nanosec": ns % 10**9},
                    "frame_id": "tool",
                },
                "wrench": {"force": {"x": 0.5 * k, "y": -1.0, "z": 2.0}},
                "name": ["a", "elbow"] if k % 2 else ["elbow", "a"],
                "velocity": [float(k), 10.0 + k] if k % 2 else [10.0 + k, float(k)],
            },
        )


def test_json_fields_header_time_and_names(tmp_path):
    path = write_json_mcap(tmp_path / "j.mcap", list(_json_records(20)))
    got = read(path, "/wrench.wrench.force.x")
    np.testing.assert_array_equal(got.value, 0.5 * np.arange(20))
    np.testing.assert_array_equal(got.time, np.arange(20) * 2_000_000 / 1e9)
    assert got.time_name == "/wrench.header.stamp"
    elbow = read(path, "/wrench.velocity[elbow]")
    np.testing.assert_array_equal(elbow.value, 10.0 + np.arange(20))
    log = read(path, "/wrench.wrench.force.x", time_source="log")
    assert log.time_name == "log_time"


def test_json_errors_list_the_numeric_fields(tmp_path):
    path = write_json_mcap(tmp_path / "j.mcap", list(_json_records(3)))
    with pytest.raises(InputError, match=r"wrench.force.x, wrench.force.y.*velocity\[2\]"):
        read(path, "/wrench.wrench.torque.x")
    with pytest.raises(InputError, match=r"/wrench \(wrench_json\)"):
        read(path, "/force.x")


def _protobuf_class():
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    proto = descriptor_pb2.FileDescriptorProto(name="vibtool_test.proto", package="vibtool_test")
    field = descriptor_pb2.FieldDescriptorProto
    force = proto.message_type.add(name="Force")
    for number, name in enumerate("xyz", start=1):
        force.field.add(
            name=name, number=number, type=field.TYPE_DOUBLE, label=field.LABEL_OPTIONAL
        )
    sample = proto.message_type.add(name="Sample")
    sample.field.add(
        name="force",
        number=1,
        type=field.TYPE_MESSAGE,
        type_name=".vibtool_test.Force",
        label=field.LABEL_OPTIONAL,
    )
    sample.field.add(name="values", number=2, type=field.TYPE_DOUBLE, label=field.LABEL_REPEATED)
    sample.field.add(name="count", number=3, type=field.TYPE_INT32, label=field.LABEL_OPTIONAL)
    pool = descriptor_pool.DescriptorPool()
    pool.Add(proto)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName("vibtool_test.Sample"))


def test_protobuf_fields_and_log_time(tmp_path):
    from mcap_protobuf.writer import Writer

    sample_cls = _protobuf_class()
    path = tmp_path / "p.mcap"
    with path.open("wb") as handle, Writer(handle) as writer:
        for k in range(15):
            message = sample_cls(count=k)
            message.force.x = 0.25 * k
            message.values.extend([float(k), -float(k)])
            writer.write_message(
                "/sample", message, log_time=EPOCH_NS + k * 10**6, publish_time=EPOCH_NS + k * 10**6
            )
    got = read(path, "/sample.force.x")
    np.testing.assert_array_equal(got.value, 0.25 * np.arange(15))
    np.testing.assert_array_equal(got.time, np.arange(15) * 10**6 / 1e9)
    assert any("no header" in n for n in got.notes)
    np.testing.assert_array_equal(read(path, "/sample.values[1]").value, -np.arange(15.0))
    np.testing.assert_array_equal(read(path, "/sample.count").value, np.arange(15.0))
    with pytest.raises(InputError, match=r"force.x, force.y, force.z, values\[2\], count"):
        read(path, "/sample.torque")


def test_ros1_encoding_with_header_time(tmp_path):
    from mcap.writer import Writer

    store = noetic()
    msgtype = "geometry_msgs/msg/WrenchStamped"
    definition, _md5 = store.generate_msgdef(msgtype)
    path = tmp_path / "r1.mcap"
    with path.open("wb") as handle:
        writer = Writer(handle)
        writer.start(profile="ros1", library="vibtool tests")
        schema = writer.register_schema(
            name="geometry_msgs/WrenchStamped", encoding="ros1msg", data=definition.encode()
        )
        channel = writer.register_channel(
            topic="/wrench", message_encoding="ros1", schema_id=schema
        )
        for k in range(12):
            ns = EPOCH_NS + k * 4_000_000
            data = store.serialize_ros1(wrench_message(store, ns, 1.5 * k, ros1=True), msgtype)
            writer.add_message(
                channel_id=channel, log_time=ns + 10, publish_time=ns, data=bytes(data)
            )
        writer.finish()
    got = read(path, "/wrench.wrench.force.x")
    np.testing.assert_array_equal(got.value, 1.5 * np.arange(12))
    np.testing.assert_array_equal(got.time, np.arange(12) * 4_000_000 / 1e9)
    assert got.time_name == "/wrench.header.stamp"


def _ros2_plain(path, *, with_json: bool):
    from mcap_ros2.writer import Writer

    with path.open("wb") as handle:
        writer = Writer(handle)
        schema = writer.register_msgdef(
            "geometry_msgs/msg/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"
        )
        for k in range(10):
            writer.write_message(
                "/v",
                schema,
                {"x": float(k) ** 2, "y": 0.0, "z": 1.0},
                log_time=EPOCH_NS + k * 10**7,
                publish_time=EPOCH_NS + k * 10**7,
            )
        if with_json:
            # A json channel beside the CDR one: the file is then decoded with mcap.
            from mcap.well_known import MessageEncoding

            channel = writer._writer.register_channel(  # the ROS 2 writer has no json API
                topic="/note", message_encoding=MessageEncoding.JSON, schema_id=0
            )
            writer._writer.add_message(
                channel_id=channel,
                log_time=EPOCH_NS,
                publish_time=0,
                data=json.dumps({"level": 1}).encode(),
            )
        writer.finish()
    return path


@pytest.mark.parametrize("with_json", [False, True], ids=["cdr-only", "mixed"])
def test_ros2_cdr_mcap_without_a_bag(tmp_path, with_json):
    path = _ros2_plain(tmp_path / "v.mcap", with_json=with_json)
    got = read(path, "/v.x")
    np.testing.assert_array_equal(got.value, np.arange(10.0) ** 2)
    np.testing.assert_array_equal(got.time, np.arange(10) * 10**7 / 1e9)


def test_real_turtlebot_equals_mcap_ros2_decoding():
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    path = realdata("evo/nav2_turtlebot.mcap")
    with path.open("rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        expected = np.array(
            [m.twist.twist.linear.x for *_, m in reader.iter_decoded_messages(topics=["/odom"])]
        )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", VibtoolWarning)  # one gap in the log
        got = read(path, "/odom.twist.twist.linear.x")
    assert expected.size == 2639
    np.testing.assert_array_equal(got.value, expected)
    assert -0.053 < got.value.min() and got.value.max() <= 0.5


def test_unknown_encoding_is_refused(tmp_path):
    from mcap.writer import Writer

    path = tmp_path / "c.mcap"
    with path.open("wb") as handle:
        writer = Writer(handle)
        writer.start(profile="", library="vibtool tests")
        channel = writer.register_channel(topic="/c", message_encoding="cbor", schema_id=0)
        for k in range(3):
            writer.add_message(channel_id=channel, log_time=k, publish_time=k, data=b"\xa0")
        writer.finish()
    with pytest.raises(InputError, match="'cbor'.*cdr, ros1, json, protobuf"):
        read(path, "/c.x")


def test_truncated_mcap_names_the_file(tmp_path):
    full = write_json_mcap(tmp_path / "j.mcap", list(_json_records(50)))
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(full.read_bytes()[:-30])
    with pytest.raises(InputError, match=r"cut\.mcap.*truncated"):
        read(cut, "/wrench.wrench.force.x")


def test_mcap_is_no_table(tmp_path):
    path = write_json_mcap(tmp_path / "j.mcap", list(_json_records(3)))
    with pytest.raises(InputError, match="MCAP file"):
        read_table(path)


def test_mcap_without_summary_is_read_by_scanning(tmp_path):
    from mcap.writer import IndexType, Writer

    from vibtool.readers import inventory

    store = humble()
    vec = store.types["geometry_msgs/msg/Vector3"]
    path = tmp_path / "nosummary.mcap"
    with path.open("wb") as handle:
        writer = Writer(
            handle,
            repeat_channels=False,
            repeat_schemas=False,
            use_statistics=False,
            index_types=IndexType.NONE,
            use_summary_offsets=False,
        )
        writer.start(profile="ros2", library="vibtool tests")
        schema = writer.register_schema(
            name="geometry_msgs/msg/Vector3",
            encoding="ros2msg",
            data=b"float64 x\nfloat64 y\nfloat64 z\n",
        )
        channel = writer.register_channel(topic="/v", message_encoding="cdr", schema_id=schema)
        for k in range(6):
            data = store.serialize_cdr(vec(x=k / 4, y=0.0, z=0.0), "geometry_msgs/msg/Vector3")
            writer.add_message(
                channel_id=channel, log_time=EPOCH_NS + k * 10**6, publish_time=0, data=bytes(data)
            )
        writer.finish()
    np.testing.assert_array_equal(read(path, "/v.x").value, np.arange(6) / 4)
    (topic,) = inventory(path).topics
    assert (topic.name, topic.timing.count) == ("/v", 6)
    assert [f.path for f in topic.fields] == ["x", "y", "z"]
