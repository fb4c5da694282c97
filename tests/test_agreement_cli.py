"""The parts agree (issue 18): every example a new user tried, through the ``vibtool`` command.

Each test runs the real command in a subprocess on a log it writes in
``tmp_path`` (pandas, rosbags' writer); the tests on the shared real logs skip
where ``../shared/realdata`` is absent. A message that suggests a command is
tested by running that command, as printed, on the log that made it.
"""

from __future__ import annotations

import io
import json
import re
import shlex
import shutil
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from bag_helpers import (
    EPOCH_NS,
    humble,
    joint_state_message,
    realdata,
    stiff_ros2_bag,
    wrench_message,
    write_ros2_bag,
)
from cli_helpers import run_process
from hypothesis import given
from hypothesis import strategies as st

from vibtool.errors import VibtoolWarning, arg
from vibtool.series.segments import on_log, parse_segment
from vibtool.survey import survey

#: The first sample of the table log: its time column does not start at 0.
T0 = 23.37


def _ok(*args: object, cwd: Path | None = None):
    proc = run_process(*args, cwd=cwd)
    assert proc.returncode == 0, proc.stderr.decode()
    return proc


def _said(proc) -> str:
    return proc.stderr.decode()


def _suggested(text: str, pattern: str) -> list[str]:
    """The command a message suggests, as a shell would split it."""
    found = re.search(pattern, text)
    assert found, text
    words = shlex.split(found.group(1))
    assert words[0] == "vibtool", words
    return words[1:]


@pytest.fixture
def table_log(tmp_path: Path) -> Path:
    """A 1 kHz log whose time column runs from 23.37 s, calm, then vibrating at 12 Hz."""
    t = T0 + np.arange(4408) / 1000.0
    rng = np.random.default_rng(0)
    burst = (t > 25.1) & (t < 27.8)
    force = 2 * np.sin(2 * np.pi * 0.5 * t) + np.where(burst, 3 * np.sin(2 * np.pi * 12 * t), 0.0)
    force += 0.01 * rng.standard_normal(t.size)
    path = tmp_path / "question1a_rigid.csv"
    pd.DataFrame({"time": t, "force": force}).to_csv(path, index=False)
    return path


def _summary(log: Path, *extra: object) -> dict:
    proc = _ok("analyze", log, "--summary", *extra)
    return json.loads(proc.stdout)


# --------------------------------------------------------------------------- one time model


def test_a_span_the_summary_prints_is_a_segment_of_analyze_and_tune(table_log, tmp_path):
    (sig,) = _summary(table_log, "--signal", "force")["signals"]
    (span,) = sig["spans"]
    assert T0 < span["start_s"] < span["end_s"] <= T0 + 4.408  # the time column's times
    timeline = pd.read_csv(io.BytesIO(_ok("analyze", table_log, "--signal", "force").stdout))
    assert timeline["time"].iloc[0] == pytest.approx(T0)
    below = timeline["time"][timeline["eta"] < 1]
    assert (below.min(), below.max()) == pytest.approx((span["start_s"], span["end_s"]))
    # the span as the terminal's summary prints it, pasted as it stands
    table = _ok("analyze", table_log, "--signal", "force", "--format", "table").stdout.decode()
    start, end = re.search(r"eta < 1 .*: ([\d.]+)-([\d.]+) s", table).groups()
    assert (float(start), float(end)) == (round(span["start_s"], 3), round(span["end_s"], 3))
    vibrating = f"{start}:{end}"
    calm = f"{T0 + 0.05:g}:{T0 + 1.2:g}"
    judged = _ok("analyze", table_log, "--signal", "force", "--format", "table",
                 "--calm", calm, "--vibrating", vibrating)  # fmt: skip
    assert f"vibrating {vibrating}: eta < 1 for 100.0% of it" in _said(judged)
    tuned = _ok("tune", "--from", table_log, "--signal", "force",
                "--calm", calm, "--vibrating", vibrating)  # fmt: skip
    assert f"vibrating: {vibrating}" in _said(tuned)
    compared = _ok("compare", table_log, "--signal", "force", "--calm", calm,
                   "--vibrating", vibrating, "--format", "json")  # fmt: skip
    (case,) = json.loads(compared.stdout)["cases"]
    assert case["vibrating"] == [[float(start), float(end)]]


def test_segments_and_plot_windows_outside_the_logs_times_say_where_it_runs(table_log, tmp_path):
    # what "from the first sample" would have meant is before this log
    proc = run_process("analyze", table_log, "--signal", "force", "--vibrating", "1:2")
    assert proc.returncode == 2
    assert "--vibrating 1:2 is before the log, which runs from 23.37 s to 27.777 s" in _said(proc)
    proc = run_process("analyze", table_log, "--vibrating", "24:29")
    assert "ends after the log, which runs from 23.37 s to 27.777 s" in _said(proc)
    # the plot window is in the same times: 1-2 s draws nothing, 25-27 s draws
    args = ("analyze", table_log, "--signal", "force", "-o", tmp_path / "t.csv")
    bad = run_process(*args, "--plot", tmp_path / "a.png", "--start", "1", "--end", "2")
    assert bad.returncode == 2 and "runs from 23.37 s to 27.777 s" in _said(bad)
    _ok(*args, "--plot", tmp_path / "b.png", "--start", "25", "--end", "27", "--force")
    assert (tmp_path / "b.png").stat().st_size > 0


def test_the_command_tune_suggests_runs_on_the_log_and_uses_its_times(table_log):
    survey = _ok("tune", "--from", table_log, "--signal", "force").stdout.decode()
    args = _suggested(survey, r"\n  (vibtool tune --from .*?)\s*(?:\(|$)")
    calm = args[args.index("--calm") + 1]
    assert float(calm.split(":")[0]) >= T0  # the log's times, not seconds from its start
    _ok(*args)


def _odd_clock_mcap(tmp_path: Path) -> Path:
    """A ROS 2 bag (MCAP) whose header stamps run on a simulation clock (from 928 s after
    1970) while its messages were logged in 2026, as Nav2's turtlebot log was."""
    store = humble()
    logged = 1_778_234_353_382_747_000  # 2026-05-08T09:59:13.38Z
    messages = [
        ("/wrench", "geometry_msgs/msg/WrenchStamped", logged + k * 2_000_000,
         wrench_message(store, 928_800_000_000 + k * 2_000_000, float(np.sin(0.3 * k))))
        for k in range(600)
    ]  # fmt: skip
    folder = write_ros2_bag(tmp_path / "sim", messages, storage="mcap")
    return next(folder.glob("*.mcap"))


def test_an_absolute_clock_log_starts_at_0_and_says_when_that_was(tmp_path):
    log = _odd_clock_mcap(tmp_path)
    (sig,) = _summary(log, "--signal", "/wrench.wrench.force.x")["signals"]
    assert sig["start_utc"] == "2026-05-08T09:59:13.382747000Z"
    first = _ok("analyze", log, "--signal", "/wrench.wrench.force.x").stdout.splitlines()[1]
    assert first.startswith(b"0.0,")


def _instants(text: str) -> set[str]:
    return set(re.findall(r"\d{4}-\d\d-\d\dT[\d:]+(?:\.\d+)?Z", text))


def _one_zero(said: str, start: str) -> None:
    assert _instants(said) == {start}


def test_the_zero_is_said_once_on_one_clock(tmp_path):
    log = _odd_clock_mcap(tmp_path)
    proc = _ok("analyze", log, "--signal", "/wrench.wrench.force.x", "--format", "table")
    said = proc.stdout.decode() + _said(proc)
    assert "start         2026-05-08T09:59:13.382747000Z (t = 0 is the first sample)" in said
    _one_zero(said, "2026-05-08T09:59:13.382747000Z")


@pytest.mark.parametrize(
    ("log", "signal", "fl_fh_rate"),
    [
        ("evo/nav2_turtlebot.mcap", "/odom.twist.twist.linear.x", ("1.7", "6.9", "27.7778")),
        ("plotjuggler/tilt_laser.bag", "/imu_data.linear_acceleration.z", ("1", "4", "20")),
    ],
)
def test_the_shared_logs_say_one_zero(log, signal, fl_fh_rate, tmp_path):
    path = realdata(log)
    config = tmp_path / "t.toml"
    fl, fh, rate = fl_fh_rate
    _ok("tune", "--fl", fl, "--fh", fh, "--rate", rate, "-o", config)
    proc = _ok("analyze", path, "--signal", signal, "--config", config, "--format", "table")
    said = proc.stdout.decode() + _said(proc)
    start = re.search(r"start +(\S+) \(t = 0 is the first sample\)", said).group(1)
    _one_zero(said, start)


# --------------------------------------------------------------------------- patterns


def test_a_column_pattern_matches_the_name_without_its_unit(tmp_path):
    t = np.arange(2000) / 1000.0
    frame = {"time": t}
    for k, axis in enumerate("xyz"):
        frame[f"objectLeftF{axis} (N)"] = np.sin(2 * np.pi * (k + 1) * t)
    frame["objectRightFx (N)"] = np.cos(t)
    log = tmp_path / "Trial_3.csv"
    pd.DataFrame(frame).to_csv(log, index=False)
    names = [f"objectLeftF{a} (N)" for a in "xyz"]
    for pattern in ("objectLeftF?", "objectLeftF*", "objectLeftF[xyz]", "objectLeftF? (N)"):
        got = [s["signal"] for s in _summary(log, "--signal", pattern)["signals"]]
        assert got == names, pattern
    assert [s["signal"] for s in _summary(log, "--signal", "*Fx")["signals"]] == [
        "objectLeftFx (N)",
        "objectRightFx (N)",
    ]


def test_trial_3_with_a_question_mark():
    log = realdata("tecnalia-force/Trial_3.csv")
    got = [s["signal"] for s in _summary(log, "--signal", "objectLeftF?")["signals"]]
    assert got == [f"objectLeftF{a} (N)" for a in "xyz"]


def test_message_brackets_still_name_elements(tmp_path):
    store = humble()
    names = ["shoulder", "elbow", "wrist"]
    messages = [
        ("/joint_states", "sensor_msgs/msg/JointState", EPOCH_NS + k * 2_000_000,
         joint_state_message(store, EPOCH_NS + k * 2_000_000, names,
                             [np.sin(0.1 * k * (j + 1)) for j in range(3)]))
        for k in range(400)
    ]  # fmt: skip
    bag = write_ros2_bag(tmp_path / "joints", messages)
    every = _summary(bag, "--signal", "/joint_states.velocity[*]")["signals"]
    assert [s["signal"] for s in every] == [f"/joint_states.velocity[{n}]" for n in names]
    one = _summary(bag, "--signal", "/*.velocity[elbow]")["signals"]
    assert [s["signal"] for s in one] == ["/joint_states.velocity[elbow]"]


# --------------------------------------------------------------------------- one vocabulary


def test_a_repeated_sample_names_the_flag_whose_run_then_works(tmp_path):
    t = np.arange(600) / 500.0
    frame = pd.DataFrame({"time": t, "force": np.sin(2 * np.pi * 3 * t)})
    frame = pd.concat([frame.iloc[:10], frame.iloc[9:]])  # row 10 logged twice
    log = tmp_path / "twice.csv"
    frame.to_csv(log, index=False)
    proc = run_process("analyze", log, "--signal", "force")
    assert proc.returncode == 2
    assert "pass --dedupe to drop" in _said(proc) and "dedupe=True" not in _said(proc)
    _ok("analyze", log, "--signal", "force", "--dedupe")


def test_a_message_logged_twice_names_the_flag(tmp_path):
    store = humble()
    stamps = [EPOCH_NS + k * 2_000_000 for k in range(300)]
    messages = [
        ("/wrench", "geometry_msgs/msg/WrenchStamped", ns + 1000 * j,
         wrench_message(store, ns, float(np.sin(ns / 1e8))))
        for ns in stamps for j in range(2)
    ]  # fmt: skip
    bag = write_ros2_bag(tmp_path / "twice", messages)
    proc = run_process("analyze", bag, "--signal", "/wrench.wrench.force.x")
    assert proc.returncode == 2 and "logged twice" in _said(proc), _said(proc)
    assert "--dedupe" in _said(proc)
    _ok("analyze", bag, "--signal", "/wrench.wrench.force.x", "--dedupe", "--summary")


def test_tilt_laser_names_the_flag(tmp_path):
    bag = realdata("plotjuggler/tilt_laser.bag")
    proc = run_process("analyze", bag, "--signal", "/velocity.twist.linear.x")
    assert proc.returncode == 2 and "logged twice" in _said(proc), _said(proc)
    assert "--dedupe" in _said(proc)
    config = tmp_path / "slow.toml"  # the preset watches bands above this 20 Hz log's Nyquist
    _ok("tune", "--fl", "1.2", "--fh", "5", "--rate", "20", "-o", config)
    _ok("analyze", bag, "--signal", "/velocity.twist.linear.x", "--dedupe", "--config", config,
        "--summary")  # fmt: skip


def _ros2_csv(path: Path) -> Path:
    """``ros2 topic echo --csv /wrench`` of a force in other units than the preset's."""
    rng = np.random.default_rng(1)
    lines = []
    for k in range(2000):
        ns = 1_700_000_000 * 10**9 + k * 2_000_000
        fx = 200 * rng.standard_normal()
        lines.append(f"{ns // 10**9},{ns % 10**9},base,{fx},0.0,0.0,0.1,0.2,0.3\n")
    path.write_text("".join(lines))
    return path


def test_the_tune_analyze_advises_for_ros2_topic_echo_input_runs(tmp_path):
    log = _ros2_csv(tmp_path / "ros2.csv")
    proc = _ok("analyze", log, "--ros2-csv", "geometry_msgs/msg/WrenchStamped",
               "--signal", "wrench.force.x", "--summary")  # fmt: skip
    args = _suggested(_said(proc), r"Tune on it: (vibtool tune --from .*?) \(or set")
    assert "--ros2-csv" in args
    tuned = _ok(*args, cwd=tmp_path)
    assert b"suggested band" in tuned.stdout


def test_the_tuning_a_slow_log_is_told_to_make_is_made_and_fits(tmp_path):
    t = np.arange(1500) / 25.0
    log = tmp_path / "slow.csv"
    pd.DataFrame({"time": t, "v": np.sin(2 * np.pi * 0.3 * t)}).to_csv(log, index=False)
    proc = run_process("analyze", log, "--signal", "v")
    assert proc.returncode == 2
    args = _suggested(_said(proc), r"Make a tuning that fits the log: (vibtool tune .*?), then")
    _ok(*args, cwd=tmp_path)
    config = re.search(r"then pass --config (\S+)", _said(proc)).group(1)
    _ok("analyze", log, "--signal", "v", "--config", config, "--summary", cwd=tmp_path)


def test_topics_that_an_unknown_signal_points_to_runs(table_log):
    proc = run_process("analyze", table_log, "--signal", "nope*")
    assert proc.returncode == 2
    args = _suggested(_said(proc), r"\(see '(vibtool topics [^']+)'\)")
    assert b"force" in _ok(*args).stdout


def test_topics_that_a_bag_without_signal_points_to_runs(tmp_path):
    bag = stiff_ros2_bag(tmp_path / "bag")
    proc = run_process("analyze", bag)
    assert proc.returncode == 2
    args = _suggested(_said(proc), r"`(vibtool topics [^`]+)` lists")
    assert b"/wrench" in _ok(*args).stdout


def test_survey_says_warnings_alike_from_workers_and_in_process(tmp_path):
    # the storage file: rosbags reads none of the folder's messages (its QoS disagrees)
    (tmp_path / "logs").mkdir()
    shutil.copy(realdata("rosbag2/sqlite3/talker/talker.db3"), tmp_path / "logs")
    said = []
    for jobs in ("1", "2"):
        proc = run_process("survey", tmp_path / "logs", "--signal", "/rosout.li*",
                           "--jobs", jobs, "--format", "json")  # fmt: skip
        said.append([line for line in _said(proc).splitlines() if "truncated" in line])
    assert said[0] == said[1] and len(said[0]) == 1
    assert said[0][0].startswith("Warning: ") and said[0][0].endswith("(--ros-distro)")


def test_tables_say_warning_note_and_error_as_the_command_line_does(tmp_path, table_log):
    other = tmp_path / "other.csv"
    pd.DataFrame({"time": np.arange(400) / 25.0, "force": np.zeros(400)}).to_csv(other)
    proc = run_process("survey", tmp_path, "--signal", "forc?", "--signal", "x*",
                       "--format", "table", "--jobs", "1")  # fmt: skip
    table = proc.stdout.decode()
    assert "Error: " in table and "Note: " in table
    assert not re.search(r"\b(warning|error|note)(\(s\))?:", table), table
    rng = np.random.default_rng(2)
    loud = tmp_path / "loud" / "ft.csv"  # newtons where the preset expects m/s: a caveat each
    loud.parent.mkdir()
    pd.DataFrame({"time": np.arange(2000) / 1000.0, "Fx": 200 * rng.standard_normal(2000),
                  "Fy": 200 * rng.standard_normal(2000)}).to_csv(loud, index=False)  # fmt: skip
    several = _ok("analyze", loud, "--signal", "F?", "--summary", "--format", "table")
    shown = several.stdout.decode()
    assert "Warning: Fx: raw index over V_max" in shown and "Warning: Fy: " in shown
    assert "warning:" not in shown


# --------------------------------------------------------------------------- mixed fleets


def _fleet(tmp_path: Path) -> Path:
    fleet = tmp_path / "fleet"
    fleet.mkdir()
    shutil.copy(Path(__file__).parents[1] / "sample_data" / "stiff_interaction.csv",
                fleet / "arm.csv")  # fmt: skip
    stiff_ros2_bag(fleet / "bag")
    return fleet


def test_a_pattern_that_names_nothing_in_some_logs_is_no_error(tmp_path):
    fleet = _fleet(tmp_path)
    args = ("survey", fleet, "--signal", "forc?", "--signal", "/wrench.wrench.force.x*",
            "--format", "json", "--jobs", "1")  # fmt: skip
    proc = run_process(*args)
    assert proc.returncode == 0, _said(proc)
    rows = json.loads(proc.stdout)
    assert len(rows) == 4 and not [r for r in rows if r["error"]]
    unmatched = [(Path(r["log"]).name, r["signal"]) for r in rows if r["unmatched"]]
    assert sorted(unmatched) == [("arm.csv", "/wrench.wrench.force.x*"), ("bag", "forc?")]
    assert "Note: 2 of 4 rows are patterns that name no signal" in _said(proc)
    (why,) = [r["unmatched"] for r in rows if Path(r["log"]).name == "bag" and r["unmatched"]]
    assert b"/wrench" in _ok(*_suggested(why, r"\(see '(vibtool topics [^']+)'\)")).stdout
    strict = run_process(*args, "--strict")
    assert strict.returncode == 2
    assert len([r for r in json.loads(strict.stdout) if r["error"]]) == 2


def test_a_log_no_pattern_names_is_an_error(tmp_path):
    fleet = _fleet(tmp_path)
    pd.DataFrame({"time": np.arange(10) / 10.0, "temp": np.ones(10)}).to_csv(fleet / "x.csv")
    proc = run_process("survey", fleet, "--signal", "forc?", "--signal", "/wrench.*.force.x",
                       "--format", "json", "--jobs", "1")  # fmt: skip
    assert proc.returncode == 2
    errors = {Path(r["log"]).name for r in json.loads(proc.stdout) if r["error"]}
    assert errors == {"x.csv"}


# --------------------------------------------------------------------------- outputs


def test_merge_into_without_output_writes_the_copy_alone(tmp_path):
    folder = stiff_ros2_bag(tmp_path / "bag", storage="mcap")
    log = next(folder.glob("*.mcap"))
    args = ("analyze", log, "--signal", "/wrench.wrench.force.x")
    piped = _ok(*args, "--merge-into", tmp_path / "copy.mcap")
    assert piped.stdout == b""
    listed = json.loads(_ok("topics", tmp_path / "copy.mcap", "--format", "json").stdout)
    names = {t["name"] for t in listed["topics"]}
    assert "/wrench" in names and any(n.startswith("/vibtool/") for n in names), names
    asked = _ok(*args, "--merge-into", tmp_path / "again.mcap", "-o", "-")
    assert asked.stdout.startswith(b"time,value,index_raw,index,eta\n")
    summary = _ok(*args, "--merge-into", tmp_path / "third.mcap", "--summary")
    assert json.loads(summary.stdout)["signals"][0]["signal"] == "/wrench.wrench.force.x"


@given(
    st.floats(-1e4, 1e4),
    st.floats(0.0, 9.0),
    st.floats(0.01, 1.0),
)
def test_a_segment_in_log_times_is_the_same_stretch_from_the_first_sample(t0, a, length):
    time = t0 + np.arange(1001) / 100.0
    (placed,) = on_log([parse_segment(f"{t0 + a!r}:{t0 + a + length!r}", "calm")], time)
    assert placed.start == pytest.approx(a, abs=1e-9) and placed.label.startswith(repr(t0 + a))
    assert placed.duration == pytest.approx(length, abs=1e-9)
    (early,) = on_log([parse_segment(f"{t0 - 5!r}:{t0 + a + length!r}", "calm")], time)
    assert early.start == 0.0  # a segment that starts before the log starts with it


def _warn_of(path: str) -> None:
    """``before_read``: a warning of the log that is no one row's, raised in the worker."""
    text = f"{Path(path).name}: said by its worker ({arg('ros_distro')})"
    warnings.warn(text, VibtoolWarning, stacklevel=2)


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_workers_warnings_come_back_as_data_and_are_said_here(tmp_path, jobs):
    for name in ("a.csv", "b.csv"):
        shutil.copy(Path(__file__).parents[1] / "sample_data" / "stiff_interaction.csv",
                    tmp_path / name)  # fmt: skip
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        survey(tmp_path, ["velocity"], jobs=jobs, before_read=_warn_of)
    said = sorted(str(w.message) for w in seen if issubclass(w.category, VibtoolWarning))
    assert said == [f"{n}: said by its worker (ros_distro)" for n in ("a.csv", "b.csv")]
