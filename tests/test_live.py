"""The live side of ``analyze --stream``: the Foxglove view, the live gate, live tables.

The view is received by a real WebSocket client (``websockets``, the subprotocol
the SDK speaks) and its CDR messages decoded with rosbags from the definitions
the channels advertise; the gate and the table are watched on a real process
whose input pipe stays open, as ``tail -f log.csv | vibtool analyze - --stream``.
"""

from __future__ import annotations

import io
import json
import math
import os
import re
import signal
import socket
import struct
import subprocess
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from bag_helpers import realdata
from cli_helpers import STIFF_CSV, assert_clean_error, run, vibtool_command
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from vibtool.analysis.stream import observe_chunks
from vibtool.observer.config import resolve_config
from vibtool.outputs.live import LiveView
from vibtool.outputs.timelines import (
    FIELDS,
    SAMPLE_DEFINITION,
    SAMPLE_TYPE,
    SPAN_DEFINITION,
    SPAN_FIELDS,
    SPAN_TYPE,
    spans_topic,
    topic_of,
)

#: The subprotocol foxglove-sdk's server speaks (it refuses a client that offers none).
SUBPROTOCOL = "foxglove.sdk.v1"
#: The Foxglove WebSocket protocol's binary opcode of a message on a subscription.
MESSAGE_DATA = 0x01
RATE = 500
CONFIG = resolve_config(None, None)  # what `analyze` uses without --preset or --config
TYPES = get_typestore(Stores.EMPTY)
TYPES.register(get_types_from_msg(SAMPLE_DEFINITION, SAMPLE_TYPE))
TYPES.register(get_types_from_msg(SPAN_DEFINITION, SPAN_TYPE))


def burst(seconds: float = 6.0, amplitude: float = 0.01) -> np.ndarray:
    """A 10 Hz vibration from 1 s to 2.5 s in a quiet signal at :data:`RATE`: one span of
    η < 1, which closes at 5.72 s, while the stream goes on."""
    u = np.arange(int(seconds * RATE)) / RATE
    vibration = np.where((u > 1) & (u < 2.5), amplitude * np.sin(2 * np.pi * 10 * u), 0)
    return vibration + 1e-5 * np.sin(7.3 * u)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def offline_rows(data: bytes, *args: str) -> list[bytes]:
    """The rows of the offline CSV timeline of ``data`` (header first)."""
    proc = run("analyze", "-", "--format", "csv", *args, input=data)
    assert proc.returncode == 0, proc.stderr.decode()
    return proc.stdout.splitlines(keepends=True)


def brute_spans(frame: pd.DataFrame, ts: float) -> list[tuple[float, float, float, float]]:
    """Spans of η < 1 from the CSV columns, one sample at a time (the channels' definition:
    recovery is T_s times the span's samples after its last raw index above V_min)."""
    spans, run_ = [], []
    for row in [*frame.itertuples(index=False), None]:
        if row is not None and row.eta < 1:
            run_.append(row)
            continue
        if run_:
            hot = [k for k, r in enumerate(run_) if r.index_raw > CONFIG.v_min]
            after = len(run_) - 1 - hot[-1] if hot else len(run_)
            recovery = after * ts if row is not None else math.nan
            spans.append((run_[0].time, run_[-1].time, min(r.eta for r in run_), recovery))
            run_ = []
    return spans


class Output:
    """Everything a process writes on a pipe, read by a thread (a full pipe never blocks it)."""

    def __init__(self, pipe: io.BufferedReader) -> None:
        self._data = bytearray()
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._read, args=(pipe,), daemon=True)
        self._thread.start()

    def _read(self, pipe: io.BufferedReader) -> None:
        while block := pipe.read1(1 << 16):
            with self._lock:
                self._data += block

    @property
    def data(self) -> bytes:
        with self._lock:
            return bytes(self._data)

    def wait_for(self, done: Callable[[bytes], bool], timeout: float = 30) -> bytes:
        deadline = time.monotonic() + timeout
        while not done(data := self.data):
            assert time.monotonic() < deadline, data[-500:]
            time.sleep(0.02)
        return data

    def closed(self, timeout: float = 30) -> bytes:
        self._thread.join(timeout)
        return self.data


@contextmanager
def vibtool(*args: object) -> Iterator[tuple[subprocess.Popen, Output, Output]]:
    """``vibtool *args`` as a real process with stdin a pipe we hold open."""
    proc = subprocess.Popen(
        [*vibtool_command(), *map(str, args)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env={**os.environ, "PYTHONFAULTHANDLER": "1"},  # a hung process can say where it is
    )
    assert proc.stdin is not None and proc.stdout is not None and proc.stderr is not None
    try:
        yield proc, Output(proc.stdout), Output(proc.stderr)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait(timeout=30)
        for pipe in (proc.stdin, proc.stdout, proc.stderr):
            pipe.close()


def feed(proc: subprocess.Popen, data: bytes) -> None:
    """Write ``data`` to the process and flush it, leaving the pipe open."""
    assert proc.stdin is not None
    proc.stdin.write(data)
    proc.stdin.flush()


class Viewer:
    """A Foxglove WebSocket client: what a viewer does, with ``websockets``.

    It subscribes to topics as they are advertised and decodes the messages of its
    subscriptions (1 the first topic's, 2 the second's, ...) with rosbags.
    """

    def __init__(self, url: str, timeout: float = 30) -> None:
        deadline = time.monotonic() + timeout
        while True:  # until the server is up
            try:
                self.ws = connect(url, subprotocols=[SUBPROTOCOL], open_timeout=5)  # type: ignore[list-item]
                self.ws.__enter__()  # websockets 17 wants the context entered
                break
            except OSError:
                assert time.monotonic() < deadline, f"no live view at {url}"
                time.sleep(0.1)
        assert self.ws.subprotocol == SUBPROTOCOL
        hello = json.loads(self.ws.recv(timeout=10))
        assert hello["op"] == "serverInfo" and hello["name"] == "vibtool"
        self.advertised: dict[str, dict] = {}
        self.channels: dict[int, dict] = {}  # by subscription id
        self.got: list[tuple[int, int, object]] = []  # (subscription, log time, message)
        self.latest = -1  # the latest log time of a sample received

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.ws.__exit__(None, None, None)

    def subscribe(self, topics: list[str], timeout: float = 30) -> dict[int, dict]:
        """Wait for ``topics`` to be advertised and subscribe to them."""
        deadline = time.monotonic() + timeout
        while not set(topics) <= set(self.advertised):
            self._take(self.ws.recv(timeout=max(deadline - time.monotonic(), 0.01)))
        self.channels = {k: self.advertised[t] for k, t in enumerate(topics, start=1)}
        self._send(self.channels)
        return self.channels

    def _send(self, subscriptions: dict[int, dict]) -> None:
        entries = [{"id": k, "channelId": c["id"]} for k, c in subscriptions.items()]
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": entries}))

    def _take(self, frame: str | bytes) -> None:
        if isinstance(frame, str):
            message = json.loads(frame)
            if message["op"] == "advertise":
                self.advertised.update({c["topic"]: c for c in message["channels"]})
            elif message["op"] == "status" and "Unknown channel" in message["message"]:
                # foxglove-sdk 0.30 may advertise a channel a moment before it takes
                # subscriptions to it: ask again, as a viewer's retry would
                unknown = int(message["message"].rsplit(":", 1)[1])
                time.sleep(0.05)
                self._send({k: c for k, c in self.channels.items() if c["id"] == unknown})
            return
        opcode, subscription, log_time = struct.unpack_from("<BIQ", frame)
        assert opcode == MESSAGE_DATA
        msgtype = SAMPLE_TYPE if subscription == 1 else SPAN_TYPE
        self.got.append((subscription, log_time, TYPES.deserialize_cdr(frame[13:], msgtype)))
        if subscription == 1:
            self.latest = max(self.latest, log_time)

    def receive(self, until: Callable[[list], bool], timeout: float = 30) -> bool:
        """Take frames until ``until(self.got)`` holds (True) or ``timeout`` s pass (False)."""
        deadline = time.monotonic() + timeout
        while not until(self.got):
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            try:
                self._take(self.ws.recv(timeout=left))
            except TimeoutError:
                return False
        return True

    def of(self, subscription: int) -> list[tuple[int, object]]:
        """``(log time, message)`` received on one subscription."""
        return [(t, m) for s, t, m in self.got if s == subscription]


# --------------------------------------------------------------------------- live view


def test_a_websocket_client_receives_the_csv_values_while_stdin_is_open():
    values = burst()
    data = [f"{v!r}\n".encode() for v in values.tolist()]
    expected = offline_rows(b"velocity\n" + b"".join(data), "--rate", str(RATE))
    port = free_port()
    with vibtool("analyze", "-", "--stream", "--rate", RATE, "--foxglove", f"127.0.0.1:{port}") as (
        proc,
        out,
        err,
    ):
        viewer = Viewer(f"ws://127.0.0.1:{port}")
        feed(proc, b"velocity\n" + b"".join(data[:100]))  # the channels come with the first rows
        channels = viewer.subscribe([topic_of("velocity"), spans_topic("velocity")])
        assert channels[1]["encoding"] == "cdr" and channels[1]["schemaName"] == SAMPLE_TYPE
        assert channels[1]["schema"] == SAMPLE_DEFINITION and channels[2]["schemaName"] == SPAN_TYPE
        assert channels[1]["metadata"]["signal"] == "velocity"
        assert channels[1]["metadata"]["unit"] == channels[1]["metadata"]["index_unit"] == ""
        for start in range(100, len(data), 400):  # a tail -f writer: rows now and then
            end = min(start + 400, len(data))
            feed(proc, b"".join(data[start:end]))
            out.wait_for(lambda b, n=end: b.count(b"\n") >= n + 1)
            # rows just after subscribing may pass before the server has taken it
            last = round((end - 1) / RATE * 1e9)
            viewer.receive(lambda g, n=last: viewer.latest >= n, 5)
        assert viewer.receive(lambda g: any(s == 2 for s, _, _ in g))
        assert proc.poll() is None  # all of it while the input is still open
        assert out.data == b"".join(expected)

        samples = viewer.of(1)
        by_stamp = {round(float(row.split(b",")[0]) * 1e9): row for row in expected[1:]}
        first = next(k for k, row in enumerate(expected[1:]) if by_stamp[samples[0][0]] is row)
        assert first <= 600 and len(samples) == len(expected) - 1 - first  # none lost after it
        for stamp, message in samples:
            cells = by_stamp[stamp].decode().rstrip("\n").split(",")[1:]
            assert [repr(getattr(message, f)) for f in FIELDS] == cells, stamp

        frame = pd.read_csv(io.BytesIO(b"".join(expected)))
        reference = brute_spans(frame, 1 / RATE)
        assert len(reference) == 1 and reference[0][1] < 5.9  # it closed before the input ended
        ((stamp, span),) = viewer.of(2)
        assert tuple(getattr(span, f) for f in SPAN_FIELDS) == pytest.approx(reference[0])
        assert (span.start, span.end) == reference[0][:2] and stamp == round(span.start * 1e9)

        proc.stdin.close()  # the end of input stops the server
        assert proc.wait(timeout=30) == 0
        with pytest.raises(ConnectionClosed):
            while True:
                viewer.ws.recv(timeout=10)
    assert err.closed() == b"Note: times made from the sample rate: t = k / 500 Hz\n"


def test_the_library_view_stamps_absolute_times_and_closes_spans_as_they_end():
    """From Python: a LiveView fed StreamChunks; a log whose absolute start is known is
    stamped with it (start + offset), the span is sent when it closes."""
    t = 3.0 + np.arange(8 * RATE) / RATE
    y = burst(8)
    start_ns = 1_700_000_000_123_456_789
    cuts = [0, 300, 800, 1300, 1900, 2500, 3000, 3500, 4000]
    chunks = list(
        observe_chunks(
            [(t[a:b], y[a:b]) for a, b in zip(cuts, cuts[1:])], CONFIG, sample_period=1 / RATE
        )
    )
    with LiveView(port=0) as view:
        assert view.url == f"ws://127.0.0.1:{view.port}" and view.port > 0
        signal_feed = view.signal("/wrench.wrench.force.x", v_min=CONFIG.v_min, unit="N")
        with Viewer(view.url) as viewer:
            signal_feed.publish(chunks[0], start_ns=start_ns)  # advertises; nobody listens yet
            channels = viewer.subscribe([signal_feed.topic, signal_feed.spans_topic])
            assert channels[1]["topic"] == "/vibtool/wrench/wrench/force/x"
            assert channels[1]["metadata"] == {
                "signal": "/wrench.wrench.force.x",
                "unit": "N",
                "index_unit": "N/s",
                "time": "absolute",
            }
            deadline = time.monotonic() + 30
            while not signal_feed.watched:  # taking frames: a retried subscription comes in one
                assert time.monotonic() < deadline
                viewer.receive(lambda g: False, 0.05)
            closed = 0
            for chunk in chunks[1:]:  # read as it goes: what a viewer does
                closed += signal_feed.publish(chunk)
                wanted = len(viewer.got) + len(chunk) + closed - len(viewer.of(2))
                assert viewer.receive(lambda g, n=wanted: len(g) == n)
            assert closed == 1 and signal_feed.finish() == 0
    samples = viewer.of(1)
    rows = np.concatenate([np.column_stack([getattr(c, f) for f in FIELDS]) for c in chunks[1:]])
    times = np.concatenate([c.time for c in chunks[1:]])
    assert [stamp for stamp, _ in samples] == [
        start_ns + round((x - 3.0) * 1e9) for x in times.tolist()
    ]
    assert [[getattr(m, f) for f in FIELDS] for _, m in samples] == rows.tolist()
    ((stamp, span),) = viewer.of(2)
    assert stamp == start_ns + round((span.start - 3.0) * 1e9)
    assert (span.start, span.end) == pytest.approx((5.448, 8.722)) and span.recovery > 0


def test_foxglove_errors_are_one_line():
    port_holder = socket.socket()
    port_holder.bind(("127.0.0.1", 0))
    port_holder.listen()
    port = port_holder.getsockname()[1]
    data = b"velocity\n0.1\n0.2\n"
    try:
        line = assert_clean_error(
            run("analyze", "-", "--stream", "--rate", "500", "--foxglove", port, input=data)
        )
    finally:
        port_holder.close()
    assert f"127.0.0.1:{port}" in line and "in use" in line and "--foxglove 0" in line
    line = assert_clean_error(run("analyze", "-", "--stream", "--foxglove", "host:", input=data))
    assert "'host:'" in line and "--foxglove 8765" in line and "0.0.0.0:8765" in line
    line = assert_clean_error(run("analyze", STIFF_CSV, "--signal", "velocity", "--foxglove", "0"))
    assert "--stream" in line


# --------------------------------------------------------------------------- live gate


def test_the_gate_fires_at_the_first_row_above_while_the_pipe_is_open():
    data = STIFF_CSV.read_bytes()
    expected = offline_rows(data, "--signal", "velocity")
    first = next(k for k, row in enumerate(expected[1:], 1) if float(row.split(b",")[3]) > 34)
    with vibtool("analyze", "-", "--stream", "--signal", "velocity", "--fail-above", 34) as (
        proc,
        out,
        err,
    ):

        def write() -> None:
            try:
                feed(proc, data)  # all of it, more than the pipe holds; the pipe stays open
            except BrokenPipeError:
                pass  # the gate closed it, as it closes `tail -f`'s

        writer = threading.Thread(target=write, daemon=True)
        writer.start()
        assert proc.wait(timeout=30) == 1
        assert out.closed() == b"".join(expected[: first + 1])  # ends with the row above 34
        cells = expected[first].split(b",")
        t, index = float(cells[0]), float(cells[3])
        said = re.fullmatch(
            r"vibtool: index (\S+) at t = (\S+) s exceeds --fail-above 34\n", err.closed().decode()
        )
        assert said, err.closed()
        assert float(said[2]) == t and float(said[1]) > 34  # the row's time, read as above 34
        assert abs(float(said[1]) - index) <= 1e-5 * index and len(said[1]) < 12


CASES = [
    (STIFF_CSV, ["--signal", "velocity"]),
    ("tecnalia-force/Trial_3.csv", ["--signal", "objectRightFx"]),  # a real log: realdata
]


@pytest.mark.parametrize(("path", "args"), CASES, ids=["stiff", "tecnalia"])
def test_the_gate_writes_every_output_up_to_its_row(tmp_path: Path, path: Path, args: list[str]):
    path = realdata(path) if isinstance(path, str) else path
    data = path.read_bytes()
    rows = offline_rows(data, *args)
    index = np.array([float(r.split(b",")[3]) for r in rows[1:]])
    for limit in (float(np.quantile(index, 0.6)), float(index.max())):  # fires; never fires
        json_out, extrema = tmp_path / f"{limit}.json", tmp_path / f"{limit}.ext.csv"
        proc = run(
            "analyze", "-", "--stream", *args, "--fail-above", limit, "-o", json_out,
            "--extrema", extrema, input=data,
        )  # fmt: skip
        above = np.flatnonzero(index > limit)
        kept = int(above[0]) + 1 if above.size else index.size
        assert proc.returncode == (1 if above.size else 0), proc.stderr.decode()
        timeline = json.loads(json_out.read_text())
        assert [r["index"] for r in timeline] == index[:kept].tolist()
        offline_extrema = tmp_path / "offline.ext.csv"
        run("analyze", "-", *args, "-o", tmp_path / "t.csv", "--extrema", offline_extrema,
            "--force", input=data)  # fmt: skip
        everything = pd.read_csv(offline_extrema)
        mine = pd.read_csv(extrema)
        assert len(mine) <= len(everything)
        pd.testing.assert_frame_equal(mine, everything.iloc[: len(mine)])
        assert (mine["time"] <= timeline[-1]["time"]).all()


def test_the_gate_stops_a_table_and_still_ends_with_the_summary():
    proc = run(
        "analyze", "-", "--stream", "--signal", "velocity", "--fail-above", 34, "--format",
        "table", input=STIFF_CSV.read_bytes(),
    )  # fmt: skip
    assert proc.returncode == 1
    lines = proc.stdout.decode().splitlines()
    k = next(k for k, line in enumerate(lines) if line.startswith("signal "))
    assert lines[k - 1].split()[0] == "6.238" and lines[k - 1].split()[3] == "34"
    assert "peak index    34 at t = 6.238 s" in lines[k + 3]
    assert "index 34.00002 at t = 6.238 s" in proc.stderr.decode()


# --------------------------------------------------------------------------- live table


def test_a_table_prints_rows_live_and_its_summary_on_ctrl_c():
    """`tail -f log.csv | vibtool analyze - --stream --format table`: rows as they come,
    and, since such a stream only ends with Ctrl-C, the summary then; a live view stops."""
    data = STIFF_CSV.read_bytes().splitlines(keepends=True)
    port = free_port()
    args = ["--signal", "velocity", "--format", "table", "--foxglove", f"127.0.0.1:{port}"]
    with vibtool("analyze", "-", "--stream", *args) as (proc, out, err):
        viewer = Viewer(f"ws://127.0.0.1:{port}")
        feed(proc, b"".join(data[:1001]))
        text = out.wait_for(lambda b: b.count(b"\n") >= 1001)  # header and 1000 rows
        assert text.split(b"\n")[1000].split()[0] == b"1.998" and proc.poll() is None
        proc.send_signal(signal.SIGINT)
        try:
            status = proc.wait(timeout=30)
        except subprocess.TimeoutExpired:  # it has happened, rarely, under load
            proc.send_signal(signal.SIGABRT)  # PYTHONFAULTHANDLER: each thread's stack
            proc.wait(timeout=30)
            pytest.fail(f"no exit 30 s after SIGINT; where it was:\n{err.closed()[:6000]!r}")
        assert status == 130
        summary = out.closed()[len(text) :].decode()
        with pytest.raises(ConnectionClosed):  # the server stopped with the process
            while True:
                viewer.ws.recv(timeout=10)
    assert summary.startswith("signal        velocity\nsamples       1000 over 1.998 s"), summary
    assert "eta < 1" in summary
    assert err.closed().strip() == b""  # click ends the ^C line, nothing else
