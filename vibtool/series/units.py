"""The physical unit of a signal where the log says it (a column's name, a ROS field); never a guess."""

from __future__ import annotations

import re

# "Fx (N)", "Fx [N]", "velocity_m/s" is not claimed: only a bracketed suffix is a unit.
_BRACKETED = re.compile(r"[\(\[]\s*([^()\[\]]{1,16}?)\s*[\)\]]\s*$")
# /topic.field[k] or /topic.velocity[elbow_joint]: the bracket picks an array's element
_ELEMENT = re.compile(r"^/\S*\.\S*[^\s\[\]]\[[^\s\[\]]*\]$")

# (message type suffix, field path prefix) -> unit; the first match wins. Joint states
# are left out: a joint is revolute (rad) or prismatic (m), and the message does not say.
_FIELDS: tuple[tuple[str, str, str], ...] = (
    ("Wrench", "force.", "N"),
    ("Wrench", "torque.", "N m"),
    ("WrenchStamped", "wrench.force.", "N"),
    ("WrenchStamped", "wrench.torque.", "N m"),
    ("Twist", "linear.", "m/s"),
    ("Twist", "angular.", "rad/s"),
    ("TwistStamped", "twist.linear.", "m/s"),
    ("TwistStamped", "twist.angular.", "rad/s"),
    ("Accel", "linear.", "m/s^2"),
    ("Accel", "angular.", "rad/s^2"),
    ("AccelStamped", "accel.linear.", "m/s^2"),
    ("AccelStamped", "accel.angular.", "rad/s^2"),
    ("Odometry", "twist.twist.linear.", "m/s"),
    ("Odometry", "twist.twist.angular.", "rad/s"),
    ("Odometry", "pose.pose.position.", "m"),
    ("Imu", "linear_acceleration.", "m/s^2"),
    ("Imu", "angular_velocity.", "rad/s"),
    ("PoseStamped", "pose.position.", "m"),
    ("Pose", "position.", "m"),
    ("Point", "", "m"),
    ("PointStamped", "point.", "m"),
)


def unit_of_column(name: str) -> str | None:
    """The unit a column's name states in a final ``(…)`` or ``[…]``, or None.

    A message field's element (``/topic.array[k]``) has a bracket that is no unit.

    Examples
    --------
    >>> unit_of_column("Fx (N)"), unit_of_column("v [m/s]"), unit_of_column("force")
    ('N', 'm/s', None)
    >>> unit_of_column("/joint_states.velocity[elbow]") is None
    True
    """
    if _ELEMENT.match(name):
        return None
    match = _BRACKETED.search(name)
    return match.group(1) if match else None


def without_unit(name: str) -> str:
    """A column's name without the unit :func:`unit_of_column` reads in it.

    Examples
    --------
    >>> without_unit("objectLeftFx (N)"), without_unit("force")
    ('objectLeftFx', 'force')
    """
    if unit_of_column(name) is None:
        return name
    return _BRACKETED.sub("", name).rstrip() or name


def unit_of_field(msgtype: str, path: str) -> str | None:
    """The unit ROS conventions (REP 103) give a field path of a message type (ROS 1 or 2),
    or None for one the table does not cover.

    Examples
    --------
    >>> unit_of_field("geometry_msgs/msg/WrenchStamped", "wrench.force.z")
    'N'
    >>> unit_of_field("nav_msgs/Odometry", "twist.twist.linear.x")
    'm/s'
    >>> unit_of_field("sensor_msgs/msg/JointState", "velocity[0]") is None
    True
    """
    name = msgtype.rsplit("/", 1)[-1]
    for kind, prefix, unit in _FIELDS:
        if name == kind and path.startswith(prefix):
            return unit
    return None
