"""Small parsers of what a log or a user says: units (a column's suffix, REP 103), segments."""

from vibtool.series.segments import Segment, parse_segment
from vibtool.series.units import unit_of_column, unit_of_field, without_unit


def test_a_bracketed_suffix_is_the_unit_but_an_element_is_not():
    assert (unit_of_column("Fx (N)"), unit_of_column("v [m/s]")) == ("N", "m/s")
    assert unit_of_column("force") is None
    assert unit_of_column("/joint_states.velocity[elbow]") is None
    assert (without_unit("objectLeftFx (N)"), without_unit("force")) == ("objectLeftFx", "force")


def test_ros_fields_have_the_units_of_rep_103():
    assert unit_of_field("geometry_msgs/msg/WrenchStamped", "wrench.force.z") == "N"
    assert unit_of_field("nav_msgs/Odometry", "twist.twist.linear.x") == "m/s"
    assert unit_of_field("sensor_msgs/msg/JointState", "velocity[0]") is None


def test_a_segment_is_two_numbers_as_typed():
    assert parse_segment(" 2.5 : 8", "calm") == Segment(2.5, 8.0, "calm")
    assert parse_segment(" 2.5 : 8", "calm").label == "2.5:8"
