"""Units read from what a log says: a column's bracketed suffix, a ROS field (REP 103)."""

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
