"""Results where robotics engineers look: MCAP, a ROS 2 bag, a merged copy of an MCAP log.

Each file is read back with the real readers (``mcap`` with ``mcap-ros2-support``,
rosbags) and its numbers compared, as text, with the CSV output of the same run:
a float's ``repr`` is the CSV cell, so "repr-exact" is string equality. The
spans are checked against a brute-force reference and the summary's spans.
"""

from __future__ import annotations

import functools
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from bag_helpers import EPOCH_NS, realdata, stiff_ros2_bag
from cli_helpers import STIFF_CSV, assert_clean_error, run
from hypothesis import given
from hypothesis import strategies as st

from vibtool.errors import DataError, InputError
from vibtool.outputs.timelines import (
    FIELDS,
    SAMPLE_DEFINITION,
    SAMPLE_TYPE,
    SPAN_DEFINITION,
    SPAN_FIELDS,
    SPAN_TYPE,
    SignalTimeline,
    SpanTracker,
    eta_spans,
)

STIFF = (STIFF_CSV, "--signal", "velocity")
TOPIC = "/vibtool/velocity"
EVO = "evo/nav2_turtlebot.mcap"  # GPL: only in ../shared (realdata skips without it)
# the simulated TurtleBot's odometry at 28 Hz: windows for it, and one message logged twice
ODOM = ("--signal", "/odom.twist.twist.linear.x", "--dedupe", "--narrow-window", "0.1")
ODOM += ("--wide-window", "1")


def stiff_result():
    """The library's run on the stiff log, as analyze runs it by default."""
    import vibtool

    frame = np.loadtxt(STIFF_CSV, delimiter=",", skiprows=1)
    names = STIFF_CSV.read_text().splitlines()[0].split(",")
    time, velocity = frame[:, names.index("time")], frame[:, names.index("velocity")]
    return vibtool.observe(time, velocity, vibtool.preset("slider"))


@functools.cache
def csv_rows(*args: object) -> list[list[str]]:
    """The CSV timeline of ``analyze *args`` as text cells, header first."""
    proc = run("analyze", *args, "--format", "csv")
    assert proc.returncode == 0, proc.stderr.decode()
    return [line.split(",") for line in proc.stdout.decode().splitlines()]


def short_log(tmp_path: Path) -> Path:
    """The first second of the stiff log (500 rows), for tests about files, not numbers."""
    path = tmp_path / "short.csv"
    path.write_text("\n".join(STIFF_CSV.read_text().splitlines()[:501]) + "\n")
    return path


def mcap_messages(path: Path, topics: list[str] | None = None) -> dict[str, list]:
    """The messages of an MCAP file (of ``topics``, default all), decoded by
    mcap-ros2-support: topic -> [(message, decoded)]."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out: dict[str, list] = {}
    with path.open("rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        for _schema, channel, message, decoded in reader.iter_decoded_messages(
            topics=topics, log_time_order=False
        ):
            out.setdefault(channel.topic, []).append((message, decoded))
    return out


def assert_samples_are_the_csv(rows: list[list[str]], samples: list) -> None:
    """Each decoded sample's fields print as the CSV's cells, row by row."""
    header, body = rows[0], rows[1:]
    assert header == ["time", *FIELDS]
    assert len(samples) == len(body)
    for cells, sample in zip(body, samples, strict=True):
        assert [repr(float(getattr(sample, f))) for f in FIELDS] == cells[1:]


def reference_spans(t, raw, eta, v_min, ts):
    """Runs of eta < 1 by a plain loop: start, end, least eta, recovery (NaN if open)."""
    spans, i, n = [], 0, len(t)
    while i < n:
        if eta[i] >= 1.0:
            i += 1
            continue
        j = i
        while j < n and eta[j] < 1.0:
            j += 1
        hot = [k for k in range(i, j) if raw[k] > v_min]
        after = (j - 1 - hot[-1]) if hot else (j - i)
        recovery = math.nan if j == n else after * ts
        spans.append((t[i], t[j - 1], min(eta[i:j]), recovery))
        i = j
    return spans


def span_tuples(columns) -> list[tuple]:
    return list(zip(*(columns[f].tolist() for f in SPAN_FIELDS), strict=True))


def same_spans(a: list[tuple], b: list[tuple]) -> bool:
    # recoveries are time differences: equal to a count of T_s up to rounding
    return len(a) == len(b) and all(
        math.isclose(x, y, rel_tol=1e-9, abs_tol=1e-12)
        or (isinstance(x, float) and math.isnan(x) and math.isnan(y))
        for ra, rb in zip(a, b, strict=True)
        for x, y in zip(ra, rb, strict=True)
    )


# --- spans ------------------------------------------------------------------------------


@given(
    st.lists(st.tuples(st.booleans(), st.floats(0, 20)), min_size=1, max_size=60),
    st.lists(st.integers(1, 59), max_size=5),
)
def test_spans_chunked_equal_whole_and_a_plain_loop(samples, cuts):
    eta = np.array([0.5 if below else 1.0 for below, _ in samples])
    raw = np.array([r for _, r in samples])
    t = np.arange(len(samples)) * 0.01
    whole = eta_spans(t, raw, eta, v_min=10.0, sample_period=0.01)
    expected = reference_spans(t.tolist(), raw.tolist(), eta.tolist(), 10.0, 0.01)
    assert same_spans(span_tuples(whole), expected)
    tracker, got = SpanTracker(10.0, 0.01), []
    bounds = [0, *sorted(c for c in cuts if c < len(t)), len(t)]
    for a, b in zip(bounds, bounds[1:], strict=False):
        got += span_tuples(tracker.add(t[a:b], raw[a:b], eta[a:b]))
    got += span_tuples(tracker.close())
    assert same_spans(got, expected)


def test_spans_are_the_summarys_on_a_real_run():
    result = stiff_result()
    spans = eta_spans(
        result.time,
        result.index_raw,
        result.eta,
        v_min=result.config.v_min,
        sample_period=result.sample_period,
    )
    summary = result.summary().eta_spans
    assert summary, "the stiff log has spans of eta < 1"
    assert list(zip(spans["start"], spans["end"], strict=True)) == list(summary)
    assert (spans["recovery"][:-1] >= 0).all() and (spans["eta_min"] < 1).all()
    # one definition of a span: the files publish the summary's recoveries and least eta
    np.testing.assert_array_equal(spans["recovery"], result.summary().eta_recovery_s)
    np.testing.assert_array_equal(spans["eta_min"], result.summary().eta_span_min)


# --- log times --------------------------------------------------------------------------


@given(st.lists(st.integers(0, 10**13), min_size=1, max_size=50, unique=True))
def test_absolute_log_times_come_back_to_the_ns(offsets):
    """Times made as a reader makes them (integer ns minus the first, then / 1e9) are
    stamped back to the very ns they came from."""
    stamps = EPOCH_NS + np.sort(np.array(offsets, dtype=np.int64))
    time = (stamps - stamps[0]) / 1e9
    cols = {"time": time, **{f: np.zeros(len(time)) for f in FIELDS}}
    timeline = SignalTimeline("x", cols, start_utc_ns=int(stamps[0]))
    assert timeline.log_times().tolist() == stamps.tolist()


@given(
    st.lists(st.integers(1, 10**10), min_size=2, max_size=40),
    # a lag for each header time: up to 41 (the first, then one after each step)
    st.lists(st.integers(-(10**8), 10**8), min_size=41, max_size=41),
)
def test_header_timed_samples_are_stamped_when_their_message_was_logged(steps, lags):
    """With the messages' log times (stamps that drift from the logging clock), a sample at
    a message's time gets that message's very log time; between two, a time in between;
    before the first or after the last, its offset from that one."""
    header = np.cumsum([0, *steps]).astype(np.int64)
    log_ns = EPOCH_NS + header + np.array(lags[: len(header)], dtype=np.int64)
    time = header / 1e9
    cols = {"time": time, **{f: np.zeros(len(time)) for f in FIELDS}}
    timeline = SignalTimeline("x", cols, start_utc_ns=int(log_ns[0]), log_clock=(time, log_ns))
    assert timeline.log_times().tolist() == log_ns.tolist()
    mid = (time[:-1] + time[1:]) / 2
    got = SignalTimeline("x", {**cols, "time": mid}, start_utc_ns=1, log_clock=(time, log_ns))
    stamps = got.log_times()
    lo, hi = np.minimum(log_ns[:-1], log_ns[1:]), np.maximum(log_ns[:-1], log_ns[1:])
    assert ((stamps >= lo) & (stamps <= hi)).all()
    outside = np.array([time[0] - 0.5, time[-1] + 2.0])
    edge = SignalTimeline("x", {**cols, "time": outside}, start_utc_ns=1, log_clock=(time, log_ns))
    assert edge.log_times().tolist() == [log_ns[0] - 500_000_000, log_ns[-1] + 2_000_000_000]


def test_relative_and_impossible_log_times():
    cols = {"time": np.array([2.5, 3.0]), **{f: np.zeros(2) for f in FIELDS}}
    assert SignalTimeline("x", cols).log_times().tolist() == [2_500_000_000, 3_000_000_000]
    cols["time"] = np.array([-1.0, 0.5])  # before 0: moved to start at 0
    assert SignalTimeline("x", cols).log_times().tolist() == [0, 1_500_000_000]
    cols["time"] = np.array([0.0, 1e12])  # after 2262
    with pytest.raises(DataError, match="do not fit"):
        SignalTimeline("x", cols).log_times()


# --- MCAP ---------------------------------------------------------------------------------


def test_mcap_holds_the_csv_values_and_times(tmp_path):
    from mcap.reader import make_reader

    out = tmp_path / "result.mcap"
    proc = run("analyze", *STIFF, "-o", out)
    assert proc.returncode == 0, proc.stderr.decode()
    assert "no absolute time" in proc.stderr.decode()  # a CSV of seconds: said so
    rows = csv_rows(*STIFF)
    got = mcap_messages(out)
    assert set(got) == {TOPIC, f"{TOPIC}/spans"}
    assert_samples_are_the_csv(rows, [d for _, d in got[TOPIC]])
    assert [m.log_time for m, _ in got[TOPIC]] == [round(float(r[0]) * 1e9) for r in rows[1:]]
    with out.open("rb") as handle:
        reader = make_reader(handle)
        header, summary = reader.get_header(), reader.get_summary()
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert header.profile == "ros2"
    assert {(s.name, s.encoding) for s in summary.schemas.values()} == {
        (SAMPLE_TYPE, "ros2msg"),
        (SPAN_TYPE, "ros2msg"),
    }
    channel = next(c for c in summary.channels.values() if c.topic == TOPIC)
    assert channel.message_encoding == "cdr"
    assert channel.metadata["signal"] == "velocity" and channel.metadata["time"] == "timeline"
    assert json.loads(metadata["vibtool"]["observer"])["v_min"] == stiff_result().config.v_min


def test_mcap_spans_are_the_summarys(tmp_path):
    out = tmp_path / "result.mcap"
    assert run("analyze", *STIFF, "-o", out).returncode == 0
    spans = mcap_messages(out)[f"{TOPIC}/spans"]
    expected = stiff_result().summary().eta_spans
    assert [(d.start, d.end) for _, d in spans] == list(expected)
    assert [m.log_time for m, _ in spans] == [round(d.start * 1e9) for _, d in spans]


def test_rosbags_decodes_the_mcap_as_mcap_ros2_does(tmp_path):
    from rosbags.highlevel import AnyReader

    out = tmp_path / "result.mcap"
    assert run("analyze", *STIFF, "-o", out).returncode == 0
    by_mcap = mcap_messages(out)
    with AnyReader([out]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        decoded = [
            (c.topic, t, reader.deserialize(raw, c.msgtype)) for c, t, raw in reader.messages()
        ]
    assert types == {TOPIC: SAMPLE_TYPE, f"{TOPIC}/spans": SPAN_TYPE}
    samples = [(t, m) for topic, t, m in decoded if topic == TOPIC]
    assert [t for t, _ in samples] == [m.log_time for m, _ in by_mcap[TOPIC]]
    for (_, ours), (_, theirs) in zip(samples, by_mcap[TOPIC], strict=True):
        assert [getattr(ours, f) for f in FIELDS] == [getattr(theirs, f) for f in FIELDS]


def test_mcap_of_a_bag_is_stamped_with_the_bags_times(tmp_path):
    """A log with absolute times (a ROS 2 bag) gives messages at those very times."""
    bag = stiff_ros2_bag(tmp_path / "bag", storage="mcap")
    out = tmp_path / "result.mcap"
    args = (bag, "--signal", "/twist.twist.linear.x", "--time-source", "log")
    proc = run("analyze", *args, "-o", out)
    assert proc.returncode == 0, proc.stderr.decode()
    rows = csv_rows(*args)
    got = mcap_messages(out)[TOPIC.replace("velocity", "twist/twist/linear/x")]
    assert_samples_are_the_csv(rows, [d for _, d in got])
    stamps = [m.log_time for m, _ in got]
    from bag_helpers import stiff_frame

    expected = [EPOCH_NS + 150_000 + round(t * 1e9) for t in stiff_frame()["time"]]
    assert "no absolute time" not in proc.stderr.decode()
    assert stamps == expected


def test_each_field_carries_its_own_unit_in_every_message_file(tmp_path):
    """The bag's per-field topics and the MCAP's channels say the field's unit: the
    signal's for value, per second for the index, none for eta (the figures' units)."""

    def custom_topics(folder: Path) -> dict:
        info = yaml.safe_load((folder / "metadata.yaml").read_text())
        return json.loads(info["rosbag2_bagfile_information"]["custom_data"]["vibtool.topics"])

    bag = stiff_ros2_bag(tmp_path / "bag", storage="mcap")
    args = (bag, "--signal", "/twist.twist.linear.x")
    out_bag, out_mcap = tmp_path / "result_bag", tmp_path / "result.mcap"
    for out in (f"{out_bag}/", out_mcap):
        proc = run("analyze", *args, "-o", out)
        assert proc.returncode == 0, proc.stderr.decode()
    topics = custom_topics(out_bag)
    ours = "/vibtool/twist/twist/linear/x"
    expected = {"value": "m/s", "index_raw": "m/s²", "index": "m/s²", "eta": "dimensionless"}
    assert {f: topics[f"{ours}/{f}"]["unit"] for f in FIELDS} == expected
    from mcap.reader import make_reader

    with out_mcap.open("rb") as handle:
        channels = make_reader(handle).get_summary().channels.values()
    meta = next(c.metadata for c in channels if c.topic == ours)
    assert (meta["unit"], meta["index_unit"]) == ("m/s", "m/s²")
    # a CSV of seconds does not say: empty, not a guess; eta has none either way
    assert run("analyze", *STIFF, "-o", tmp_path / "csv_bag").returncode == 0
    topics = custom_topics(tmp_path / "csv_bag")
    assert [topics[f"{TOPIC}/{f}"]["unit"] for f in FIELDS] == ["", "", "", "dimensionless"]


# --- ROS 2 bag ------------------------------------------------------------------------------


def test_bag_folder_plays_with_stock_types_and_holds_the_csv_values(tmp_path):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    out = tmp_path / "result_bag"
    proc = run("analyze", *STIFF, "-o", f"{out}/")
    assert proc.returncode == 0, proc.stderr.decode()
    assert sorted(p.name for p in out.iterdir()) == ["metadata.yaml", "result_bag.mcap"]
    info = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 8 and info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["result_bag.mcap"]
    store = get_typestore(Stores.ROS2_JAZZY)
    topics = {
        t["topic_metadata"]["name"]: t["topic_metadata"] for t in info["topics_with_message_count"]
    }
    assert set(topics) == {f"{TOPIC}/{f}" for f in FIELDS} | {f"{TOPIC}/spans"}
    for meta in topics.values():  # std_msgs, with the hash a ROS 2 install computes
        assert meta["type"].startswith("std_msgs/msg/")
        assert meta["type_description_hash"] == store.hash_rihs01(meta["type"])
        qos = yaml.safe_load(meta["offered_qos_profiles"])
        assert qos[0]["reliability"] == 1 and qos[0]["durability"] == 2  # reliable, volatile
    rows = csv_rows(*STIFF)
    values: dict[str, list[str]] = {}
    with Reader(out) as reader:
        for connection, _, raw in reader.messages():
            message = store.deserialize_cdr(raw, connection.msgtype)
            if connection.msgtype == "std_msgs/msg/Float64":
                values.setdefault(connection.topic, []).append(repr(float(message.data)))
    for k, field in enumerate(FIELDS, start=1):
        assert values[f"{TOPIC}/{field}"] == [r[k] for r in rows[1:]]


def test_bag_spans_and_its_mcap_are_readable_without_rosbags(tmp_path):
    out = tmp_path / "run"  # no suffix: a bag folder
    assert run("analyze", *STIFF, "-o", out).returncode == 0
    got = mcap_messages(out / "run.mcap")
    spans = [tuple(d.data) for _, d in got[f"{TOPIC}/spans"]]
    assert got[f"{TOPIC}/spans"][0][1].layout.dim[0].label == ",".join(SPAN_FIELDS)
    expected = stiff_result().summary().eta_spans
    assert [(s[0], s[1]) for s in spans] == list(expected)


def test_bag_folder_is_never_clobbered_and_only_a_bag_is_replaced(tmp_path):
    log = (short_log(tmp_path), "--signal", "velocity")
    out = tmp_path / "result_bag"
    assert run("analyze", *log, "-o", out).returncode == 0
    before = (out / "metadata.yaml").read_bytes()
    (out / "mine.txt").write_text("precious")
    assert "--force" in assert_clean_error(run("analyze", *log, "-o", out))
    assert (out / "mine.txt").read_text() == "precious"  # refused: untouched
    assert run("analyze", *log, "-o", out, "--force").returncode == 0
    assert not (out / "mine.txt").exists() and (out / "metadata.yaml").read_bytes() == before
    other = tmp_path / "photos"
    other.mkdir()
    (other / "a.jpg").write_text("x")
    line = assert_clean_error(run("analyze", *log, "-o", f"{other}/", "--force"))
    assert "not a ROS 2 bag" in line and (other / "a.jpg").read_text() == "x"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["photos", "result_bag", "short.csv"]


def test_a_pipe_or_device_is_never_replaced_by_an_output(tmp_path):
    """Outputs are renamed into place: onto a FIFO (or /dev/null, as root) that would
    replace the node itself, so a path that is not a regular file is refused, with
    --force too, and a file where a bag folder would go says why a folder."""
    import os
    import stat

    from vibtool.outputs.files import atomic_output

    fifos = [tmp_path / name for name in ("pipe.csv", "pipe.png", "pipe.json")]
    for fifo in fifos:
        os.mkfifo(fifo)
    for extra in (
        ("--format", "csv", "-o", fifos[0]),
        ("-o", tmp_path / "t.csv", "--plot", fifos[1]),
        ("-o", tmp_path / "t.csv", "--extrema", fifos[2]),
    ):
        line = assert_clean_error(run("analyze", *STIFF, *extra, "--force"))
        assert "not a regular file" in line, line
    with pytest.raises(InputError, match="not a regular file"):
        with atomic_output(fifos[0], overwrite=True) as tmp:
            Path(tmp).write_text("x")
    assert all(stat.S_ISFIFO(fifo.lstat().st_mode) for fifo in fifos)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(f.name for f in fifos)
    plain = tmp_path / "result"  # no suffix: a bag's folder, but a file is there
    plain.write_text("precious")
    line = assert_clean_error(run("analyze", *STIFF, "-o", plain, "--force"))
    assert "ROS 2 bag" in line and "--format" in line and plain.read_text() == "precious"


def test_a_failed_bag_leaves_no_folder(tmp_path):
    from vibtool.analysis.plan import plan_outputs
    from vibtool.outputs.bagout import write_bag

    cols = {"time": np.arange(5) * 0.1, **{f: np.ones(5) for f in FIELDS}}
    plan = plan_outputs(str(STIFF_CSV), output=str(tmp_path / "bag") + "/")
    assert plan["timeline"].folder

    def half_then_fail(path: Path) -> None:
        write_bag(path, [SignalTimeline("x", cols)])
        assert (path / "metadata.yaml").exists()
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        plan.write({"timeline": half_then_fail})
    assert list(tmp_path.iterdir()) == []


# --- merged copy of an MCAP log --------------------------------------------------------------


def records_of(path: Path):
    """Schemas, channels (by id), messages (file order), attachments and metadata of an MCAP."""
    from mcap.records import Attachment, Channel, Message, Metadata, Schema
    from mcap.stream_reader import StreamReader

    schemas, channels, messages, attachments, metadata = {}, {}, [], [], []
    with path.open("rb") as handle:
        for record in StreamReader(handle).records:
            if isinstance(record, Schema):
                schemas[record.id] = (record.name, record.encoding, record.data)
            elif isinstance(record, Channel):
                channels[record.id] = (
                    record.topic,
                    record.message_encoding,
                    record.schema_id,
                    record.metadata,
                )
            elif isinstance(record, Message):
                topic = channels[record.channel_id][0]
                messages.append(
                    (topic, record.log_time, record.publish_time, record.sequence, record.data)
                )
            elif isinstance(record, Attachment):
                attachments.append((record.name, record.media_type, record.log_time, record.data))
            elif isinstance(record, Metadata):
                metadata.append((record.name, record.metadata))
    return schemas, channels, messages, attachments, metadata


def channels_by_topic(records) -> dict[str, tuple]:
    """Each channel's encoding and schema (name, encoding, bytes), by topic; the ids are the
    writer's (a source numbered 3, 6, 8 is renumbered 1, 2, 3)."""
    schemas, channels = records[0], records[1]
    return {
        topic: (encoding, schemas.get(schema_id))
        for topic, encoding, schema_id, _ in channels.values()
    }


def test_merge_keeps_every_original_message_byte_for_byte(tmp_path):
    out, evo = tmp_path / "both.mcap", realdata(EVO)
    args = (evo, *ODOM)
    proc = run("analyze", *args, "--merge-into", out)
    assert proc.returncode == 0, proc.stderr.decode()
    old, new = records_of(evo), records_of(out)
    ours = "/vibtool/odom/twist/twist/linear/x"
    assert channels_by_topic(new) == {
        **channels_by_topic(old),  # each with its schema, byte for byte
        ours: ("cdr", (SAMPLE_TYPE, "ros2msg", SAMPLE_DEFINITION.encode())),
        f"{ours}/spans": ("cdr", (SPAN_TYPE, "ros2msg", SPAN_DEFINITION.encode())),
    }
    assert [m for m in new[2] if not m[0].startswith("/vibtool/")] == old[2]
    metadata = new[4]
    assert metadata[-1][0] == "vibtool"
    merged = mcap_messages(out, [ours, "/odom"])
    rows = csv_rows(*args)
    assert_samples_are_the_csv(rows, [d for _, d in merged[ours]])
    assert "no absolute time" not in proc.stderr.decode()
    # lined up with its source: each sample at the log time of the message it came from
    # (its header stamp is the sample's time; the stamps are simulation time, near 1970,
    # and drift from the log time by 0.7 s over the log), not at the stamps' offsets
    odom = [
        (d.header.stamp.sec * 10**9 + d.header.stamp.nanosec, m.log_time)
        for m, d in merged["/odom"]
    ]
    logged: dict[int, set[int]] = {}
    for stamp, log_time in odom:
        logged.setdefault(stamp - odom[0][0], set()).add(log_time)
    stamps = [m.log_time for m, _ in merged[ours]]
    assert all(t in logged[round(float(r[0]) * 1e9)] for t, r in zip(stamps, rows[1:], strict=True))
    offsets = [odom[0][1] + round(float(r[0]) * 1e9) for r in rows[1:]]
    assert max(abs(a - b) for a, b in zip(stamps, offsets, strict=True)) > 0.5e9  # they differ


def test_merge_keeps_attachments_metadata_and_schemaless_channels(tmp_path):
    from mcap.writer import Writer

    source = tmp_path / "log.mcap"
    result = stiff_result()
    frame = zip(result.time.tolist(), result.value.tolist(), strict=True)
    with source.open("wb") as handle:
        writer = Writer(handle)
        writer.start(profile="", library="a test")
        writer.add_attachment(1, 2, "calibration.yaml", "text/yaml", b"k: 1\n")
        writer.add_metadata("robot", {"name": "arm"})
        schema = writer.register_schema("v", "jsonschema", b'{"type": "object"}')
        sig = writer.register_channel("/v", "json", schema, {"note": "kept"})
        raw = writer.register_channel("/raw", "json", 0)
        for k, (t, v) in enumerate(frame):
            ns = EPOCH_NS + round(t * 1e9)
            writer.add_message(sig, ns, json.dumps({"x": v}).encode(), ns + 7, k)
            if k % 100 == 0:
                writer.add_message(raw, ns, b"{}", ns, 0)
        writer.finish()
    out = tmp_path / "both.mcap"
    proc = run("analyze", source, "--signal", "/v.x", "--merge-into", out)
    assert proc.returncode == 0, proc.stderr.decode()
    old, new = records_of(source), records_of(out)
    assert [m for m in new[2] if m[0] in ("/v", "/raw")] == old[2]
    assert new[3] == old[3] and new[4][: len(old[4])] == old[4]
    assert new[1][raw] == old[1][raw] and new[1][sig] == old[1][sig]  # numbered 1, 2: kept
    assert new[1][sig][3] == {"note": "kept"}


@pytest.mark.parametrize(
    ("log", "extra", "says"),
    [
        (STIFF_CSV, (), "copies an MCAP input"),
        ("-", (), "standard input is not one"),
        ("rosbag2/mcap/cdr_test", (), "cdr_test_0.mcap"),
        (EVO, ("--stream",), "needs the whole log"),
        (EVO, ("--observer", "spectral"), "time-domain observer"),
    ],
)
def test_merge_refuses_what_it_cannot_copy(tmp_path, log, extra, says):
    if isinstance(log, str) and log != "-":  # a real log, by its path under realdata
        log = realdata(log)
    out = tmp_path / "both.mcap"
    line = assert_clean_error(run("analyze", log, *ODOM, "--merge-into", out, *extra))
    assert says in line and not out.exists()


def test_merge_never_overwrites_the_input_or_a_file(tmp_path):
    copy, evo = tmp_path / "log.mcap", realdata(EVO)
    copy.write_bytes(evo.read_bytes())
    assert "is the input" in assert_clean_error(run("analyze", copy, *ODOM, "--merge-into", copy))
    assert copy.read_bytes() == evo.read_bytes()
    out = tmp_path / "both.mcap"
    out.write_text("precious")
    assert "--force" in assert_clean_error(run("analyze", copy, *ODOM, "--merge-into", out))
    assert out.read_text() == "precious"
    line = assert_clean_error(run("analyze", copy, *ODOM, "--merge-into", tmp_path / "b.xyz"))
    assert ".mcap" in line


def test_merging_a_merged_file_is_refused(tmp_path):
    once = tmp_path / "once.mcap"
    assert run("analyze", realdata(EVO), *ODOM, "--merge-into", once).returncode == 0
    line = assert_clean_error(run("analyze", once, *ODOM, "--merge-into", tmp_path / "twice.mcap"))
    assert "merge into the original log" in line and not (tmp_path / "twice.mcap").exists()


# --- suffixes and where formats go ------------------------------------------------------------


def test_an_unknown_suffix_is_an_error_for_every_output(tmp_path):
    line = assert_clean_error(run("analyze", *STIFF, "-o", tmp_path / "r.xyz"))
    assert ".csv, .json, .parquet, .pq, .mcap, or a folder (r/) for a ROS 2 bag" in line
    line = assert_clean_error(run("analyze", *STIFF, "--extrema", tmp_path / "e.mcap"))
    assert "'.mcap' is not a columns format; use .csv, .json, .parquet, .pq" in line
    line = assert_clean_error(run("tune", "--fl", "2", "--fh", "15", "-o", tmp_path / "t.cfg"))
    assert "not a tuning format; use .toml, .json" in line
    assert list(tmp_path.iterdir()) == []
    # --format decides where it is given
    assert run("analyze", *STIFF, "--format", "csv", "-o", tmp_path / "r.xyz").returncode == 0
    assert (tmp_path / "r.xyz").read_text().startswith("time,value,index_raw,index,eta\n")


def test_planner_suffix_rules():
    from vibtool.outputs.plan import COLUMNS, REPORT, TIMELINE, TUNING, output_for

    for path, kind in (("a.txt", COLUMNS), ("t.png", TUNING), ("a.txt", TIMELINE)):
        with pytest.raises(InputError, match="is not a"):
            output_for("x", path, kind)
    assert output_for("report", "r.txt", REPORT).format == "table"
    assert output_for("timeline", "r.MCAP", TIMELINE).format == "mcap"
    bag = output_for("timeline", "r/", TIMELINE)
    assert (bag.format, bag.folder, bag.name) == ("rosbag2", True, "r/")
    assert output_for("timeline", "r", TIMELINE, format="csv").format == "csv"
    with pytest.raises(InputError, match="names a folder"):
        output_for("timeline", "r/", TIMELINE, format="csv")
    with pytest.raises(InputError, match="not to standard output"):
        output_for("timeline", None, TIMELINE, format="mcap")


@pytest.mark.parametrize(
    ("extra", "says"),
    [
        (("--stream", "-o", "{tmp}/r.mcap"), "needs the whole log"),
        (("--stream", "-o", "{tmp}/r/"), "needs the whole log"),
        (("--observer", "spectral", "-o", "{tmp}/r.mcap"), "time-domain observer"),
        (("--format", "csv", "-o", "{tmp}/r/"), "names a folder"),
    ],
)
def test_message_outputs_refused_where_they_cannot_be(tmp_path, extra, says):
    args = [a.format(tmp=tmp_path) for a in extra]
    assert says in assert_clean_error(run("analyze", *STIFF, *args))
    assert list(tmp_path.iterdir()) == []
