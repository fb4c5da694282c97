"""``read_signals``: several signals of one log, the log read once, each as ``read_signal`` gives it.

For every real log (``tests/data``, and ``../shared/realdata`` where it is here) with
numeric signals, and for logs
written here by the formats' own writers (CSV, Parquet, ``ros2 topic echo
--csv``, MCAP by ``mcap`` with ros2msg schemas and with JSON, ROS 1 bags, ROS 2
bags with sqlite3 and mcap storage by rosbags), ``read_signals(src, reqs)[i]``
is ``read_signal(src, reqs[i])``: times and values bit for bit, name, unit,
time name, start time and notes; the warnings are the same, and when a signal
cannot be read the error is the one ``read_signal`` raises for the first such
signal. Standard input is read once (a real process reads it). That a log is
read once is shown by what the process does: the ``open`` and
``sqlite3.connect`` audit events (:func:`sys.addaudithook`) on the log's files.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from audit_helpers import fresh_copy, opens
from bag_helpers import (
    DATA,
    EPOCH_NS,
    REALDATA,
    humble,
    realdata,
    stiff_ros1_bag,
    stiff_ros2_bag,
    write_json_mcap,
)
from hypothesis import given, settings
from hypothesis import strategies as st

from vibtool.errors import VibtoolError, VibtoolWarning
from vibtool.readers import inventory, read_signal, read_signals
from vibtool.series.request import Signal, SignalRequest

WRENCH = "geometry_msgs/msg/WrenchStamped"
WRENCH_FIELDS = [f"wrench.{a}.{b}" for a in ("force", "torque") for b in "xyz"]


# --------------------------------------------------------------------------- comparing


def _outcome(source: str | Path, request: SignalRequest) -> tuple[Signal | tuple, list[str]]:
    """What ``read_signal`` gives for one request alone: the signal or the error, and the warnings."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        try:
            got: Signal | tuple = read_signal(source, request)
        except VibtoolError as exc:
            got = (type(exc), str(exc))
    return got, [str(w.message) for w in seen]


def assert_same_signal(a: Signal, b: Signal) -> None:
    """Two signals are the same: arrays bit for bit, and every other field."""
    assert a.time.dtype == b.time.dtype and a.value.dtype == b.value.dtype
    assert a.time.tobytes() == b.time.tobytes()
    assert a.value.tobytes() == b.value.tobytes()
    for field in ("name", "unit", "time_name", "source", "notes", "start_utc_ns", "origin_ns"):
        assert getattr(a, field) == getattr(b, field), field


def assert_agree(
    source: str | Path, requests: list[SignalRequest], *, counted: bool = False
) -> list[Signal]:
    """``read_signals`` gives what ``read_signal`` gives request by request (or its first error).

    The warnings are the same messages, each said once; with ``counted``, each
    signal holds (``Signal.warnings``) the very warnings reading it alone says.
    """
    alone = [_outcome(source, r) for r in requests]
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        try:
            together: list[Signal] | tuple = read_signals(source, requests)
        except VibtoolError as exc:
            together = (type(exc), str(exc))
    errors = [got for got, _ in alone if isinstance(got, tuple)]
    if errors:
        assert together == errors[0]
        return []
    assert isinstance(together, list) and len(together) == len(requests)
    for (got, _), signal in zip(alone, together):
        assert isinstance(got, Signal)
        assert_same_signal(signal, got)
    said = [str(w.message) for w in seen]
    every = [m for _, messages in alone for m in messages]
    assert set(said) == set(every)
    if counted:
        for (_, messages), signal in zip(alone, together):
            assert [str(VibtoolWarning(w)) for w in signal.warnings] == messages
    return together


def _requests(signals: list[str | None], **options: object) -> list[SignalRequest]:
    return [SignalRequest(signal=s, **options) for s in signals]  # type: ignore[arg-type]


# --------------------------------------------------------------------------- real logs


def _real_logs() -> dict[str, Path]:
    """The real logs by their path under the fixture folders (as realdata() finds them)."""
    logs: dict[str, Path] = {}
    for root in (REALDATA, DATA):
        for path in sorted(root.rglob("*")):
            if path.is_dir() and (path / "metadata.yaml").is_file():
                logs.setdefault(str(path.relative_to(root)), path)
            elif path.suffix in (".csv", ".parquet", ".bag", ".mcap") and not any(
                (parent / "metadata.yaml").is_file() for parent in path.parents
            ):
                logs.setdefault(str(path.relative_to(root)), path)
    return dict(sorted(logs.items()))


def signals_of(log: Path) -> list[str]:
    """Up to six numeric signals of a log, taken from as many topics as it has (round robin)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # what listing the log warns of, reading it warns of too
        inv = inventory(log)
    if inv.columns:
        names = [c.name for c in inv.columns if c.numeric and not c.is_time]
        return names[:6]
    per_topic = []
    for topic in inv.topics:
        if not topic.timing.count:
            continue
        fields = [
            f"{topic.name}.{f.path}" if f.length is None else f"{topic.name}.{f.path}[0]"
            for f in topic.fields
            if f.type != "string" and not f.path.startswith("header.")
        ]
        if fields:
            per_topic.append(fields)
    chosen: list[str] = []
    for k in range(6):
        for fields in per_topic:
            if k < len(fields) and len(chosen) < 6:
                chosen.append(fields[k])
    return chosen


_REAL = _real_logs()
REAL_IDS, REAL_LOGS = list(_REAL), list(_REAL.values())


@pytest.mark.parametrize("log", REAL_LOGS, ids=REAL_IDS)
def test_real_logs(log: Path) -> None:
    try:
        signals = signals_of(log)
    except VibtoolError:
        pytest.skip("vibtool cannot list this log")
    if not signals:
        pytest.skip("no numeric signals")
    table = log.suffix in (".csv", ".parquet")
    for options in ({}, {"time_source": "log", "nan": "drop", "dedupe": True}):
        if table and options:
            options = {"nan": "drop", "dedupe": True}
        requests = _requests(signals, **options)
        assert_agree(log, requests)
        assert_agree(log, requests[::-1])


def test_real_logs_are_found() -> None:
    names = {p.name for p in REAL_LOGS}
    assert {
        "fake_joint_state.bag",
        "symbol17_rec5.parquet",
        "test_bag_sqlite3",
        "cdr_test",
    } <= names
    realdata("evo/nav2_turtlebot.mcap")  # the rest are in ../shared only
    assert {"tilt_laser.bag", "nav2_turtlebot.mcap", "motor_data.csv"} <= names


def test_real_bag_several_topics() -> None:
    """Several topics of a real ROS 1 bag, read together, agree (and the duplicates are kept in place)."""
    log = realdata("plotjuggler/tilt_laser.bag")
    signals = [
        "/velocity.twist.linear.x",
        "/imu_data.angular_velocity.z",
        "/velocity.twist.angular.z",
        "/gravity_vector.vector.x",
        "/imu_data.linear_acceleration.x",
        "/velocity.twist.linear.x",
    ]
    got = assert_agree(log, _requests(signals, time_source="log", dedupe=True))
    assert [s.name for s in got] == signals


# --------------------------------------------------------------------------- generated logs


def _wrench_lines(n: int) -> str:
    rng = np.random.default_rng(1)
    lines = []
    for k in range(n):
        ns = EPOCH_NS + k * 2_000_000
        f = rng.standard_normal(6)
        lines.append(f"{ns // 10**9},{ns % 10**9},tool," + ",".join(repr(float(v)) for v in f))
    return "\n".join(lines) + "\n"


def _plain_mcap(path: Path, n: int = 400) -> Path:
    """A ros2-profile MCAP of two CDR topics, written with ``mcap``'s Writer."""
    from mcap.writer import Writer

    store = humble()
    t = store.types
    vec = t["geometry_msgs/msg/Vector3"]
    rng = np.random.default_rng(2)
    with path.open("wb") as handle:
        writer = Writer(handle)
        writer.start(profile="ros2", library="vibtool tests")
        channels = {}
        for topic, msgtype in (("/wrench", WRENCH), ("/twist", "geometry_msgs/msg/TwistStamped")):
            text = store.generate_msgdef(msgtype, ros_version=2)[0].encode()
            schema = writer.register_schema(msgtype, "ros2msg", text)
            channels[topic] = (writer.register_channel(topic, "cdr", schema), msgtype)
        for k in range(n):
            ns = EPOCH_NS + k * 2_000_000
            stamp = t["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
            header = t["std_msgs/msg/Header"](stamp=stamp, frame_id="tool")
            a, b, c, d = (vec(*map(float, rng.standard_normal(3))) for _ in range(4))
            messages = {
                "/wrench": t[WRENCH](header=header, wrench=t["geometry_msgs/msg/Wrench"](a, b)),
                "/twist": t["geometry_msgs/msg/TwistStamped"](
                    header=header, twist=t["geometry_msgs/msg/Twist"](c, d)
                ),
            }
            for topic, (channel, msgtype) in channels.items():
                data = bytes(store.serialize_cdr(messages[topic], msgtype))
                writer.add_message(channel, log_time=ns + 1000, data=data, publish_time=ns)
        writer.finish()
    return path


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("logs")
    rng = np.random.default_rng(0)
    n = 300
    frame = pd.DataFrame(
        {
            "time": np.arange(n) / 100.0,
            "a": rng.standard_normal(n),
            "b": rng.standard_normal(n),
            "c": np.round(rng.standard_normal(n), 2),
            "d": np.where(np.arange(n) % 50 == 7, np.nan, rng.standard_normal(n)),
        }
    )
    frame.to_csv(folder / "log.csv", index=False)
    frame.to_parquet(folder / "log.parquet")
    (folder / "echo.csv").write_text(_wrench_lines(n))
    write_json_mcap(
        folder / "json.mcap",
        [
            (
                topic,
                EPOCH_NS + k * 1_000_000 + j,
                {"x": float(k * (j + 1)), "y": -float(k * (j + 3))},
            )
            for k in range(n)
            for j, topic in enumerate(("/p", "/q"))
        ],
    )
    return {
        "csv": folder / "log.csv",
        "parquet": folder / "log.parquet",
        "echo": folder / "echo.csv",
        "json_mcap": folder / "json.mcap",
        "mcap": _plain_mcap(folder / "plain.mcap"),
        "ros1": stiff_ros1_bag(folder / "stiff.bag"),
        "ros2_sqlite3": stiff_ros2_bag(folder / "stiff_sqlite3"),
        "ros2_mcap": stiff_ros2_bag(folder / "stiff_mcap", storage="mcap"),
    }


STIFF = [
    "/wrench.wrench.force.x",
    "/twist.twist.linear.x",
    *[f"/wrench.{f}" for f in WRENCH_FIELDS],
]
SIGNALS: dict[str, list[str]] = {
    "csv": ["a", "b", "c", "d", "2"],
    "parquet": ["a", "b", "c", "d"],
    "echo": WRENCH_FIELDS,
    "json_mcap": ["/p.x", "/q.y", "/p.y", "/q.x"],
    "mcap": [*[f"/wrench.{f}" for f in WRENCH_FIELDS], "/twist.twist.angular.z"],
    "ros1": STIFF,
    "ros2_sqlite3": STIFF,
    "ros2_mcap": STIFF,
}


@pytest.mark.parametrize("kind", list(SIGNALS))
def test_generated_logs(logs: dict[str, Path], kind: str) -> None:
    options: dict[str, object] = {"ros2_csv": WRENCH} if kind == "echo" else {}
    if kind in ("csv", "parquet"):
        options["nan"] = "drop"  # d has gaps
    requests = _requests(SIGNALS[kind], **options)
    got = assert_agree(logs[kind], requests)
    names = [{"2": "a"}.get(s, s) if kind == "csv" else s for s in SIGNALS[kind]]
    assert [s.name for s in got] == names  # a column may be named by its position
    assert len({s.value.tobytes() for s in got}) == len(set(names))  # distinct fields


@pytest.mark.parametrize("kind", ["csv", "mcap", "ros2_sqlite3", "json_mcap"])
def test_errors_are_those_of_the_first_bad_signal(logs: dict[str, Path], kind: str) -> None:
    good = SIGNALS[kind]
    prefix = "" if kind == "csv" else good[0].split(".")[0]
    bad_field = f"{prefix}.no_such_field" if prefix else "no_such_column"
    bad_topic = "/no/such/topic.x"
    for signals in (
        [good[0], bad_field, good[1]],
        [good[0], bad_topic, bad_field],
        [bad_field, good[0], bad_topic],
        [good[1], good[0], bad_topic],
    ):
        assert_agree(logs[kind], _requests(signals))
    with pytest.raises(VibtoolError) as caught:
        read_signals(logs[kind], _requests([good[0], bad_topic]))
    assert str(caught.value) == str(_outcome(logs[kind], SignalRequest(signal=bad_topic))[0][1])


def test_empty_request_list(logs: dict[str, Path]) -> None:
    assert read_signals(logs["csv"], []) == []
    assert read_signals(logs["mcap"], []) == []


@settings(max_examples=40)  # each example reads the log len(picks) + 1 times
@given(
    picks=st.lists(
        st.sampled_from(SIGNALS["mcap"] + ["/twist.twist.linear.y"]), min_size=1, max_size=8
    )
)
def test_any_subset_in_any_order_mcap(logs: dict[str, Path], picks: list[str]) -> None:
    assert_agree(logs["mcap"], _requests(picks))


@given(picks=st.lists(st.sampled_from(["a", "b", "c", "d", "time", "3", "nope"]), max_size=7))
def test_any_subset_in_any_order_csv(logs: dict[str, Path], picks: list[str]) -> None:
    assert_agree(logs["csv"], _requests(picks, nan="interpolate"))


# --------------------------------------------------------------------------- standard input

_STDIN_SCRIPT = """
import json, sys
from vibtool.readers import read_signals
from vibtool.series.request import SignalRequest
requests = [
    SignalRequest(signal=s, ros2_csv=sys.argv[2] or None, nan="drop") for s in sys.argv[1].split(",")
]
out = [
    {"t": s.time.tolist(), "y": s.value.tolist(), "name": s.name, "notes": list(s.notes)}
    for s in read_signals("-", requests)
]
json.dump(out, sys.stdout)
"""


@pytest.mark.parametrize("kind", ["csv", "parquet", "echo"])
def test_standard_input_is_read_once(logs: dict[str, Path], kind: str) -> None:
    """A real process reads several signals from its standard input (readable only once)."""
    signals = SIGNALS[kind]
    ros2_csv = WRENCH if kind == "echo" else ""
    done = subprocess.run(
        [sys.executable, "-c", _STDIN_SCRIPT, ",".join(signals), ros2_csv],
        input=logs[kind].read_bytes(),
        capture_output=True,
        check=False,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr.decode()
    got = json.loads(done.stdout)
    assert len(got) == len(signals)
    for item, name in zip(got, signals):
        request = SignalRequest(signal=name, ros2_csv=ros2_csv or None, nan="drop")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the gaps d's NaN rows leave
            alone = read_signal(logs[kind], request)
        assert np.array_equal(np.array(item["t"]), alone.time)
        assert np.array_equal(np.array(item["y"]), alone.value)
        assert item["name"] == alone.name
        notes = [n.replace(str(logs[kind]), "<stdin>") for n in alone.notes]
        assert item["notes"] == notes


def test_standard_input_refused_for_message_logs(logs: dict[str, Path]) -> None:
    done = subprocess.run(
        [sys.executable, "-c", _STDIN_SCRIPT, "/wrench.wrench.force.x,/twist.twist.linear.x", ""],
        input=logs["mcap"].read_bytes(),
        capture_output=True,
        check=False,
        timeout=120,
    )
    assert done.returncode != 0
    assert "a MCAP file cannot be read from standard input" in done.stderr.decode()


# --------------------------------------------------------------------------- one read


@pytest.mark.parametrize("kind", ["mcap", "json_mcap", "ros1", "ros2_sqlite3", "ros2_mcap", "csv"])
@pytest.mark.filterwarnings("ignore::vibtool.errors.VibtoolWarning")
def test_the_log_is_opened_as_often_as_for_one_signal(
    logs: dict[str, Path], kind: str, tmp_path: Path
) -> None:
    """Six signals on two topics cost the file opens of one signal of each topic, not six times one."""
    signals = SIGNALS[kind]
    topics = list(dict.fromkeys(s.split(".")[0] for s in signals))
    per_topic = [next(s for s in signals if s.startswith(t)) for t in topics]
    options = {"nan": "drop"}

    def opened(picked: list[str], where: str) -> list[str]:
        log = fresh_copy(logs[kind], tmp_path / where)
        with opens(log) as seen:
            read_signals(log, _requests(picked, **options))
        return seen

    one = opened(signals[:1], "one")
    assert one  # the observable works: reading opens the log
    every = opened(signals, "every")
    topic_each = opened(per_topic, "topics")
    assert sorted(every) == sorted(topic_each)
    if kind in ("json_mcap", "csv", "ros1"):  # one pass over the file for every topic
        assert sorted(every) == sorted(one)
    loop = tmp_path / "loop"
    log = fresh_copy(logs[kind], loop)
    with opens(log) as seen:
        for request in _requests(signals, **options):
            read_signal(log, request)
    assert len(seen) > len(every)


def test_signal_requests_differ_only_in_signal(logs: dict[str, Path]) -> None:
    """The options of the first request hold for all (the stub's contract), here as read_signal's."""
    requests = [dataclasses.replace(r, nan="drop") for r in _requests(["a", "d"])]
    got = assert_agree(logs["csv"], requests)
    assert len(got[1].value) < len(got[0].value)  # NaN rows dropped from d only
