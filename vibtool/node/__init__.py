"""The observer on the robot: a ROS 2 node that publishes η (``vibtool node``; docs/robot.md).

* :mod:`~vibtool.node.tracker`: one signal's observer state, fed a message at a time, and the
  rules for bad data (no ROS in it);
* :mod:`~vibtool.node.fields`: what ``--signal /topic.field`` names on a live graph;
* :mod:`~vibtool.node.health`: the ``/diagnostics`` levels and the log line on bad data;
* :mod:`~vibtool.node.params`: the observer's fields as ROS parameters;
* :mod:`~vibtool.node.record`: ``--record FILE.mcap``, the inputs and outputs as they come;
* :mod:`~vibtool.node.ros`: the rclpy node and its run loop (rclpy is imported there only).
"""

from .ros import NodeOptions, NodeResult, run_node
from .tracker import Output, SignalTracker

__all__ = ["NodeOptions", "NodeResult", "Output", "SignalTracker", "run_node"]
