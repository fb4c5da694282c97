"""``vibtool node --record FILE.mcap``: the MCAP ``analyze -o`` writes, and the inputs as received.

Written as ``FILE.mcap.part`` and moved into place when the node stops (docs/robot.md).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .._version import __version__
from ..errors import InputError, arg, quote
from ..outputs.mcapout import library_name
from ..outputs.timelines import (
    SAMPLE_DEFINITION,
    SAMPLE_TYPE,
    float64_payloads,
    sample_metadata,
    topic_of,
)
from .tracker import Output

if TYPE_CHECKING:
    from rosbags.typesys.store import Typestore


class Recorder:
    """An MCAP file being written, channels registered as signals and topics appear."""

    def __init__(self, path: str | Path, *, overwrite: bool = False) -> None:
        from mcap.writer import CompressionType, Writer

        self.path = Path(path)
        if self.path.suffix.lower() != ".mcap":
            raise InputError(f"{arg('record')} writes MCAP: name a .mcap file, not {quote(path)}")
        if self.path.exists() and not overwrite:
            raise InputError(f"{self.path} exists; pass {arg('overwrite', True)} to replace it")
        self._part = self.path.with_name(self.path.name + ".part")
        self._file = open(self._part, "wb")  # noqa: SIM115  (closed by close())
        self._writer = Writer(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile="ros2", library=library_name())
        self._sample = self._writer.register_schema(
            SAMPLE_TYPE, "ros2msg", SAMPLE_DEFINITION.encode()
        )

    def input_channel(self, topic: str, msgtype: str, store: Typestore) -> int:
        """Register an input topic; its channel id."""
        definition = store.generate_msgdef(msgtype, ros_version=2)[0]
        schema = self._writer.register_schema(msgtype, "ros2msg", definition.encode())
        return self._writer.register_channel(topic, "cdr", schema)

    def output_channel(self, signal: str) -> int:
        """Register a signal's channel; its id."""
        meta = sample_metadata(signal, None, absolute=True)
        return self._writer.register_channel(topic_of(signal), "cdr", self._sample, meta)

    def message(self, channel: int, log_ns: int, payload: bytes, publish_ns: int) -> None:
        """Write one message (CDR ``payload``)."""
        self._writer.add_message(channel, log_ns, payload, publish_ns)

    def output(self, channel: int, out: Output) -> None:
        """Write one output at its input's time."""
        row = np.array([[out.value, out.index_raw, out.index, out.eta]])
        self.message(channel, out.stamp_ns, float64_payloads(row)[0], out.stamp_ns)

    def abort(self) -> None:
        """Drop the file: the node failed to start."""
        self._file.close()
        self._part.unlink(missing_ok=True)

    def close(self) -> None:
        """Finish the file and move it into place."""
        self._writer.add_metadata("vibtool", {"vibtool": __version__, "command": "node"})
        self._writer.finish()
        self._file.close()
        os.replace(self._part, self.path)
