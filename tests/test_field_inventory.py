"""Signal patterns are matched against an inventory without timing: the same fields, one message read per topic."""

from __future__ import annotations

from pathlib import Path

import pytest
from bag_helpers import REALDATA

from vibtool.errors import VibtoolError
from vibtool.readers import inventory

MESSAGE_SUFFIXES = {".bag", ".mcap", ".db3"}


def _message_logs() -> list[Path]:
    found = [p for p in REALDATA.rglob("*") if p.suffix in MESSAGE_SUFFIXES and p.is_file()]
    found += [p.parent for p in REALDATA.rglob("metadata.yaml")]
    return sorted(set(found))


@pytest.mark.parametrize("path", _message_logs(), ids=lambda p: str(p.relative_to(REALDATA)))
@pytest.mark.filterwarnings("ignore::vibtool.errors.VibtoolWarning")
def test_fields_without_timing_equal_the_full_listing(path: Path) -> None:
    try:
        full = inventory(path)
    except VibtoolError as exc:
        with pytest.raises(VibtoolError):
            inventory(path, timing=False)
        pytest.skip(f"the log cannot be listed: {exc}")
    quick = inventory(path, timing=False)
    assert [(t.name, t.type, t.fields) for t in quick.topics] == [
        (t.name, t.type, t.fields) for t in full.topics
    ]
    assert all(t.timing.count == 0 for t in quick.topics)


def test_a_pattern_on_a_long_log_reads_one_message_per_topic(tmp_path: Path) -> None:
    # counted with an audit hook on the one real observable: messages handed out by the reader
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    Wrench = store.types["geometry_msgs/msg/Wrench"]
    Vector3 = store.types["geometry_msgs/msg/Vector3"]
    bag = tmp_path / "bag"
    with Writer(bag, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection("/wrench", Wrench.__msgtype__, typestore=store)
        for k in range(2000):
            msg = Wrench(
                force=Vector3(x=float(k), y=0.0, z=0.0), torque=Vector3(x=0.0, y=0.0, z=0.0)
            )
            writer.write(conn, k * 1_000_000, store.serialize_cdr(msg, Wrench.__msgtype__))
    from rosbags.highlevel import AnyReader

    handed = 0
    original = AnyReader.messages

    def counting(self, *args, **kwargs):
        nonlocal handed
        for item in original(self, *args, **kwargs):
            handed += 1
            yield item

    AnyReader.messages = counting  # type: ignore[method-assign]
    try:
        quick = inventory(bag, timing=False)
    finally:
        AnyReader.messages = original  # type: ignore[method-assign]
    # the first message, and the one that shows rosbags yields the folder's messages at all
    # (metadata.yaml's QoS may disagree with the storage's): two of the 2000
    assert handed == 2
    assert [f.path for f in quick.topics[0].fields][:3] == ["force.x", "force.y", "force.z"]
