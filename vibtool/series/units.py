"""The physical unit of a signal where the log says it (a column's name, a ROS field); never a guess."""

from __future__ import annotations

import re

# "Fx (N)", "Fx [N]", "velocity_m/s" is not claimed: only a bracketed suffix is a unit.
_BRACKETED = re.compile(r"[\(\[]\s*([^()\[\]]{1,16}?)\s*[\)\]]\s*$")
# /topic.field[k] or /topic.velocity[elbow_joint]: the bracket picks an array's element
_ELEMENT = re.compile(r"^/\S*\.\S*[^\s\[\]]\[[^\s\[\]]*\]$")

# Units of the geometry_msgs types by field path prefix (REP 103); a stamped type holds its
# plain one in a field of its name. Joint states are left out: a joint is revolute (rad) or
# prismatic (m), and the message does not say.
_PLAIN: dict[str, tuple[tuple[str, str], ...]] = {
    "Wrench": (("force.", "N"), ("torque.", "N m")),
    "Twist": (("linear.", "m/s"), ("angular.", "rad/s")),
    "Accel": (("linear.", "m/s^2"), ("angular.", "rad/s^2")),
    "Pose": (("position.", "m"),),
    "Point": (("", "m"),),
}
_OTHERS: dict[str, tuple[tuple[str, str], ...]] = {
    **{
        f"{kind}Stamped": tuple((f"{kind.lower()}.{p}", u) for p, u in units)
        for kind, units in _PLAIN.items()
    },
    "Odometry": (
        ("twist.twist.linear.", "m/s"),
        ("twist.twist.angular.", "rad/s"),
        ("pose.pose.position.", "m"),
    ),
    "Imu": (("linear_acceleration.", "m/s^2"), ("angular_velocity.", "rad/s")),
}


def unit_of_column(name: str) -> str | None:
    """The unit in a name's final ``(…)`` or ``[…]`` (not a field's element ``/t.a[k]``), or None."""
    if _ELEMENT.match(name):
        return None
    match = _BRACKETED.search(name)
    return match.group(1) if match else None


def without_unit(name: str) -> str:
    """A column's name without the unit :func:`unit_of_column` reads in it."""
    if unit_of_column(name) is None:
        return name
    return _BRACKETED.sub("", name).rstrip() or name


def unit_of_field(msgtype: str, path: str) -> str | None:
    """The unit REP 103 gives a field path of a message type (ROS 1 or 2), or None."""
    units = {**_PLAIN, **_OTHERS}.get(msgtype.rsplit("/", 1)[-1], ())
    return next((unit for prefix, unit in units if path.startswith(prefix)), None)
