"""``/joint_states.velocity[*]``: a signal per joint name, in the message's order.

JointState logs are written by rosbags (ROS 2 bags with sqlite3 and MCAP
storage, a ROS 1 bag) and by ``mcap_ros2``; the joints come in a message order
that is not sorted, and every other message lists them in another order, so a
signal read by name can only be right if the reader looks the name up in each
message. The expected values are the ones written, per joint.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from bag_helpers import EPOCH_NS, humble, noetic, realdata, write_ros1_bag, write_ros2_bag
from cli_helpers import run
from hypothesis import given
from hypothesis import strategies as st

from vibtool.errors import InputError
from vibtool.readers.contents import element_names
from vibtool.readers.messages.rosmsg import NameKey, parse_field_path

#: Joints in message order: not sorted, and not natural order either.
JOINTS = ("wrist_3", "shoulder_pan", "elbow", "wrist_10")
RATE_HZ = 500.0
N = 1000


def _velocity(k: int) -> np.ndarray:
    """The velocity written for joint ``k``: its own frequency and amplitude."""
    t = np.arange(N) / RATE_HZ
    return (k + 1) * 0.01 * np.sin(2 * np.pi * (3.0 + 4.0 * k) * t)


def _order(i: int) -> list[int]:
    """Joint order of message ``i``: every other message lists them reversed."""
    return list(range(len(JOINTS)))[:: -1 if i % 2 else 1]


def _fields(i: int, names=JOINTS) -> dict:
    order = _order(i)
    return {
        "name": [names[k] for k in order],
        "position": [float(k) for k in order],
        "velocity": [float(_velocity(k)[i]) for k in order],
        "effort": [0.0] * len(order),
    }


def _rosbags_messages(store, *, ros1: bool, names=JOINTS):
    t = store.types
    for i in range(N):
        ns = EPOCH_NS + round(i * 1e9 / RATE_HZ)
        stamp = t["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
        header = t["std_msgs/msg/Header"](**({"seq": i} if ros1 else {}), stamp=stamp, frame_id="")
        f = _fields(i, names)
        message = t["sensor_msgs/msg/JointState"](
            header=header,
            name=f["name"],
            **{k: np.asarray(f[k], dtype=np.float64) for k in ("position", "velocity", "effort")},
        )
        yield "/joint_states", "sensor_msgs/msg/JointState", ns, message


def _mcap_ros2(path: Path, names=JOINTS) -> Path:
    from mcap_ros2.writer import Writer

    text = humble().generate_msgdef("sensor_msgs/msg/JointState", ros_version=2)[0]
    with path.open("wb") as handle:
        writer = Writer(handle)
        schema = writer.register_msgdef("sensor_msgs/msg/JointState", text)
        for i in range(N):
            ns = EPOCH_NS + round(i * 1e9 / RATE_HZ)
            header = {"stamp": {"sec": ns // 10**9, "nanosec": ns % 10**9}, "frame_id": ""}
            message = {"header": header, **_fields(i, names)}
            writer.write_message("/joint_states", schema, message, log_time=ns, publish_time=ns)
        writer.finish()
    return path


def _write(kind: str, folder: Path, names=JOINTS) -> Path:
    if kind == "ros2-sqlite3":
        return write_ros2_bag(folder / "bag", _rosbags_messages(humble(), ros1=False, names=names))
    if kind == "ros2-mcap":
        messages = _rosbags_messages(humble(), ros1=False, names=names)
        return write_ros2_bag(folder / "bag", messages, storage="mcap")
    if kind == "ros1":
        return write_ros1_bag(folder / "j.bag", _rosbags_messages(noetic(), ros1=True, names=names))
    return _mcap_ros2(folder / "j.mcap", names)


KINDS = ("ros2-sqlite3", "ros2-mcap", "ros1", "mcap_ros2")


@pytest.fixture(scope="module", params=KINDS)
def joint_log(request, tmp_path_factory) -> Path:
    return _write(request.param, tmp_path_factory.mktemp(request.param))


def _ok(*args: object):
    proc = run(*args)
    assert proc.returncode == 0, proc.stderr.decode()
    return proc


def _long_values(text: str) -> dict[str, np.ndarray]:
    """The ``value`` column of a long-form CSV timeline, by signal (names without commas)."""
    lines = text.splitlines()
    assert lines[0].split(",")[:3] == ["signal", "time", "value"], lines[0]
    out: dict[str, list[float]] = {}
    for line in lines[1:]:
        name, _, value = line.split(",")[:3]
        out.setdefault(name, []).append(float(value))
    return {k: np.asarray(v) for k, v in out.items()}


def test_star_is_a_signal_per_joint_name_in_message_order(joint_log: Path) -> None:
    proc = _ok("analyze", joint_log, "--signal", "/joint_states.velocity[*]", "--format", "csv")
    values = _long_values(proc.stdout.decode())
    assert list(values) == [f"/joint_states.velocity[{j}]" for j in JOINTS]
    for k, joint in enumerate(JOINTS):
        # the values written for that joint, whatever its place in each message
        np.testing.assert_array_equal(values[f"/joint_states.velocity[{joint}]"], _velocity(k))


def test_each_named_signal_is_its_own_run(joint_log: Path) -> None:
    both = _ok(
        "analyze", joint_log, "--signal", "/joint_states.velocity[*]", "--summary",
        "--format", "json",
    )  # fmt: skip
    summaries = {s["signal"]: s for s in json.loads(both.stdout)["signals"]}
    alone = _ok(
        "analyze", joint_log, "--signal", "/joint_states.velocity[elbow]", "--summary",
        "--format", "json",
    )  # fmt: skip
    one = json.loads(alone.stdout)
    one = one["signals"][0] if "signals" in one else one
    assert summaries["/joint_states.velocity[elbow]"]["peak_index"] == one["peak_index"]


def test_topics_lists_the_names(joint_log: Path) -> None:
    inv = json.loads(_ok("topics", joint_log, "--format", "json").stdout)
    (topic,) = inv["topics"]
    fields = {f["path"]: f for f in topic["fields"]}
    for path in ("position", "velocity", "effort"):
        assert fields[path]["names"] == list(JOINTS)
    assert "names" not in fields["header.stamp.sec"]
    text = _ok("topics", joint_log, "--format", "text").stdout.decode()
    assert f"NAME in position[NAME], velocity[NAME], effort[NAME]: {', '.join(JOINTS)}" in text


def test_survey_rows_use_the_names_in_the_order_analyze_gives(joint_log: Path) -> None:
    patterns = [
        "--signal",
        "/joint_states.position[elbow]",
        "--signal",
        "/joint_states.velocity[*]",
    ]
    proc = run("survey", joint_log, *patterns, "--signal", "nope*", "--format", "json", "--jobs", 1)
    # the pattern that names nothing is no error while the others name signals
    assert proc.returncode == 0, proc.stderr.decode()
    rows = json.loads(proc.stdout)
    # the patterns' order, the joints as the message names them (not sorted), a miss in its place
    wanted = ["/joint_states.position[elbow]"] + [f"/joint_states.velocity[{j}]" for j in JOINTS]
    assert [r["signal"] for r in rows] == [*wanted, "nope*"]
    assert all(r["error"] is None for r in rows), rows
    assert "no signal matches 'nope*'" in rows[-1]["unmatched"]
    analyzed = _ok("analyze", joint_log, *patterns, "--summary", "--format", "json")
    assert [s["signal"] for s in json.loads(analyzed.stdout)["signals"]] == wanted


@pytest.mark.parametrize(
    "names",
    [
        ("a]", "b", "c", "d"),  # a bracket inside
        ("", "b", "c", "d"),  # empty
        ("a", "b", "a", "d"),  # twice
        ("0", "1", "2", "3"),  # digits read as indices
    ],
)
def test_names_that_cannot_be_written_back_give_indices(tmp_path: Path, names) -> None:
    log = _write("ros2-sqlite3", tmp_path, names)
    inv = json.loads(_ok("topics", log, "--format", "json").stdout)
    assert all("names" not in f for f in inv["topics"][0]["fields"])
    proc = _ok("analyze", log, "--signal", "/joint_states.velocity[*]", "--format", "csv")
    assert list(_long_values(proc.stdout.decode())) == [
        f"/joint_states.velocity[{k}]" for k in range(len(JOINTS))
    ]


_NAME = st.text(st.sampled_from("ab_1.[]* ?"), max_size=4)


def _reads_back(name: str) -> bool:
    """Whether ``field[name]`` is the lookup of ``name`` by the readers' own parser."""
    try:
        return parse_field_path(f"velocity[{name}]") == ("velocity", NameKey(name))
    except InputError:
        return False


@given(st.lists(_NAME, min_size=1, max_size=5), st.integers(0, 6))
def test_element_names_are_those_a_field_path_reads_back(names: list[str], length: int) -> None:
    got = element_names(names, length)
    # the reference: the parser's reading, and no pattern characters (names are --signal text)
    usable = (
        len(names) == length
        and len(set(names)) == length
        and all(_reads_back(n) and not set(n) & set("*?") for n in names)
    )
    assert (got is not None) == usable, (names, length, got)
    if got is not None:
        assert got == tuple(names)


def test_real_joint_state_bag_by_name() -> None:
    bag = realdata("plotjuggler/fake_joint_state.bag")
    inv = json.loads(_ok("topics", bag, "--format", "json").stdout)
    fields = {f["path"]: f for f in inv["topics"][0]["fields"]}
    assert fields["position"]["names"] == [f"joint_{k}" for k in range(6)]
    proc = _ok("analyze", bag, "--signal", "/fake_joints_state.position[*]", "--format", "csv")
    values = _long_values(proc.stdout.decode())
    assert list(values) == [f"/fake_joints_state.position[joint_{k}]" for k in range(6)]
    by_index = _ok("analyze", bag, "--signal", "/fake_joints_state.position[3]").stdout.decode()
    column = np.array([float(r.split(",")[1]) for r in by_index.splitlines()[1:]])
    np.testing.assert_array_equal(values["/fake_joints_state.position[joint_3]"], column)
