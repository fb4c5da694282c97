"""The observer on the robot: ``vibtool node`` and ``simulate --ros2`` (docs/robot.md)."""
