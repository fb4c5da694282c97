"""``vibtool topics``: what every real bag and MCAP holds, as its SOURCES.md says."""

from __future__ import annotations

import io
import json
import math
import warnings

import pytest
from bag_helpers import realdata, write_json_mcap
from cli_helpers import SAMPLE, assert_clean_error, run

from vibtool.cli.topics import format_inventory
from vibtool.errors import InputError, VibtoolWarning
from vibtool.outputs.progress import Progress
from vibtool.readers import inventory

J = "sensor_msgs/msg/JointState"
S = "std_msgs/msg/String"
TF2 = "tf2_msgs/msg/TFMessage"

# Topic -> (type, count) exactly as SOURCES.md lists them.
EXPECTED = {
    "plotjuggler/fake_joint_state.bag": {"/fake_joints_state": (J, 2725)},
    "plotjuggler/tilt_laser.bag": {
        "/velocity": ("geometry_msgs/msg/TwistStamped", 712),
        "/imu_data": ("sensor_msgs/msg/Imu", 356),
        "/gravity_vector": ("geometry_msgs/msg/Vector3Stamped", 356),
        "/magnetic_vector": ("geometry_msgs/msg/Vector3Stamped", 356),
        "/temperature": ("xsens_mtig/msg/Thermistor", 712),
        "/info_gps": ("xsens_mtig/msg/GPSInfoStatus2", 356),
        "/position_gps": ("sensor_msgs/msg/NavSatFix", 356),
        "/tf": ("tf/msg/tfMessage", 711),
        "/scan": ("sensor_msgs/msg/LaserScan", 178),
    },
    "plotjuggler/rosbag2_test": {
        "/imu": ("sensor_msgs/msg/Imu", 1565),
        "/battery": ("sensor_msgs/msg/BatteryState", 1565),
        "/pose": ("geometry_msgs/msg/PoseStamped", 1565),
        "/parameter_events": ("rcl_interfaces/msg/ParameterEvent", 0),
        "/rosout": ("rcl_interfaces/msg/Log", 0),
    },
    "rosbagjs/example-unsorted-chunks.bag": {"foo": (S, 3)},
    "rosbagjs/no-messages.bag": {},
    "rosbag2/mcap/cdr_test": {
        "/test_topic": ("test_msgs/msg/BasicTypes", 3),
        "/array_topic": ("test_msgs/msg/Arrays", 4),
    },
    "rosbag2/sqlite3/cdr_test": {
        "/test_topic": ("test_msgs/msg/BasicTypes", 3),
        "/array_topic": ("test_msgs/msg/Arrays", 4),
    },
    "rosbag2/mcap/talker": {
        "/topic": (S, 10),
        "/rosout": ("rcl_interfaces/msg/Log", 10),
        "/parameter_events": ("rcl_interfaces/msg/ParameterEvent", 0),
    },
    "rosbag2/sqlite3/talker": {
        "/topic": (S, 10),
        "/rosout": ("rcl_interfaces/msg/Log", 10),
        "/parameter_events": ("rcl_interfaces/msg/ParameterEvent", 0),
    },
    "evo/nav2_turtlebot.mcap": {
        "/odom": ("nav_msgs/msg/Odometry", 2639),
        "/tf": (TF2, 5422),
        "/tf_static": (TF2, 1),
        "/amcl_pose": ("geometry_msgs/msg/PoseWithCovarianceStamped", 135),
    },
    "evo/tf_example.bag": {"/tf": (TF2, 517), "/tf_static": (TF2, 1)},
    "evo/tf_example": {"/tf": (TF2, 517), "/tf_static": (TF2, 1)},
    "rosbag2parquet/array_msgs": {
        "/one_shot/joint_state": (J, 1),
        "/one_shot/imu": ("sensor_msgs/msg/Imu", 1),
    },
    "rosbag2parquet/base_msgs": {
        "/one_shot/twist": ("geometry_msgs/msg/Twist", 1),
        "/one_shot/vector3": ("geometry_msgs/msg/Vector3", 1),
        "/one_shot/string": (S, 1),
    },
}

TURTLESIM = {
    "/turtle1/cmd_vel": ("geometry_msgs/msg/Twist", 357),
    "/turtle2/cmd_vel": ("geometry_msgs/msg/Twist", 208),
    "/turtle1/pose": ("turtlesim/msg/Pose", 1344),
    "/turtle2/pose": ("turtlesim/msg/Pose", 1344),
    "/tf": ("tf/msg/tfMessage", 2688),
    "/tf_static": (TF2, 1),
    "/rosout": ("rosgraph_msgs/msg/Log", 10),
}


def listing(fixture: str):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", VibtoolWarning)  # talker.db3's truncated Log
        return inventory(realdata(fixture))


def counts(inv) -> dict[str, tuple[str, int]]:
    return {t.name: (t.type, t.timing.count) for t in inv.topics}


@pytest.mark.parametrize("fixture", sorted(EXPECTED))
def test_topics_types_and_counts_match_sources(fixture):
    inv = listing(fixture)
    assert counts(inv) == EXPECTED[fixture]
    json.dumps(inv.to_dict(), allow_nan=False)  # JSON-able, finite


@pytest.mark.parametrize("fixture", ["rosbagjs/example-lz4.bag", "rosbagjs/example-bz2.bag"])
def test_compressed_turtlesim_bags(fixture):
    inv = listing(fixture)
    found = counts(inv)
    for topic, expected in TURTLESIM.items():
        assert found[topic] == expected
    assert sorted(n for t, (_, n) in found.items() if "color_sensor" in t) == [1344, 1351]
    assert inv.to_dict()["message_count"] == 8647
    assert inv.to_dict()["span_s"] == pytest.approx(21.7, abs=0.05)


def test_split_bag_counts_every_file():
    inv = listing("rosbag2/mcap/wbag")
    assert [t.name for t in inv.topics] == [c * 3 for c in "ABCDEFGH"]
    assert inv.to_dict()["message_count"] == 6074
    assert all(t.type == S and t.fields == () for t in inv.topics)


@pytest.mark.parametrize(
    "fixture",
    [
        "rosbags-rs/test_bag_mcap",
        "rosbags-rs/test_bag_sqlite3",
        "rosbags-rs/test_bag_mcap/test_bag_mcap.mcap",
    ],
)
def test_many_types_two_messages_each(fixture):
    inv = listing(fixture)
    assert len(inv.topics) == 94
    assert {t.timing.count for t in inv.topics} == {2}
    joint = next(t for t in inv.topics if t.name == "/test/sensor_msgs/joint_state")
    assert [f.shown() for f in joint.fields][-3:] == ["position[3]", "velocity[3]", "effort[3]"]


def test_rates_spans_and_fields_of_a_joint_state_bag():
    inv = listing("plotjuggler/fake_joint_state.bag")
    (topic,) = inv.topics
    assert topic.timing.span_s == pytest.approx(2.724, abs=1e-3)
    assert topic.timing.rate_hz == pytest.approx(1000, rel=0.01)
    assert 0 < topic.timing.jitter_s < 1e-3
    shown = [f.shown() for f in topic.fields]
    assert "position[6]" in shown and "velocity[6]" in shown and "header.seq" in shown
    text = format_inventory(inv)
    assert "/fake_joints_state" in text and "2725" in text and "position[6]" in text


def test_rosbag2_test_rate_and_span():
    inv = listing("plotjuggler/rosbag2_test")
    battery = next(t for t in inv.topics if t.name == "/battery")
    assert battery.timing.rate_hz == pytest.approx(25, rel=0.01)
    assert inv.to_dict()["span_s"] == pytest.approx(62.56, abs=0.01)
    assert "voltage" in [f.path for f in battery.fields]
    empty = next(t for t in inv.topics if t.name == "/rosout").to_dict()
    assert empty["span_s"] is None and empty["rate_hz"] is None


def test_empty_bag_lists_nothing():
    inv = listing("rosbagjs/no-messages.bag")
    assert inv.topics == () and inv.to_dict()["start_utc"] is None


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_qos_mismatch_is_counted_from_the_storage_with_a_note(storage):
    # rosbags yields none of these folders' messages (metadata.yaml's QoS is not the storage's)
    inv = listing(f"rosbag2/{storage}/talker")
    assert any("QoS disagrees with its storage" in n for n in inv.notes), inv.notes
    assert not any("declared" in n for n in inv.notes), inv.notes


def test_decoded_mcap_lists_fields_from_the_first_message(tmp_path):
    path = write_json_mcap(
        tmp_path / "j.mcap",
        [("/a", 10**18 + k * 10**6, {"x": k, "v": [1.0, 2.0, 3.0], "s": "text"}) for k in range(5)],
    )
    (topic,) = inventory(path).topics
    assert topic.timing.count == 5 and topic.timing.rate_hz == pytest.approx(1000)
    assert topic.timing.jitter_s == 0.0
    assert [f.shown() for f in topic.fields] == ["x", "v[3]"]


def test_csv_columns_rows_and_rate():
    inv = inventory(realdata("plotjuggler/simple_fft.csv"))
    assert inv.rows == 2000 and inv.time_column == "time"
    assert [c.name for c in inv.columns] == ["time", "data"]
    assert inv.timing.rate_hz == pytest.approx(1000)
    d = inv.to_dict()
    assert d["rows"] == 2000 and d["columns"][1] == {
        "name": "data",
        "dtype": "float64",
        "numeric": True,
        "time": False,
    }


def test_parquet_columns():
    inv = inventory(SAMPLE / "stiff_interaction.parquet")
    assert [c.name for c in inv.columns] == ["time", "force", "velocity", "desired_velocity"]
    assert inv.timing.rate_hz == pytest.approx(500)
    assert "stiff_interaction.parquet" in format_inventory(inv)


def test_cli_topics_json_and_text():
    bag = realdata("plotjuggler/tilt_laser.bag")
    proc = run("topics", bag, "--format", "json")
    assert proc.returncode == 0, proc.stderr.decode()
    data = json.loads(proc.stdout)
    assert {t["name"]: t["message_count"] for t in data["topics"]}["/scan"] == 178
    assert all(math.isfinite(t["rate_hz"]) for t in data["topics"])
    text = run("topics", bag, "--format", "text").stdout.decode()
    assert "xsens_mtig/msg/Thermistor" in text and "twist.linear.x" in text


def test_cli_topics_on_a_damaged_file_is_one_error_line(tmp_path):
    cut = tmp_path / "cut.bag"
    cut.write_bytes(realdata("evo/tf_example.bag").read_bytes()[:5000])
    assert str(cut) in assert_clean_error(run("topics", cut))


def test_folder_without_metadata_is_refused(tmp_path):
    with pytest.raises(InputError, match="metadata.yaml"):
        inventory(tmp_path)


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_draws_only_on_a_terminal():
    quiet = io.StringIO()
    with Progress("reading", 10, stream=quiet) as bar:
        bar.update(10)
    assert quiet.getvalue() == "" and not bar.active
    shown = _Terminal()
    with Progress("reading", 10, stream=shown) as bar:
        bar.update(5)
    assert "reading [" in shown.getvalue() and "5/10" in shown.getvalue()


def test_truncated_definition_lists_the_distribution_fields():
    inv = listing("rosbag2/sqlite3/talker/talker.db3")
    rosout = next(t for t in inv.topics if t.name == "/rosout")
    assert [f.path for f in rosout.fields] == ["stamp.sec", "stamp.nanosec", "level", "line"]


@pytest.mark.parametrize(
    ("storage", "folder"),
    [
        ("plotjuggler/rosbag2_test/rosbag2_test_0.db3", "plotjuggler/rosbag2_test"),
        ("rosbag2/mcap/cdr_test/cdr_test_0.mcap", "rosbag2/mcap/cdr_test"),
        ("rosbag2/sqlite3/cdr_test/cdr_test_0.db3", "rosbag2/sqlite3/cdr_test"),
        ("rosbag2/mcap/talker/talker.mcap", "rosbag2/mcap/talker"),
        ("rosbag2/sqlite3/talker/talker.db3", "rosbag2/sqlite3/talker"),
        ("evo/tf_example/tf_example.db3", "evo/tf_example"),
        ("rosbag2parquet/array_msgs/array_msgs_0.mcap", "rosbag2parquet/array_msgs"),
        ("rosbag2parquet/base_msgs/base_msgs_0.mcap", "rosbag2parquet/base_msgs"),
    ],
)
def test_bare_storage_files_list_what_their_folder_does(storage, folder):
    assert counts(listing(storage)) == EXPECTED[folder]


def test_split_parts_sum_to_the_folder():
    parts = [listing(f"rosbag2/mcap/wbag/wbag_{k}.mcap") for k in range(5)]
    assert sum(p.to_dict()["message_count"] for p in parts) == 6074


def test_bag_without_definitions_notes_the_assumed_types():
    assert any(
        "assumed the ROS humble types" in n for n in listing("plotjuggler/rosbag2_test").notes
    )
    assert not any("assumed" in n for n in listing("rosbag2/mcap/cdr_test").notes)


@pytest.mark.parametrize("suffix", [".parquet", ".csv"])
def test_topics_calls_numeric_what_analyze_can_read(tmp_path, suffix):
    # text cells that are numbers (a Parquet string column; a CSV column with one bad cell)
    import pandas as pd

    n = 600
    frame = pd.DataFrame(
        {
            "time": [k * 0.002 for k in range(n)],
            "v": [str((k % 7) * 0.01) for k in range(n)],
            "w": [float(k % 5) for k in range(n)],
            "label": ["on" if k % 2 else "off" for k in range(n)],
        }
    )
    frame.loc[3, "v"] = "x"
    log = tmp_path / f"log{suffix}"
    frame.to_parquet(log) if suffix == ".parquet" else frame.to_csv(log, index=False)
    listed = json.loads(run("topics", log, "--format", "json").stdout)
    numeric = {c["name"] for c in listed["columns"] if c["numeric"] and not c["time"]}
    line = assert_clean_error(run("analyze", log))  # it lists the columns it could use
    assert numeric == {"v", "w"} and "'v', 'w'" in line and "label" not in line
