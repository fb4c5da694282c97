"""Message logs: ROS 1 bags, ROS 2 bags and MCAP."""

from dataclasses import dataclass


@dataclass(frozen=True)
class Declared:
    """A message reader as the registry knows it before importing its module (which is heavy)."""

    where: str  # "module:class" in this package
    name: str
    kind: str
    suffixes: tuple[str, ...]
    magic: bytes
    sniffed: bytes = b""  # what its files start with, if less than the magic
    folder_marker: str = ""


ROSBAG1 = Declared(
    "rosbag:Rosbag1Reader", "rosbag1", "ROS 1 bag", (".bag",), b"#ROSBAG V2.0\n", b"#ROSBAG V"
)
ROSBAG2 = Declared(
    "rosbag:Rosbag2Reader",
    "rosbag2",
    "ROS 2 bag",
    (".db3",),
    b"SQLite format 3\x00",
    folder_marker="metadata.yaml",
)
MCAP = Declared("mcap:McapReader", "mcap", "MCAP file", (".mcap",), b"\x89MCAP0\r\n")
DECLARED = (ROSBAG1, ROSBAG2, MCAP)
