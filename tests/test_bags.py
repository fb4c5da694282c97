"""ROS 1 and ROS 2 bags: real fixtures, generated bags, messy cases, end to end.

Values read through vibtool are compared with values decoded here directly with
rosbags (``AnyReader`` + ``deserialize`` + attribute access), for every message.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from bag_helpers import (
    EPOCH_NS,
    humble,
    joint_state_message,
    realdata,
    stiff_ros1_bag,
    stiff_ros2_bag,
    wrench_message,
    write_ros1_bag,
    write_ros2_bag,
)
from cli_helpers import STIFF_CSV, assert_clean_error, run

from vibtool.errors import DataError, InputError, VibtoolWarning
from vibtool.readers import open_source, read_signal
from vibtool.series.request import SignalRequest


def read_table(source):
    """A tabular log as its reader reads it (the library has no other way in for tables)."""
    handle, reader = open_source(source)
    return reader.read_table(handle)


def direct(paths: list[Path], topic: str, getter, *, default=None, decode_with=None):
    """Every message of ``topic`` decoded with rosbags, ``getter`` applied to each.

    ``default`` is the type store for bags without definitions; ``decode_with``
    a type store to decode CDR with instead of the bag's own definitions.
    """
    from rosbags.highlevel import AnyReader

    out = []
    with AnyReader(paths, default_typestore=default or humble()) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        for conn, _, raw in reader.messages(connections=connections):
            msg = (
                decode_with.deserialize_cdr(raw, conn.msgtype)
                if decode_with is not None
                else reader.deserialize(raw, conn.msgtype)
            )
            out.append(float(getter(msg)))
    return np.asarray(out)


def read(path, signal: str, **options):
    return read_signal(path, SignalRequest(signal=signal, **options))


# Real logs: (fixture, --signal, topic, decoder of the same field, options).
REAL_FIELDS = [
    (
        "plotjuggler/fake_joint_state.bag",
        "/fake_joints_state.position[2]",
        "/fake_joints_state",
        lambda m: m.position[2],
        {},
    ),
    (
        "plotjuggler/tilt_laser.bag",
        "/imu_data.angular_velocity.z",
        "/imu_data",
        lambda m: m.angular_velocity.z,
        {},
    ),
    (
        "plotjuggler/tilt_laser.bag",
        "/temperature.reading",
        "/temperature",
        lambda m: m.reading,
        {"time_source": "log"},
    ),
    (
        "rosbagjs/example-lz4.bag",
        "/turtle1/pose.linear_velocity",
        "/turtle1/pose",
        lambda m: m.linear_velocity,
        {},
    ),
    (
        "rosbagjs/example-bz2.bag",
        "/turtle2/cmd_vel.linear.x",
        "/turtle2/cmd_vel",
        lambda m: m.linear.x,
        {},
    ),
    ("evo/tf_example.bag", "/tf_static", None, None, {}),
    (
        "plotjuggler/rosbag2_test",
        "/battery.voltage",
        "/battery",
        lambda m: m.voltage,
        {"ros_distro": "foxy"},
    ),
    (
        "plotjuggler/rosbag2_test/rosbag2_test_0.db3",
        "/pose.pose.position.x",
        "/pose",
        lambda m: m.pose.position.x,
        {"ros_distro": "foxy"},
    ),
    (
        "rosbag2/mcap/cdr_test",
        "/test_topic.float64_value",
        "/test_topic",
        lambda m: m.float64_value,
        {},
    ),
    (
        "rosbag2/sqlite3/cdr_test",
        "/array_topic.int32_values[1]",
        "/array_topic",
        lambda m: m.int32_values[1],
        {},
    ),
    (
        "rosbags-rs/test_bag_sqlite3",
        "/test/geometry_msgs/wrench_stamped.wrench.force.x",
        "/test/geometry_msgs/wrench_stamped",
        lambda m: m.wrench.force.x,
        {},
    ),
    (
        "rosbags-rs/test_bag_mcap",
        "/test/sensor_msgs/joint_state.velocity[joint2]",
        "/test/sensor_msgs/joint_state",
        lambda m: m.velocity[list(m.name).index("joint2")],
        {},
    ),
    (
        "rosbags-rs/test_bag_mcap/test_bag_mcap.mcap",
        "/test/std_msgs/float64",
        "/test/std_msgs/float64",
        lambda m: m.data,
        {},
    ),
    (
        "evo/nav2_turtlebot.mcap",
        "/odom.twist.twist.angular.z",
        "/odom",
        lambda m: m.twist.twist.angular.z,
        {},
    ),
    ("evo/tf_example", "/tf_static", None, None, {}),
    ("rosbag2parquet/array_msgs", "/one_shot/joint_state.position[0]", None, None, {}),
]


@pytest.mark.parametrize(
    ("fixture", "signal", "topic", "getter", "options"),
    REAL_FIELDS,
    ids=[f"{r[0]}:{r[1]}" for r in REAL_FIELDS],
)
def test_real_field_equals_direct_decode(fixture, signal, topic, getter, options):
    path = realdata(fixture)
    if topic is None:
        # Topics with one message (or none numeric) open but cannot make a signal.
        with pytest.raises((InputError, DataError)):
            read(path, signal, **options)
        return
    from rosbags.typesys import Stores, get_typestore

    default = get_typestore(Stores.ROS2_FOXY) if "rosbag2_test" in fixture else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", VibtoolWarning)  # gaps in real logs
        got = read(path, signal, **options)
    expected = direct([path], topic, getter, default=default)
    assert got.name == signal
    assert expected.size >= 2
    np.testing.assert_array_equal(got.value, expected)


def test_every_message_of_an_uneven_real_topic_is_read_exactly():
    # The ROS 1 JointState bag: 2725 messages; no resampling, every value checked.
    path = realdata("plotjuggler/fake_joint_state.bag")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", VibtoolWarning)
        got = read(path, "/fake_joints_state.position[4]", time_source="log")
    expected = direct([path], "/fake_joints_state", lambda m: m.position[4])
    assert got.value.size == 2725
    np.testing.assert_array_equal(got.value, expected)


def test_lz4_and_bz2_chunks_give_the_same_values():
    lz4 = realdata("rosbagjs/example-lz4.bag")
    bz2 = realdata("rosbagjs/example-bz2.bag")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", VibtoolWarning)
        a = read(lz4, "/turtle1/pose.x")
        b = read(bz2, "/turtle1/pose.x")
    np.testing.assert_array_equal(a.value, b.value)
    np.testing.assert_array_equal(a.time, b.time)
    np.testing.assert_array_equal(a.value, direct([lz4], "/turtle1/pose", lambda m: m.x))


def test_unsorted_chunks_and_string_topics_say_the_field_is_not_a_number():
    path = realdata("rosbagjs/example-unsorted-chunks.bag")
    with pytest.raises(InputError, match=r"'data' is a string, not a number"):
        read(path, "foo.data")


def test_empty_bag_has_no_signal():
    with pytest.raises(InputError, match="no topics"):
        read(realdata("rosbagjs/no-messages.bag"), "/x.y")


def test_logged_twice_needs_dedupe_with_header_times():
    path = realdata("plotjuggler/tilt_laser.bag")
    with pytest.raises(DataError, match="dedupe=True"):
        read(path, "/velocity.twist.linear.x")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", VibtoolWarning)
        got = read(path, "/velocity.twist.linear.x", dedupe=True)
    assert got.value.size == 356
    assert got.value.min() >= 0.012 and got.value.max() <= 0.615


# --------------------------------------------------------------------------- messy ROS 2


def test_real_qos_mismatch_storage_file_reads_every_message():
    # rosbags yields none of these 10 messages from the folder (metadata.yaml QoS != MCAP
    # channel QoS), so the listing counts none; its storage file read directly has them all.
    folder = realdata("rosbag2/mcap/talker")
    assert direct([folder], "/rosout", lambda m: m.level).size == 0
    expected = direct([folder / "talker.mcap"], "/rosout", lambda m: m.level)
    assert expected.size == 10
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", VibtoolWarning)
        got = read(folder / "talker.mcap", "/rosout.level")
    np.testing.assert_array_equal(got.value, expected)


def _joint_bag(path: Path, n: int = 8) -> Path:
    store = humble()
    names = ["shoulder", "elbow_joint"]
    return write_ros2_bag(
        path,
        [
            (
                "/joint_states",
                "sensor_msgs/msg/JointState",
                EPOCH_NS + k * 10**7,
                joint_state_message(store, EPOCH_NS + k * 10**7, names, [k, 2.0 * k]),
            )
            for k in range(n)
        ],
    )


def test_truncated_definitions_use_the_distribution_type():
    db3 = realdata("rosbag2/sqlite3/talker/talker.db3")
    with pytest.warns(VibtoolWarning, match="truncated"):
        got = read(db3, "/rosout.line")
    expected = direct([db3], "/rosout", lambda m: m.line, decode_with=humble())
    assert expected.size == 10
    np.testing.assert_array_equal(got.value, expected)


def test_split_bag_opens_and_refuses_text_topics():
    with pytest.raises(InputError, match="string, not a number"):
        read(realdata("rosbag2/mcap/wbag"), "AAA.data")


def test_unknown_distribution_lists_the_valid_ones():
    with pytest.raises(InputError, match="humble.*noetic|noetic.*humble"):
        read(realdata("plotjuggler/rosbag2_test"), "/battery.voltage", ros_distro="rolling")


def _half(src: Path, dst: Path) -> Path:
    data = src.read_bytes()
    dst.write_bytes(data[: len(data) // 2])
    return dst


@pytest.mark.parametrize(
    ("fixture", "what"),
    [
        ("plotjuggler/fake_joint_state.bag", "truncated"),
        ("rosbag2/sqlite3/cdr_test/cdr_test_0.db3", "damaged or truncated"),
        ("evo/nav2_turtlebot.mcap", "truncated"),
    ],
)
def test_truncated_file_is_an_error_naming_it(tmp_path, fixture, what):
    src = realdata(fixture)
    cut = _half(src, tmp_path / f"cut{src.suffix}")
    with pytest.raises(InputError, match=what) as info:
        read(cut, "/x.y")
    assert str(cut) in str(info.value)


def test_garbage_with_a_bag_suffix_is_an_error(tmp_path):
    path = tmp_path / "noise.bag"
    path.write_bytes(b"#ROSBAG V2.0\n" + bytes(range(256)) * 4)
    with pytest.raises(InputError, match=str(path)):
        read(path, "/x.y")


def test_folder_without_metadata_is_refused(tmp_path):
    with pytest.raises(InputError, match="without metadata.yaml"):
        read(tmp_path, "/x.y")


def test_bags_are_no_tables():
    with pytest.raises(InputError, match="signal='/topic.field.path'"):
        handle, reader = open_source(realdata("plotjuggler/fake_joint_state.bag"))
        reader.read_table(handle)


# --------------------------------------------------------------------------- generated


def _wrench_log(n: int, step_ns: int, *, ros1=False, log_offset_ns=250_000):
    from bag_helpers import noetic

    store = noetic() if ros1 else humble()
    for k in range(n):
        ns = EPOCH_NS + k * step_ns
        yield (
            "/wrench",
            "geometry_msgs/msg/WrenchStamped",
            ns + log_offset_ns + (k % 3) * 1000,
            wrench_message(store, ns, float(np.sin(k / 7.0)), ros1=ros1),
        )


@pytest.mark.parametrize("kind", ["sqlite3", "mcap", "ros1"])
def test_header_times_are_exact_seconds_since_the_first(tmp_path, kind):
    if kind == "ros1":
        path = write_ros1_bag(tmp_path / "w.bag", _wrench_log(50, 2_000_000, ros1=True))
    else:
        path = write_ros2_bag(tmp_path / "w", _wrench_log(50, 2_000_000), storage=kind)
    got = read(path, "/wrench.wrench.force.x")
    np.testing.assert_array_equal(got.time, np.arange(50) * 2_000_000 / 1e9)
    np.testing.assert_array_equal(got.value, np.sin(np.arange(50) / 7.0))
    assert got.time_name == "/wrench.header.stamp"
    assert any("header.stamp" in n for n in got.notes)
    # t = 0 is the first stamp (EPOCH_NS); the zero is said once, as start_utc, not in a note
    assert got.origin_ns == EPOCH_NS
    assert not any("2023-11-14T22:13:20" in n for n in got.notes)


def test_log_time_source_uses_the_recorder_times(tmp_path):
    path = write_ros2_bag(tmp_path / "w", _wrench_log(30, 2_000_000, log_offset_ns=0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", VibtoolWarning)  # the log times jitter by 1 µs
        got = read(path, "/wrench.wrench.force.x", time_source="log")
    k = np.arange(30)
    np.testing.assert_array_equal(got.time, (k * 2_000_000 + (k % 3) * 1000) / 1e9)
    assert got.time_name == "log_time"
    assert any("log time" in n for n in got.notes)


def test_header_time_source_needs_a_header(tmp_path):
    store = humble()
    vec = store.types["geometry_msgs/msg/Vector3"]
    msgs = [
        ("/v", "geometry_msgs/msg/Vector3", EPOCH_NS + k * 10**6, vec(x=k, y=0.0, z=0.0))
        for k in range(5)
    ]
    path = write_ros2_bag(tmp_path / "v", msgs)
    with pytest.raises(InputError, match="no header.stamp.*time_source='log'"):
        read(path, "/v.x", time_source="header")
    got = read(path, "/v.x")  # auto: the log time, said in a note
    assert any("has no header" in n for n in got.notes)


def test_joint_by_name_follows_the_name_array(tmp_path):
    store = humble()
    orders = [["shoulder", "elbow_joint", "wrist"], ["elbow_joint", "wrist", "shoulder"]]
    msgs = []
    for k in range(6):
        names = orders[k % 2]
        velocity = [10.0 * k + {"shoulder": 1, "elbow_joint": 2, "wrist": 3}[n] for n in names]
        msgs.append(
            (
                "/joint_states",
                "sensor_msgs/msg/JointState",
                EPOCH_NS + k * 10**7,
                joint_state_message(store, EPOCH_NS + k * 10**7, names, velocity),
            )
        )
    path = write_ros2_bag(tmp_path / "j", msgs)
    got = read(path, "/joint_states.velocity[elbow_joint]")
    np.testing.assert_array_equal(got.value, 10.0 * np.arange(6) + 2)
    by_index = read(path, "/joint_states.velocity[0]")
    np.testing.assert_array_equal(by_index.value, [1, 12, 21, 32, 41, 52])
    with pytest.raises(InputError, match=r"message 1 .*'knee' is not in the message's name array"):
        read(path, "/joint_states.velocity[knee]")
    with pytest.raises(InputError, match="index 5 is out of range"):
        read(path, "/joint_states.velocity[5]")


def test_time_options_of_tables_are_refused(tmp_path):
    path = write_ros2_bag(tmp_path / "w", _wrench_log(5, 2_000_000))
    with pytest.raises(InputError, match="time_source"):
        read(path, "/wrench.wrench.force.x", rate=100.0)


def test_errors_list_topics_and_fields(tmp_path):
    path = write_ros2_bag(tmp_path / "w", _wrench_log(5, 2_000_000))
    with pytest.raises(
        InputError,
        match=r"no topic '/wrenh' \(did you mean /wrench\?\).*"
        r"/wrench \(geometry_msgs/msg/WrenchStamped\)",
    ):
        read(path, "/wrenh.wrench.force.x")
    with pytest.raises(InputError, match=r"wrench.force.x, wrench.force.y"):
        read(path, "/wrench.wrench.force.w")
    with pytest.raises(InputError, match="is a message, not a number"):
        read(path, "/wrench.wrench.force")
    with pytest.raises(InputError, match="signal='/topic.field.path'"):
        read_signal(path, SignalRequest())


# --------------------------------------------------------------------------- end to end


@pytest.fixture(scope="module")
def stiff_csv_timeline():
    proc = run("analyze", STIFF_CSV, "--signal", "velocity", "--format", "csv")
    assert proc.returncode == 0, proc.stderr.decode()
    return pd.read_csv(pd.io.common.BytesIO(proc.stdout))


@pytest.mark.parametrize("kind", ["ros2", "ros1"])
def test_analyze_a_bag_gives_the_csv_timeline(tmp_path, stiff_csv_timeline, kind):
    path = (
        stiff_ros2_bag(tmp_path / "stiff")
        if kind == "ros2"
        else stiff_ros1_bag(tmp_path / "stiff.bag")
    )
    proc = run("analyze", path, "--signal", "/twist.twist.linear.x", "--format", "csv")
    assert proc.returncode == 0, proc.stderr.decode()
    timeline = pd.read_csv(pd.io.common.BytesIO(proc.stdout))
    csv = stiff_csv_timeline
    assert len(timeline) == len(csv) == 5001
    for column in ("time", "value", "index_raw", "index", "eta"):
        np.testing.assert_array_equal(timeline[column], csv[column], err_msg=column)
    assert "header.stamp" in proc.stderr.decode()


def test_cli_bad_topic_and_field_are_one_error_line(tmp_path):
    path = write_ros2_bag(tmp_path / "w", _wrench_log(5, 2_000_000))
    line = assert_clean_error(run("analyze", path, "--signal", "/nope.x"))
    assert "/wrench (geometry_msgs/msg/WrenchStamped)" in line
    line = assert_clean_error(run("analyze", path, "--signal", "/wrench.wrench.torque.q"))
    assert "wrench.torque.x" in line and "header.stamp.sec" in line


def test_cli_stream_refuses_a_bag(tmp_path):
    path = write_ros2_bag(tmp_path / "w", _wrench_log(5, 2_000_000))
    line = assert_clean_error(
        run("analyze", path, "--signal", "/wrench.wrench.force.x", "--stream")
    )
    assert "--stream cannot read" in line


def test_cli_truncated_bag_is_one_error_line(tmp_path):
    src = realdata("plotjuggler/fake_joint_state.bag")
    cut = _half(src, tmp_path / "cut.bag")
    line = assert_clean_error(run("analyze", cut, "--signal", "/fake_joints_state.position[0]"))
    assert str(cut) in line


def test_file_list_mismatch_is_a_damaged_folder(tmp_path):
    folder = _joint_bag(tmp_path / "renamed")
    (db3,) = folder.glob("*.db3")
    db3.rename(folder / "recorded_0.db3")  # metadata.yaml still lists the old name
    with pytest.raises(
        InputError, match=r"renamed: its metadata.yaml is damaged.*files are missing"
    ):
        read(folder, "/joint_states.velocity[1]")
    got = read(folder / "recorded_0.db3", "/joint_states.velocity[1]")
    np.testing.assert_array_equal(got.value, 2.0 * np.arange(8))


def test_bad_header_stamps_point_to_the_log_time(tmp_path):
    store = humble()
    msgs = [
        (
            "/wrench",
            "geometry_msgs/msg/WrenchStamped",
            EPOCH_NS + k * 10**6,
            wrench_message(store, EPOCH_NS, float(k)),
        )
        for k in range(6)
    ]  # one stamp for all
    path = write_ros2_bag(tmp_path / "w", msgs)
    with pytest.raises(DataError, match="time_source='log'"):
        read(path, "/wrench.wrench.force.x", time_source="header")
    got = read(path, "/wrench.wrench.force.x", time_source="log")
    np.testing.assert_array_equal(got.value, np.arange(6.0))


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_split_bag_reads_every_file_in_time_order(tmp_path, storage):
    from ruamel.yaml import YAML

    log = list(_wrench_log(30, 2_000_000))
    first = write_ros2_bag(tmp_path / "split", log[:12], storage=storage)
    second = write_ros2_bag(tmp_path / "part", log[12:], storage=storage)
    (part,) = [p for p in second.iterdir() if p.suffix in (".db3", ".mcap")]
    moved = part.rename(first / f"split_1{part.suffix}")
    # metadata.yaml of a bag split in two: both files, the counts summed.
    yaml = YAML()
    meta_path = first / "metadata.yaml"
    meta = yaml.load(meta_path.read_text())
    info = meta["rosbag2_bagfile_information"]
    info["relative_file_paths"].append(moved.name)
    info["message_count"] = 30
    info["topics_with_message_count"][0]["message_count"] = 30
    info["duration"]["nanoseconds"] = 29 * 2_000_000
    with meta_path.open("w") as handle:
        yaml.dump(meta, handle)
    got = read(first, "/wrench.wrench.force.x")
    np.testing.assert_array_equal(got.value, np.sin(np.arange(30) / 7.0))
    np.testing.assert_array_equal(got.time, np.arange(30) * 2_000_000 / 1e9)
    np.testing.assert_array_equal(got.value, direct([first], "/wrench", lambda m: m.wrench.force.x))


def test_bag_without_definitions_says_which_types_were_assumed():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", VibtoolWarning)
        got = read(
            realdata("plotjuggler/rosbag2_test"), "/imu.linear_acceleration.z", ros_distro="foxy"
        )
    assert any("assumed the ROS foxy types" in n for n in got.notes)
