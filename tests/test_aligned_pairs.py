"""A force and a velocity from two topics of one log, put on one time base.

The logs are written with the real writers (rosbags' ROS 2 Writer with MCAP
storage, and ``mcap_ros2``): ``/wrench`` (WrenchStamped, ~1 kHz, jittered
stamps, starting later) and ``/joint_states`` (JointState, 500 Hz). The
expected force is numpy's interpolation of the values written, at the stamps
written (not read back), and the expected energy the library's passivity
observer on those arrays.
"""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from bag_helpers import EPOCH_NS, humble, write_ros2_bag
from cli_helpers import STIFF_CSV, assert_clean_error, run, run_process
from hypothesis import given, settings
from hypothesis import strategies as st

from vibtool.analysis.inputs import GAP_STEPS, MAX_RATE_RATIO, align_signals, read_columns
from vibtool.baselines.passivity import passivity_observer
from vibtool.errors import DataError, VibtoolWarning
from vibtool.readers import read_signal
from vibtool.series.request import Signal, SignalRequest

FORCE = "/wrench.wrench.force.x"
VELOCITY = "/joint_states.velocity[a]"


def _force(t):
    return 3.0 * np.sin(2 * np.pi * 7.0 * t) + 0.5


def _velocity(t):
    return 0.1 * np.cos(2 * np.pi * 7.0 * t + 0.3)


def _stamps(hz: float, start: float, duration: float, jitter_ns: int = 0, seed: int = 0):
    k = np.arange(int(round(duration * hz)))
    ns = EPOCH_NS + np.round((start + k / hz) * 1e9).astype(np.int64)
    if jitter_ns:
        ns = ns + np.random.default_rng(seed).integers(-jitter_ns, jitter_ns, ns.size)
    return ns


def _stamp(ns: int) -> dict:
    return {"sec": int(ns) // 10**9, "nanosec": int(ns) % 10**9}


def _records(force_ns, velocity_ns, *, velocity_topic="/joint_states"):
    """(log_ns, topic, msgtype, message dict) of both topics, in log-time order."""
    out = []
    for ns in force_ns:
        fx = float(_force((ns - EPOCH_NS) / 1e9))
        vec = {"x": fx, "y": 1.0, "z": 2.0}
        wrench = {"force": vec, "torque": {"x": 0.0, "y": 0.0, "z": 0.0}}
        message = {"header": {"stamp": _stamp(ns), "frame_id": "tool"}, "wrench": wrench}
        out.append((int(ns) + 40_000, "/wrench", "geometry_msgs/msg/WrenchStamped", message))
    for ns in velocity_ns:
        v = float(_velocity((ns - EPOCH_NS) / 1e9))
        if velocity_topic == "/twist":  # no header: timed by the log
            zero = {"x": 0.0, "y": 0.0, "z": 0.0}
            message = {"linear": {"x": v, "y": 0.0, "z": 0.0}, "angular": zero}
            out.append((int(ns) + 90_000, "/twist", "geometry_msgs/msg/Twist", message))
            continue
        message = {
            "header": {"stamp": _stamp(ns), "frame_id": ""},
            "name": ["a"],
            "position": [0.0],
            "velocity": [v],
            "effort": [0.0],
        }
        out.append((int(ns) + 90_000, "/joint_states", "sensor_msgs/msg/JointState", message))
    return sorted(out, key=lambda r: r[0])


#: The message type of each nested field the records hold as a dict.
NESTED = {
    "header": "std_msgs/msg/Header",
    "stamp": "builtin_interfaces/msg/Time",
    "wrench": "geometry_msgs/msg/Wrench",
    "force": "geometry_msgs/msg/Vector3",
    "torque": "geometry_msgs/msg/Vector3",
    "linear": "geometry_msgs/msg/Vector3",
    "angular": "geometry_msgs/msg/Vector3",
}


def _typed(store, msgtype: str, value: dict):
    """A rosbags message object of ``msgtype`` from a record's dict."""
    fields = {}
    for name, v in value.items():
        if isinstance(v, dict):
            v = _typed(store, NESTED[name], v)
        elif isinstance(v, list) and name != "name":
            v = np.asarray(v, dtype=np.float64)
        fields[name] = v
    return store.types[msgtype](**fields)


def write_rosbags_mcap(path: Path, records) -> Path:
    """The records as a ROS 2 bag with MCAP storage (rosbags' Writer)."""
    store = humble()
    typed = [(topic, msgtype, ns, _typed(store, msgtype, m)) for ns, topic, msgtype, m in records]
    return write_ros2_bag(path, typed, storage="mcap")


def write_mcap_ros2(path: Path, records) -> Path:
    """The records as an MCAP file written by ``mcap_ros2`` (definitions from rosbags)."""
    from mcap_ros2.writer import Writer

    store = humble()
    with path.open("wb") as handle:
        writer = Writer(handle)
        schemas = {}
        for ns, topic, msgtype, message in records:
            if msgtype not in schemas:
                text = store.generate_msgdef(msgtype, ros_version=2)[0]
                schemas[msgtype] = writer.register_msgdef(msgtype, text)
            writer.write_message(topic, schemas[msgtype], message, log_time=ns, publish_time=ns)
        writer.finish()
    return path


WRITERS = {"rosbags-mcap": write_rosbags_mcap, "mcap_ros2": write_mcap_ros2}


def _reference(force_ns, velocity_ns):
    """Times (s from the first velocity stamp), force and velocity, aligned by numpy."""
    tv = (velocity_ns - velocity_ns[0]) / 1e9
    tf = (force_ns - velocity_ns[0]) / 1e9
    keep = (tv >= tf[0]) & (tv <= tf[-1])
    fvals = _force((force_ns - EPOCH_NS) / 1e9)
    vvals = _velocity((velocity_ns[keep] - EPOCH_NS) / 1e9)
    return tv[keep], np.interp(tv[keep], tf, fvals), vvals, int(np.count_nonzero(~keep))


def _log(tmp_path, writer="rosbags-mcap", *, force_hz=1000.0, velocity_hz=500.0, gap=None):
    force_ns = _stamps(force_hz, 0.0123, 1.5, jitter_ns=20_000)
    if gap is not None:
        t = (force_ns - EPOCH_NS) / 1e9
        force_ns = force_ns[(t < gap[0]) | (t > gap[1])]
    velocity_ns = _stamps(velocity_hz, 0.0, 1.6)
    name = "log" if writer == "rosbags-mcap" else "log.mcap"
    path = WRITERS[writer](tmp_path / name, _records(force_ns, velocity_ns))
    return path, force_ns, velocity_ns


def _passivity(path, *extra, runner=run):
    return runner(
        "analyze",
        path,
        "--observer",
        "passivity",
        "--force-column",
        FORCE,
        "--velocity-column",
        VELOCITY,
        "--format",
        "json",
        *extra,
    )


@pytest.mark.parametrize("writer", sorted(WRITERS))
def test_passivity_on_two_topics_interpolates_the_force_onto_the_velocity(tmp_path, writer):
    path, force_ns, velocity_ns = _log(tmp_path, writer)
    proc = _passivity(path, runner=run_process)  # the installed command, as a process
    assert proc.returncode == 0, proc.stderr.decode()
    rows = pd.DataFrame(json.loads(proc.stdout))
    t, f, v, dropped = _reference(force_ns, velocity_ns)
    assert dropped > 0  # the force starts later and ends earlier: velocity samples dropped
    assert np.array_equal(rows["time"].to_numpy(), t)
    assert np.array_equal(rows["velocity"].to_numpy(), v)
    np.testing.assert_allclose(rows["force"].to_numpy(), f, rtol=0, atol=1e-9)
    ref = passivity_observer(t, f, v)
    np.testing.assert_allclose(rows["energy"].to_numpy(), ref.energy, rtol=1e-9, atol=1e-12)
    err = proc.stderr.decode()
    assert f"interpolated linearly onto the times of the velocity {VELOCITY}" in err
    assert f"{t.size} samples, where both have data ({dropped - 44} velocity samples before" in err
    assert re.search(r"force\.x \((999|1000)(\.\d)? Hz\) was", err) and "(500 Hz)" in err
    assert "Warning" not in err


def test_compare_on_two_topics_judges_the_aligned_samples(tmp_path):
    path, force_ns, velocity_ns = _log(tmp_path)
    proc = run(
        "compare",
        path,
        "--force-column",
        FORCE,
        "--velocity-column",
        VELOCITY,
        "--calm",
        "0:0.5",
        "--vibrating",
        "0.6:1.4",
        "--format",
        "json",
    )
    assert proc.returncode == 0, proc.stderr.decode()
    (case,) = json.loads(proc.stdout)["cases"]
    t, f, v, _ = _reference(force_ns, velocity_ns)
    assert case["samples"] == t.size
    passivity = next(o for o in case["observers"] if o["observer"] == "passivity")
    assert passivity["ran"]
    ref = passivity_observer(t, f, v, sample_period=float(np.median(np.diff(t))))
    assert passivity["details"]["final_energy_j"] == pytest.approx(ref.energy[-1], rel=1e-9)
    assert any("interpolated linearly" in n for n in case["notes"])


def test_signals_of_the_same_rows_are_returned_as_read():
    request = SignalRequest()
    columns = {"force_column": "force", "velocity_column": "velocity"}
    aligned = read_columns(STIFF_CSV, request, columns, base="velocity_column")
    plain = {k: read_signal(STIFF_CSV, SignalRequest(signal=c)) for k, c in columns.items()}
    for key in columns:
        a, b = aligned[key], plain[key]
        assert np.array_equal(a.time, b.time) and np.array_equal(a.value, b.value)
        assert (a.notes, a.time_name, a.origin_ns) == (b.notes, b.time_name, None)
    assert not any("interpolated" in n for s in aligned.values() for n in s.notes)


def test_one_topic_twice_is_not_interpolated(tmp_path):
    path, _, velocity_ns = _log(tmp_path)
    out = read_columns(
        path,
        SignalRequest(),
        {"force_column": "/joint_states.position[a]", "velocity_column": VELOCITY},
        base="velocity_column",
    )
    assert out["force_column"].time.size == velocity_ns.size
    assert not any("interpolated" in n for n in out["force_column"].notes)


def test_table_columns_with_different_rows_are_still_refused(tmp_path):
    path = tmp_path / "gap.csv"
    path.write_text("time,force,velocity\n0,1,1\n0.5,,1\n1,1,1\n1.5,1,1\n")
    with warnings.catch_warnings(), pytest.raises(DataError, match="same times"):
        warnings.simplefilter("ignore", VibtoolWarning)  # the dropped row's irregular step
        read_columns(
            path,
            SignalRequest(nan="drop"),
            {"force_column": "force", "velocity_column": "velocity"},
            base="velocity_column",
        )


def test_topics_on_different_clocks_are_refused_unless_both_use_the_log_time(tmp_path):
    force_ns = _stamps(1000.0, 0.01, 1.0)
    velocity_ns = _stamps(500.0, 0.0, 1.0)
    path = write_rosbags_mcap(
        tmp_path / "log", _records(force_ns, velocity_ns, velocity_topic="/twist")
    )
    args = ["--force-column", FORCE, "--velocity-column", "/twist.linear.x"]
    line = assert_clean_error(run("analyze", path, "--observer", "passivity", *args))
    assert "header.stamp" in line and "log time" in line and "--time-source log" in line
    proc = run("analyze", path, "--observer", "passivity", *args, "--time-source", "log")
    assert proc.returncode == 0, proc.stderr.decode()


def test_topics_that_do_not_overlap_are_refused(tmp_path):
    force_ns = _stamps(1000.0, 2.0, 0.5)
    velocity_ns = _stamps(500.0, 0.0, 1.0)
    path = write_rosbags_mcap(tmp_path / "log", _records(force_ns, velocity_ns))
    line = assert_clean_error(_passivity(path))
    assert "do not overlap" in line and "--force-column" in line


def test_rates_too_far_apart_are_refused_and_the_ratio_is_said(tmp_path):
    path, _, _ = _log(tmp_path, force_hz=1000.0, velocity_hz=50.0)
    line = assert_clean_error(_passivity(path))
    assert "a factor of 20" in line and f"more than {MAX_RATE_RATIO:g}" in line
    assert re.search(r"force\.x' \(999(\.\d)? Hz\)", line) and "(50 Hz)" in line


def test_a_gap_in_the_force_is_refused(tmp_path):
    path, _, _ = _log(tmp_path, gap=(0.5, 0.52))
    line = assert_clean_error(_passivity(path))
    assert "gap of 0.02" in line and "--force-column" in line


def test_a_short_gap_is_interpolated_across(tmp_path):
    # 3 ms missing at 1 kHz beside 500 Hz: shorter than GAP_STEPS x 2 ms
    assert 0.004 * GAP_STEPS > 0.004
    path, _, _ = _log(tmp_path, gap=(0.5, 0.503))
    assert _passivity(path).returncode == 0


def _signal(t, value, origin_ns, name):
    return Signal(
        np.asarray(t, float),
        np.asarray(value, float),
        name,
        "/x.header.stamp",
        "log",
        origin_ns=origin_ns,
    )


@settings(max_examples=60, deadline=None)
@given(
    base_hz=st.floats(50, 2000),
    ratio=st.floats(1 / MAX_RATE_RATIO * 1.01, MAX_RATE_RATIO * 0.99),
    offset_ms=st.integers(-30, 30),
    n=st.integers(20, 300),
)
def test_alignment_equals_numpy_interpolation_and_never_extrapolates(base_hz, ratio, offset_ms, n):
    tb = np.arange(n) / base_hz
    other_hz = base_hz * ratio
    to = np.arange(int(n * ratio) + 2) / other_hz
    vo = np.sin(3.0 * to) + to
    b = _signal(tb, np.cos(tb), 10**12, "v")
    o = _signal(to, vo, 10**12 + offset_ms * 10**6, "f")
    try:
        out = align_signals({"f": o, "v": b}, "v")
    except DataError as exc:
        assert "do not overlap" in str(exc)
        return
    shifted = to + offset_ms / 1e3
    keep = (tb >= shifted[0]) & (tb <= shifted[-1])
    assert np.array_equal(out["v"].time, tb[keep]) and np.array_equal(out["f"].time, tb[keep])
    assert np.array_equal(out["v"].value, np.cos(tb)[keep])
    np.testing.assert_allclose(out["f"].value, np.interp(tb[keep], shifted, vo), atol=1e-12)
    assert list(out) == ["f", "v"]


def test_topics_with_the_same_steps_but_other_start_times_are_not_paired_row_by_row(tmp_path):
    # the same relative times, 20 s apart on the log's clock: no overlap, not "the same rows"
    force_ns = _stamps(500.0, 20.0, 1.0)
    velocity_ns = _stamps(500.0, 0.0, 1.0)
    path = write_rosbags_mcap(tmp_path / "log", _records(force_ns, velocity_ns))
    line = assert_clean_error(_passivity(path))
    assert "do not overlap" in line and "--force-column 20 to 20.998" in line, line
    # 1 ms apart: interpolated onto the velocity's times, not paired sample by sample
    force_ns = _stamps(500.0, 0.001, 1.0)
    path = write_rosbags_mcap(tmp_path / "near", _records(force_ns, velocity_ns))
    proc = _passivity(path)
    assert proc.returncode == 0, proc.stderr.decode()
    rows = pd.DataFrame(json.loads(proc.stdout))
    t, f, v, dropped = _reference(force_ns, velocity_ns)
    assert dropped == 1 and np.array_equal(rows["time"].to_numpy(), t)
    np.testing.assert_allclose(rows["force"].to_numpy(), f, rtol=0, atol=1e-9)
    assert "interpolated linearly" in proc.stderr.decode()


def test_topics_with_the_same_steps_on_two_clocks_are_refused(tmp_path):
    force_ns = _stamps(500.0, 0.0, 1.0)
    path = write_rosbags_mcap(
        tmp_path / "log", _records(force_ns, force_ns, velocity_topic="/twist")
    )
    args = ["--force-column", FORCE, "--velocity-column", "/twist.linear.x"]
    line = assert_clean_error(run("analyze", path, "--observer", "passivity", *args))
    assert "header.stamp" in line and "--time-source log" in line
