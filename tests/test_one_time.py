"""One source of truth for rate, span and time (issue 9).

``topics`` and ``analyze`` read a log's times with the same code
(:class:`vibtool.series.clock.TableClock` for tables, the log times for
message logs) and must agree on samples, span, rate and start for every real
log; stamps since 1970 are reported as seconds from the first sample, with
the absolute start in the summary, alike offline and with ``--stream``.
"""

from __future__ import annotations

import json
import re
import warnings
from datetime import UTC, datetime
from decimal import Decimal
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from bag_helpers import REALDATA, realdata
from cli_helpers import run_process
from hypothesis import given, settings
from hypothesis import strategies as st

from vibtool.errors import VibtoolError
from vibtool.readers import inventory, read_signal
from vibtool.series.clock import EPOCH_FROM_S, EPOCH_UNTIL_S, TableClock, is_epoch, iso_utc
from vibtool.series.request import SignalRequest
from vibtool.series.sampling import sample_rate

LOGS = sorted(
    p for p in REALDATA.rglob("*") if p.suffix in (".csv", ".parquet", ".bag", ".mcap", ".db3")
)
_SUMMARY = re.compile(r"samples +(\d+) over ([\d.]+) s at ([\d.e+]+) Hz")


def _quiet_read(path: Path, request: SignalRequest):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_signal(path, request)


def _signals(path: Path):
    """``(signal, request, timing)`` for the first numeric columns or topics of a log."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        inv = inventory(path)
    if inv.is_table:
        for column in [c for c in inv.columns if c.numeric and not c.is_time][:4]:
            yield column.name, SignalRequest(signal=column.name), column.timing or inv.timing
    else:
        for topic in inv.topics[:6]:
            for f in [f for f in topic.fields if f.length is None][:1]:
                name = f"{topic.name}.{f.path}"
                yield name, SignalRequest(signal=name, time_source="log"), topic.timing


# --------------------------------------------------------------------------- every real log


@pytest.mark.parametrize("path", LOGS, ids=lambda p: str(p.relative_to(REALDATA)))
def test_topics_and_analyze_agree_on_every_real_log(path):
    compared = candidates = 0
    for name, request, timing in _signals(path):
        candidates += bool(timing.samples and timing.samples > 1)
        try:
            signal = _quiet_read(path, request)
        except VibtoolError:
            continue  # a topic without messages, a text column, one message: nothing to agree on
        compared += 1
        got = (
            signal.time.size,
            float(signal.time[-1] - signal.time[0]),
            sample_rate(signal.time),
            signal.start_utc_ns,
        )
        assert got == (timing.samples, timing.span_s, timing.rate_hz, timing.start_ns), name
    # (the two tiny PlotJuggler tables have blank cells in most columns)
    assert compared or not candidates or path.name.startswith("simple"), "nothing compared"


def _summary(stdout: bytes) -> tuple[int, float, float, str | None]:
    text = stdout.decode()
    found = _SUMMARY.search(text)
    assert found, text
    start = re.search(r"^start +(\S+)", text, re.M)
    return int(found[1]), float(found[2]), float(found[3]), start[1] if start else None


@pytest.mark.parametrize(
    ("name", "signal"),
    [
        ("tecnalia-force/Trial_3.csv", "objectRightFx"),  # the preamble's 1 kHz
        ("panda-comanip/symbol17_rec5.parquet", "Fz"),
        ("plotjuggler/turtle.csv", "/turtle1/cmd_vel/linear/x"),  # epoch, sparse rows
        ("plotjuggler/fake_joints.csv", "field.position0"),  # epoch integer ns
        ("rosbagjs/example-lz4.bag", "/turtle1/pose.x"),
        ("evo/nav2_turtlebot.mcap", "/odom.twist.twist.linear.x"),
        ("plotjuggler/rosbag2_test", "/imu.linear_acceleration.x"),
    ],
)
def test_cli_topics_and_analyze_summary_agree(name, signal):
    path = realdata(name)
    listed = run_process("topics", path, "--format", "json")
    assert listed.returncode == 0, listed.stderr.decode()
    inv = json.loads(listed.stdout)
    if "topics" in inv:
        topic = signal.split(".", 1)[0]
        want = next(t for t in inv["topics"] if t["name"] == topic)
    else:
        columns = {c["name"]: c for c in inv["columns"]}
        key = next(k for k in columns if k.split(" (")[0] == signal)
        want = columns[key] if "samples" in columns[key] else inv
    # a tuning that fits any of these rates: the summary is what is compared
    proc = run_process(
        "analyze",
        path,
        "--signal",
        signal,
        "--time-source",
        "log",
        "--format",
        "table",
        "--narrow-window",
        "0.5",
        "--wide-window",
        "2",
    )
    assert proc.returncode in (0, 1), proc.stderr.decode()
    samples, span, rate, start = _summary(proc.stdout)
    assert samples == want["samples"]
    assert span == round(want["span_s"], 3)
    assert rate == float(f"{want['rate_hz']:.6g}")
    assert start == want["start_utc"]


# --------------------------------------------------------------------------- logs of our own


_START = datetime(2024, 3, 1, 12, 0, 0, 123000, tzinfo=UTC)
_START_NS = int(_START.timestamp()) * 10**9 + 123_000_000


def _epoch_csv(path: Path, unit: str, rate: float, n: int = 600) -> np.ndarray:
    """A log of ``n`` samples at ``rate`` Hz, time stamps since 1970 in ``unit``; its offsets (s)."""
    per = {"s": 10**9, "ms": 10**6, "us": 10**3, "ns": 1}[unit]
    step_ns = round(1e9 / rate)
    stamps = _START_NS + step_ns * np.arange(n, dtype=np.int64)
    y = np.sin(2 * np.pi * 3.0 * np.arange(n) / rate)
    if unit == "s":  # decimals, as a logger prints float seconds
        cells = [str(Decimal(int(s)) / Decimal(10**9)) for s in stamps]
        name = "time"
    else:
        cells = [str(int(s) // per) for s in stamps]
        name = f"time_{unit}"
    lines = [f"{name},force"] + [f"{c},{float(v)!r}" for c, v in zip(cells, y)]
    path.write_text("\n".join(lines) + "\n")
    return (stamps - stamps[0]) / 1e9


@pytest.mark.parametrize(
    ("unit", "rate"), [("s", 1000.0), ("s", 250.0), ("ms", 500.0), ("us", 2000.0), ("ns", 800.0)]
)
def test_epoch_csv_times_are_seconds_from_the_first_sample(tmp_path, unit, rate):
    path = tmp_path / f"epoch_{unit}.csv"
    offsets = _epoch_csv(path, unit, rate)
    args = ("analyze", path, "--signal", "force", "--format", "csv")
    offline = run_process(*args)
    assert offline.returncode == 0, offline.stderr.decode()
    stream = run_process(
        "analyze", "-", "--signal", "force", "--format", "csv", "--stream", input=path.read_bytes()
    )
    assert stream.returncode == 0, stream.stderr.decode()
    assert stream.stdout == offline.stdout  # identical t values both ways
    times = [line.split(",")[0] for line in offline.stdout.decode().splitlines()[1:]]
    np.testing.assert_array_equal(np.array(times, dtype=np.float64), offsets)
    assert times[0] == "0.0"
    table = run_process(*args[:-2], "--format", "table")
    samples, span, got_rate, start = _summary(table.stdout)
    assert start == iso_utc(_START_NS) == "2024-03-01T12:00:00.123000000Z"
    assert samples == offsets.size and got_rate == pytest.approx(rate, rel=1e-6)
    listed = json.loads(run_process("topics", path, "--format", "json").stdout)
    assert listed["start_utc"] == start and listed["samples"] == samples
    assert listed["span_s"] == offsets[-1] and listed["rate_hz"] == pytest.approx(got_rate)


def test_epoch_parquet_ns_and_dates_keep_their_start(tmp_path):
    stamps = _START_NS + 1_000_000 * np.arange(500, dtype=np.int64) + 7  # 1 kHz, odd ns
    y = np.cos(np.arange(500) / 10.0)
    for kind, column in [
        ("ns", pd.Series(stamps, name="stamp_ns")),
        ("dates", pd.Series(pd.to_datetime(stamps, unit="ns", utc=True), name="time")),
    ]:
        path = tmp_path / f"{kind}.parquet"
        pd.DataFrame({column.name: column, "v": y}).to_parquet(path)
        signal = _quiet_read(path, SignalRequest(signal="v"))
        np.testing.assert_array_equal(signal.time, (stamps - stamps[0]) / 1e9)
        assert signal.start_utc_ns == stamps[0], kind
        listed = inventory(path)
        assert listed.timing is not None and listed.timing.start_ns == stamps[0]


def test_relative_times_are_reported_as_they_stand(tmp_path):
    path = tmp_path / "rel.csv"
    t = 5.0 + np.arange(400) / 200.0
    path.write_text("t,y\n" + "".join(f"{float(a)!r},{float(np.sin(a))!r}\n" for a in t))
    proc = run_process("analyze", path, "--format", "csv")
    assert proc.returncode == 0, proc.stderr.decode()
    assert proc.stdout.decode().splitlines()[1].startswith("5.0,")
    table = run_process("analyze", path, "--format", "table")
    assert _summary(table.stdout)[3] is None  # no absolute start to show
    listed = json.loads(run_process("topics", path, "--format", "json").stdout)
    assert listed["start_utc"] is None and listed["rate_hz"] == 200.0


def test_epoch_csv_to_mcap_uses_the_absolute_start(tmp_path):
    from mcap.reader import make_reader

    path = tmp_path / "epoch.csv"
    _epoch_csv(path, "ms", 1000.0, n=400)
    out = tmp_path / "out.mcap"
    proc = run_process("analyze", path, "--signal", "force", "-o", out)
    assert proc.returncode == 0, proc.stderr.decode()
    with open(out, "rb") as handle:
        first = next(iter(make_reader(handle).iter_messages()))[2]
    assert first.log_time == _START_NS


# --------------------------------------------------------------------------- the rule


def test_epoch_rule_bounds():
    assert not is_epoch(EPOCH_FROM_S - 1, "s") and is_epoch(EPOCH_FROM_S, "s")
    assert is_epoch(EPOCH_UNTIL_S - 1, "s") and not is_epoch(EPOCH_UNTIL_S, "s")
    assert not is_epoch(5.0, "s") and is_epoch(0.0, "datetime")


@settings(max_examples=60, deadline=None)
@given(
    first=st.integers(int(EPOCH_FROM_S * 1000), int(EPOCH_UNTIL_S * 1000) - 10**7),
    step=st.integers(1, 1000),
    cut=st.integers(1, 99),
)
def test_chunks_and_whole_column_give_the_same_exact_offsets(first, step, cut):
    ms = first + step * np.arange(100, dtype=np.int64)
    whole = TableClock("t", "ms").whole(pd.Series(ms))
    np.testing.assert_array_equal(whole, (ms - ms[0]) / 1000)  # one rounding: exact decimals
    clock = TableClock("t", "ms")
    parts = [clock.whole(pd.Series(ms[:cut])), clock.whole(pd.Series(ms[cut:]))]
    np.testing.assert_array_equal(np.concatenate(parts), whole)
    assert clock.start_ns == int(ms[0]) * 10**6


@pytest.mark.parametrize("rate", [1000.0, 250.0, 50.0])
def test_integer_ms_since_1970_in_a_plain_time_column_are_found(tmp_path, rate):
    # a logger's epoch milliseconds under a bare name: no unit in the name to go by
    first_ms = 1_709_294_400_123
    cells = [first_ms + round(k * 1000 / rate) for k in range(1500)]
    path = tmp_path / "ms.csv"
    y = np.sin(np.arange(1500) * 0.3)
    path.write_text("time,force\n" + "".join(f"{c},{v!r}\n" for c, v in zip(cells, y.tolist())))
    offline = run_process("analyze", path, "--signal", "force", "--format", "csv")
    assert offline.returncode == 0, offline.stderr.decode()
    assert "milliseconds since 1970" in offline.stderr.decode()
    stream = run_process("analyze", path, "--signal", "force", "--format", "csv", "--stream")
    assert stream.stdout == offline.stdout
    times = [float(line.split(",")[0]) for line in offline.stdout.decode().splitlines()[1:]]
    np.testing.assert_array_equal(times, [(c - first_ms) / 1e3 for c in cells])
    listed = json.loads(run_process("topics", path, "--format", "json").stdout)
    assert listed["start_utc"] == iso_utc(first_ms * 1_000_000)
    assert listed["rate_hz"] == pytest.approx(rate, rel=1e-9)


@pytest.mark.parametrize("first", [0, 1_396_293_906, 10**11])
def test_other_whole_number_times_are_not_taken_for_epoch_ms(tmp_path, first):
    # counters from 0, epoch seconds and large counters below the ms window stay seconds
    path = tmp_path / "s.csv"
    path.write_text("time,force\n" + "".join(f"{first + k},{k % 7}.5\n" for k in range(400)))
    listed = json.loads(run_process("topics", path, "--format", "json").stdout)
    assert listed["rate_hz"] == 1.0  # as seconds (as ms it would be 1000 Hz)
    epoch_s = EPOCH_FROM_S <= first < EPOCH_UNTIL_S
    assert listed["start_utc"] == (iso_utc(first * 1_000_000_000) if epoch_s else None)
