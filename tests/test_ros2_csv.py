"""``--ros2-csv TYPE``: ``ros2 topic echo --csv`` output, offline and as a stream.

Messages are built with rosbags' type store and written here as ros2cli's
``message_to_csv`` writes them (fields in declaration order, nested messages
flattened, arrays inline, no comma before a message's first non-empty field,
``str()`` of every value); reading them back must give every value exactly.
"""

from __future__ import annotations

import dataclasses
import os
import select
import subprocess
import tempfile
import time
import warnings
from unittest import mock

import numpy as np
import pytest
from cli_helpers import assert_clean_error, run, vibtool_command
from hypothesis import given
from hypothesis import strategies as st
from test_stream_reader import ROWS, same_bits, shown

from vibtool.errors import DataError, InputError, VibtoolError
from vibtool.readers import read_signal
from vibtool.readers.tabular import text as line_input
from vibtool.readers.tabular.ros2_csv import Ros2CsvStream, read_ros2_csv
from vibtool.series.request import SignalRequest

WRENCH = "geometry_msgs/msg/WrenchStamped"
JOINTS = "sensor_msgs/msg/JointState"
IMU = "sensor_msgs/msg/Imu"
ARRAY = "std_msgs/msg/Float64MultiArray"


def _types():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE).types


TYPES = _types()


# --------------------------------------------------------------------------- the writer


def message_to_csv(msg) -> str:
    """One message as ``ros2 topic echo --csv`` prints it (ros2cli's message_to_csv)."""
    out = ""
    for field in dataclasses.fields(msg):
        if field.name.startswith("__"):  # rosbags' __msgtype__ is no message field
            continue
        if out:  # ros2cli adds the comma only once something was written
            out += ","
        out += _text(getattr(msg, field.name))
    return out


def _text(value) -> str:
    if isinstance(value, list | tuple | np.ndarray):
        out = ""
        for element in value:
            if out:
                out += ","
            out += _text(element)
        return out
    if isinstance(value, bool | int | float | str | bytes | np.number):
        return str(value)
    return message_to_csv(value)


def header(ns: int, frame: str = "base"):
    stamp = TYPES["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
    return TYPES["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)


def vector(x: float, y: float, z: float):
    return TYPES["geometry_msgs/msg/Vector3"](x=x, y=y, z=z)


def wrench(ns: int, force: tuple, torque: tuple = (0.1, 0.2, 0.3)):
    body = TYPES["geometry_msgs/msg/Wrench"](force=vector(*force), torque=vector(*torque))
    return TYPES[WRENCH](header=header(ns), wrench=body)


def joints(ns: int, names: list[str], position, velocity=(), effort=()):
    return TYPES[JOINTS](
        header=header(ns, ""),
        name=list(names),
        position=np.array(position, dtype=np.float64),
        velocity=np.array(velocity, dtype=np.float64),
        effort=np.array(effort, dtype=np.float64),
    )


def lines(messages) -> bytes:
    return "".join(message_to_csv(m) + "\n" for m in messages).encode()


def read(data: bytes, request: SignalRequest):
    """``("ok", t, y, notes)`` or ``("error", class, message)``, offline."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            signal = read_ros2_csv(data, request, source="log")
        except VibtoolError as exc:
            return "error", type(exc), shown(exc)
    return "ok", signal.time, signal.value, list(signal.notes)


def read_stream(data: bytes, request: SignalRequest, block: int | None):
    """As :func:`read`, through :class:`Ros2CsvStream` reading ``block`` bytes at a time."""
    with tempfile.TemporaryFile() as handle:
        handle.write(data)
        handle.seek(0)
        patch = mock.patch.object(line_input, "BLOCK_BYTES", block or line_input.BLOCK_BYTES)
        with patch:
            try:
                stream = Ros2CsvStream(handle, request, source="log")
                parts = list(stream.chunks())
            except VibtoolError as exc:
                return "error", type(exc), shown(exc)
    t = np.concatenate([p[0] for p in parts]) if parts else np.empty(0)
    y = np.concatenate([p[1] for p in parts]) if parts else np.empty(0)
    return "ok", t, y, list(stream.notes)


def assert_agree(data: bytes, request: SignalRequest, block: int | None = None):
    """Offline and stream give the same samples and notes, or the same error and rows."""
    off, on = read(data, request), read_stream(data, request, block)
    assert off[0] == on[0], (off, on)
    if off[0] == "ok":
        assert same_bits(off[1], on[1]) and same_bits(off[2], on[2]) and off[3] == on[3]
    else:
        assert on[1] is off[1] and ROWS.findall(on[2]) == ROWS.findall(off[2]), (off, on)
    return off


# --------------------------------------------------------------------------- round trips

floats = st.floats(allow_nan=False, allow_infinity=False)


@st.composite
def stamps(draw, n: int) -> list[int]:
    start = draw(st.integers(0, 2**31 - 100)) * 10**9 + draw(st.integers(0, 10**9 - 1))
    steps = draw(st.lists(st.integers(1, 10**8), min_size=n - 1, max_size=n - 1))
    return list(np.cumsum([start, *steps]).tolist())


@given(
    st.lists(st.tuples(floats, floats, floats), min_size=2, max_size=40),
    st.sampled_from(["wrench.force.x", "wrench.force.z", "wrench.torque.y"]),
    st.data(),
)
def test_wrench_round_trip(forces, signal, data):
    times = data.draw(stamps(len(forces)))
    messages = [wrench(ns, f, (f[2], f[1], f[0])) for ns, f in zip(times, forces, strict=True)]
    off = assert_agree(
        lines(messages),
        SignalRequest(ros2_csv=WRENCH, signal=signal),
        data.draw(st.sampled_from([None, 7, 100])),
    )
    assert off[0] == "ok", off[2]
    part, axis = signal.split(".")[1:]
    expected = [getattr(getattr(m.wrench, part), axis) for m in messages]
    np.testing.assert_array_equal(off[2], expected)


def test_imu_fixed_arrays_and_float32():
    """Fixed-size covariance arrays; float32 sequences come out as numpy prints them."""
    imu = TYPES[IMU]
    quat = TYPES["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
    messages = [
        imu(
            header=header(10**9 + k * 10**7),
            orientation=quat,
            orientation_covariance=np.arange(9.0) + k,
            angular_velocity=vector(0.1 * k, 0.0, 0.0),
            angular_velocity_covariance=np.zeros(9),
            linear_acceleration=vector(0.0, 0.0, 9.81),
            linear_acceleration_covariance=np.ones(9),
        )
        for k in range(20)
    ]
    for signal, expect in (
        ("orientation_covariance[4]", [4.0 + k for k in range(20)]),
        ("angular_velocity.x", [0.1 * k for k in range(20)]),
    ):
        off = assert_agree(lines(messages), SignalRequest(ros2_csv=IMU, signal=signal), 11)
        np.testing.assert_array_equal(off[2], expect)
    values = np.array([0.1, 0.2, 1e-7], dtype=np.float32)
    pj = TYPES["sensor_msgs/msg/ChannelFloat32"](name="c", values=values)
    text = message_to_csv(pj)
    assert text == "c,0.1,0.2,1e-07"  # numpy's shortest float32 text, as rclpy prints it


# --------------------------------------------------------------------------- the rules


def test_times_are_exact_nanoseconds_since_the_first_message():
    start = 1_700_000_000 * 10**9 + 999_999_999
    messages = [wrench(start + k * 1_000_001, (k, 0.0, 0.0)) for k in range(5)]
    off = read(lines(messages), SignalRequest(ros2_csv=WRENCH, signal="wrench.force.x"))
    assert off[1].tolist() == [k * 1_000_001 / 1e9 for k in range(5)]
    assert off[3][0] == (
        "times are header.stamp in seconds since the first message, stamped "
        "2023-11-14T22:13:20.999999999Z (1700000000999999999 ns since the epoch)"
    )


def test_a_line_of_another_field_count_names_the_type_and_its_fields():
    good = lines([wrench(k * 10**6, (1.0, 2.0, 3.0)) for k in range(300)]).decode().splitlines()
    good[199] = good[199].rsplit(",", 1)[0]
    data = ("\n".join(good) + "\n").encode()
    for block in (None, 5):
        off = assert_agree(data, SignalRequest(ros2_csv=WRENCH, signal="wrench.force.x"), block)
        assert off[1] is InputError
        assert "row 200 has 8 comma-separated fields, which do not fit " + WRENCH in off[2]
        assert "header.stamp.sec, header.stamp.nanosec, header.frame_id, wrench.force.x" in off[2]


def test_earlier_bad_sample_wins_over_a_later_bad_line():
    rows_ = [message_to_csv(wrench(k * 10**6, (k, 0.0, 0.0))) for k in range(50)]
    rows_[20] = rows_[19]  # logged twice
    rows_[40] = "x"
    data = ("\n".join(rows_) + "\n").encode()
    for block in (None, 3, 10_000):
        off = assert_agree(data, SignalRequest(ros2_csv=WRENCH, signal="wrench.force.x"), block)
        assert off[1] is DataError and "repeats at row 21" in off[2] and "--dedupe" in off[2]
        ok = assert_agree(
            data.replace(b"\nx\n", b"\n"),
            SignalRequest(ros2_csv=WRENCH, signal="wrench.force.x", dedupe=True),
            block,
        )
        assert ok[0] == "ok" and ok[2].size == 48 and "dropped 1 repeated sample" in ok[3][-1]


@pytest.mark.parametrize(
    ("request_", "needle"),
    [
        (SignalRequest(ros2_csv="std_msgs/msg/Float64"), "has no header stamp"),
        (SignalRequest(ros2_csv=WRENCH), "--signal wrench.force.x"),
        (SignalRequest(ros2_csv=WRENCH, signal="wrench.force.q"), "did you mean 'wrench.force.z'"),
        (SignalRequest(ros2_csv=WRENCH, signal="wrench.force"), "is a message, not a number"),
        (SignalRequest(ros2_csv="geometry_msgs/msg/Wrenchstamped", signal="x"), "did you mean"),
        (
            SignalRequest(ros2_csv=WRENCH, signal="wrench.force.x", time_source="log"),
            "no log times",
        ),
        (
            SignalRequest(ros2_csv=WRENCH, signal="wrench.force.x", time="header.stamp"),
            "pass neither --time nor --time-source log",
        ),
    ],
)
def test_requests_that_cannot_work(request_, needle):
    data = lines([wrench(k, (1.0, 2.0, 3.0)) for k in range(3)])
    off = assert_agree(data, request_)
    assert off[1] is InputError and needle in off[2], off[2]


@pytest.mark.parametrize("msgtype", [JOINTS, ARRAY])
def test_types_with_a_variable_length_sequence_are_refused(msgtype):
    """Their lines have no fixed fields (the limit docs/inputs.md states): a bag reads them."""
    data = lines([joints(k, ["a", "b"], [1.0, 2.0]) for k in range(3)])
    off = assert_agree(data, SignalRequest(ros2_csv=msgtype, signal="position[0]", rate=10.0))
    assert off[1] is InputError and "a fixed number of fields" in off[2]
    assert "ros2 bag record" in off[2] and "[]" in off[2]


def test_index_beyond_a_fixed_array():
    off = assert_agree(b"1,2\n", SignalRequest(ros2_csv=IMU, signal="orientation_covariance[9]"))
    assert off[1] is InputError and "has 9 elements" in off[2] and "below 9" in off[2]


def test_ros1_style_type_name_and_blank_lines():
    data = b"\n" + lines([wrench(k * 10**6, (k, 0.0, 0.0)) for k in range(4)]).replace(
        b"\n", b"\r\n\n"
    )
    off = assert_agree(
        data, SignalRequest(ros2_csv="geometry_msgs/WrenchStamped", signal="wrench.force.x"), 2
    )
    assert off[2].tolist() == [0.0, 1.0, 2.0, 3.0]


def test_a_csv_file_goes_through_the_csv_reader(tmp_path):
    path = tmp_path / "wrench.csv"
    path.write_bytes(lines([wrench(k * 10**6, (k, 0.0, 0.0)) for k in range(4)]))
    signal = read_signal(path, SignalRequest(ros2_csv=WRENCH, signal="wrench.force.x"))
    assert signal.value.tolist() == [0.0, 1.0, 2.0, 3.0] and signal.time_name == "header.stamp"
    assert signal.name == "wrench.force.x" and signal.source == str(path)


# --------------------------------------------------------------------------- end to end


def wrench_log(n: int = 600) -> bytes:
    return lines(
        [
            wrench(1_700_000_000 * 10**9 + k * 2_000_000, (np.sin(0.3 * k), 0.0, 0.0))
            for k in range(n)
        ]
    )


ARGS = ("analyze", "-", "--ros2-csv", WRENCH, "--signal", "wrench.force.x", "--format", "csv")


def test_cli_pipe_offline_and_stream_agree(tmp_path):
    data = wrench_log()
    offline = run(*ARGS, input=data)
    stream = run(*ARGS, "--stream", input=data)
    assert offline.returncode == 0, offline.stderr.decode()
    assert stream.returncode == 0, stream.stderr.decode()
    assert offline.stdout == stream.stdout
    rows_ = offline.stdout.decode().splitlines()
    assert rows_[0] == "time,value,index_raw,index,eta" and len(rows_) == 601
    assert rows_[2].startswith("0.002,0.29552020666133955,")
    assert "Note: times are header.stamp" in offline.stderr.decode()
    path = tmp_path / "w.csv"
    path.write_bytes(data)
    from_file = run("analyze", path, *ARGS[2:])
    assert from_file.stdout == offline.stdout


def test_cli_stream_rows_come_out_while_stdin_is_open():
    proc = subprocess.Popen(
        [*vibtool_command(), *ARGS, "--stream"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        proc.stdin.write(wrench_log(300))  # more than the 256 samples held back for T_s
        proc.stdin.flush()
        got = b""
        deadline = time.monotonic() + 60
        while got.count(b"\n") < 301 and time.monotonic() < deadline:
            ready, _, _ = select.select([proc.stdout], [], [], 1.0)
            if ready:
                got += os.read(proc.stdout.fileno(), 65536)
        assert got.count(b"\n") == 301, got[-200:]
        assert proc.poll() is None
    finally:
        proc.stdin.close()
        proc.wait(timeout=60)
    assert proc.returncode == 0, proc.stderr.read().decode()


def test_cli_bad_line_is_one_error_line():
    data = wrench_log(10) + b"1,2,3\n"
    for stream in ([], ["--stream"]):
        line = assert_clean_error(run(*ARGS, *stream, input=data))
        assert "row 11 has 3 comma-separated fields" in line and WRENCH in line


def test_cli_header_less_type_needs_a_rate():
    line = assert_clean_error(
        run(
            "analyze",
            "-",
            "--ros2-csv",
            "std_msgs/msg/Float64",
            "--format",
            "csv",
            input=b"1.0\n2.0\n",
        )
    )
    assert "--rate HZ" in line
    proc = run(
        "analyze",
        "-",
        "--ros2-csv",
        "std_msgs/msg/Float64",
        "--rate",
        "100",
        "--format",
        "csv",
        input="".join(f"{k % 3}.5\n" for k in range(300)).encode(),
    )
    assert proc.returncode == 0, proc.stderr.decode()
    assert proc.stdout.decode().splitlines()[2].startswith("0.01,1.5,")


def test_tempfile_helper_reads_like_a_pipe():
    """The stream helper above must really stream: blocks of 1 byte still give all rows."""
    data = wrench_log(20)
    off = read_stream(data, SignalRequest(ros2_csv=WRENCH, signal="wrench.force.x"), 1)
    assert off[0] == "ok" and off[1].size == 20


def test_no_lines():
    off = assert_agree(b"\n\n", SignalRequest(ros2_csv=WRENCH, signal="wrench.force.x"))
    assert off[1] is InputError and "has no lines" in off[2]


@pytest.mark.parametrize(
    ("given", "meant"),
    [("WrenchStampd", "geometry_msgs/msg/WrenchStamped"), ("Twst", "geometry_msgs/msg/Twist")],
)
def test_a_misspelt_bare_type_gets_the_types_it_may_mean(given, meant):
    line = assert_clean_error(run("analyze", "-", "--ros2-csv", given, input=b"1,2\n"))
    assert f"unknown message type {given!r}; did you mean {meant}" in line


def test_a_type_of_thousands_of_characters_is_quoted_short():
    # found by fuzzing options with another seed: the type was quoted whole (5000 characters)
    line = assert_clean_error(run("analyze", "-", "--ros2-csv", "1" * 5000, input=b"1,2\n"))
    assert "(5000 characters)" in line and len(line) < 200
