"""Message types and field paths (vibtool.readers.messages.rosmsg)."""

from __future__ import annotations

import pytest

from vibtool.errors import InputError
from vibtool.readers.messages.rosmsg import (
    DEFAULT_DISTRO,
    LeafField,
    NameKey,
    field_value,
    format_field_path,
    has_header,
    leaf_fields,
    numeric_paths,
    parse_field_path,
    resolve_path,
    typestore_for,
)


@pytest.fixture(scope="module")
def store():
    return typestore_for(None)


def test_default_distro_is_humble():
    assert DEFAULT_DISTRO == "humble"
    assert "rcl_interfaces/msg/Log" in typestore_for(None).fielddefs
    for name in ("humble", "foxy", "noetic", "jazzy"):
        assert "std_msgs/msg/Header" in typestore_for(name).fielddefs
    with pytest.raises(InputError, match="unknown ROS distribution"):
        typestore_for("empty")


def test_ros1_and_long_names():
    assert "seq" in [f for f, _ in typestore_for("noetic").fielddefs["std_msgs/msg/Header"][1]]
    assert typestore_for("ros2_foxy").fielddefs.keys() == typestore_for("Foxy").fielddefs.keys()


def test_unknown_distro_lists_valid_names():
    with pytest.raises(InputError, match=r"'rolling'.*humble.*foxy|'rolling'.*foxy.*humble"):
        typestore_for("rolling")


def test_leaf_fields_in_declaration_order(store):
    assert leaf_fields("geometry_msgs/msg/WrenchStamped", store) == [
        LeafField("header.stamp.sec", "int32", None),
        LeafField("header.stamp.nanosec", "uint32", None),
        LeafField("header.frame_id", "string", None),
        *(
            LeafField(f"wrench.{v}.{c}", "float64", None)
            for v in ("force", "torque")
            for c in "xyz"
        ),
    ]
    joint = {f.path: f for f in leaf_fields("sensor_msgs/msg/JointState", store)}
    assert joint["name"] == LeafField("name", "string", -1)
    assert joint["velocity"] == LeafField("velocity", "float64", -1)
    imu = {f.path: f for f in leaf_fields("sensor_msgs/msg/Imu", store)}
    assert imu["orientation_covariance"].count == 9


def test_arrays_of_messages_are_one_leaf(store):
    assert leaf_fields("tf2_msgs/msg/TFMessage", store) == [
        LeafField("transforms", "geometry_msgs/msg/TransformStamped", -1)
    ]
    assert numeric_paths("tf2_msgs/msg/TFMessage", store) == []


def test_unknown_type_suggests_close_names(store):
    with pytest.raises(InputError, match="geometry_msgs/msg/WrenchStamped"):
        leaf_fields("geometry_msgs/WrenchStamped", store)


def test_has_header(store):
    assert has_header("geometry_msgs/msg/TwistStamped", store)
    assert not has_header("geometry_msgs/msg/Twist", store)


@pytest.mark.parametrize(
    ("text", "parts"),
    [
        ("wrench.force.x", ("wrench", "force", "x")),
        ("velocity[2]", ("velocity", 2)),
        ("velocity[elbow_joint]", ("velocity", NameKey("elbow_joint"))),
        ("data", ("data",)),
        ("a.b[0][1]", ("a", "b", 0, 1)),
    ],
)
def test_parse_and_format_field_paths(text, parts):
    assert parse_field_path(text) == parts
    assert format_field_path(parts) == text


@pytest.mark.parametrize("bad", ["", "a..b", "a[]", "a[1", "a]"])
def test_bad_field_paths(bad):
    with pytest.raises(InputError, match="field path"):
        parse_field_path(bad)


def test_resolve_path_errors_list_numeric_fields(store):
    wrench = "geometry_msgs/msg/WrenchStamped"
    assert resolve_path(wrench, ("wrench", "force", "x"), store, topic="/w").type == "float64"
    with pytest.raises(InputError, match=r"did you mean 'wrench.force.x'.*wrench.torque.z"):
        resolve_path(wrench, ("wrench", "forc", "x"), store, topic="/w")
    with pytest.raises(InputError, match="string, not a number"):
        resolve_path(wrench, ("header", "frame_id"), store, topic="/w")
    with pytest.raises(InputError, match="choose one element"):
        resolve_path("sensor_msgs/msg/JointState", ("velocity",), store, topic="/j")
    with pytest.raises(InputError, match="not an array"):
        resolve_path(wrench, ("wrench", "force", "x", 0), store, topic="/w")
    with pytest.raises(InputError, match="arrays of messages are not supported"):
        resolve_path("tf2_msgs/msg/TFMessage", ("transforms", 0), store, topic="/tf")


def test_field_value_by_index_and_name(store):
    t = store.types
    import numpy as np

    header = t["std_msgs/msg/Header"](
        stamp=t["builtin_interfaces/msg/Time"](sec=1, nanosec=2), frame_id=""
    )
    msg = t["sensor_msgs/msg/JointState"](
        header=header,
        name=["a", "b"],
        position=np.array([1.0, 2.0]),
        velocity=np.array([3.0, 4.0]),
        effort=np.zeros(2),
    )
    assert field_value(msg, ("velocity", NameKey("b"))) == 4.0
    assert field_value(msg, ("position", 0)) == 1.0
    assert field_value(msg, ("header", "stamp", "nanosec")) == 2
    with pytest.raises(LookupError, match="'c' is not in"):
        field_value(msg, ("velocity", NameKey("c")))
    with pytest.raises(LookupError, match="out of range"):
        field_value(msg, ("velocity", 2))
