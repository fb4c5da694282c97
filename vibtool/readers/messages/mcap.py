"""MCAP files: ROS 2 CDR, ROS 1, JSON and protobuf message encodings."""

from __future__ import annotations

from pathlib import Path

from .mcapfile import MAGIC, mcap_info
from .reader import MessageLog, MessageReader

__all__ = ["McapReader"]


class McapReader(MessageReader):
    """MCAP files (``.mcap``), any of the encodings vibtool decodes."""

    name = "mcap"
    kind = "MCAP file"
    magic = MAGIC
    suffixes = (".mcap",)
    stdin_refusal = "MCAP cannot be read from standard input; pass the file name"

    def sniff(self, head: bytes) -> bool:
        """MCAP files start with the MCAP magic bytes."""
        return head.startswith(MAGIC)

    def log(self, path: Path) -> MessageLog:
        """Through rosbags when every channel is ROS 2 CDR (and the name ends ``.mcap``), else decoded by ``mcap``."""
        # imported here: a CSV or Parquet input never loads the message readers
        from .bagread import RosbagsLog
        from .mcapdecoded import DecodedMcapLog

        info = mcap_info(path)
        # rosbags picks its MCAP reader by the suffix; under another name, mcap decodes CDR too
        if info.all_cdr and path.suffix.lower() == ".mcap":
            return RosbagsLog(path)
        return DecodedMcapLog(path, info)
