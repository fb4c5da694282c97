"""The observer on the robot: ``vibtool node`` and ``simulate --ros2`` (docs/robot.md)."""

from .ros import NodeOptions, NodeResult, run_node
from .tracker import Output, SignalTracker

__all__ = ["NodeOptions", "NodeResult", "Output", "SignalTracker", "run_node"]
