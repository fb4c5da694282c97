"""Hostile binary logs: damaged bags, MCAP, db3 and Parquet files keep vibtool's promise.

Every ROS 1 bag, ROS 2 bag (folder, ``.db3`` and ``.mcap``), MCAP and Parquet
file in ``../shared/realdata`` and ``sample_data`` is mutated (cut at many
offsets, bytes flipped, length fields overwritten with 0, huge or negative
values, regions zeroed; a bag folder's ``metadata.yaml`` gets values of the
wrong type, deleted lines, bad UTF-8) and run through ``vibtool analyze`` and
``vibtool topics`` in the hostile worker (:mod:`hostile`), which judges each
run: exit 0, 1 or 2 with one ``Error:`` line, no traceback, nothing left in
the output folder after an error, within the time and memory bound.

The mutations come from a fixed seed: one of each log in CI (a round),
twenty-five rounds with ``VIBTOOL_FUZZ=long``. A failure names the source, the
mutation and the command, so it can be replayed with :func:`mutated`.

Below the fuzz test, one named regression test per example of issue 13.
"""

from __future__ import annotations

import json
import random
import re
import shutil
import struct
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from bag_helpers import REALDATA, realdata
from cli_helpers import SAMPLE
from hostile import describe, fuzz_budget, fuzz_seed, problems

SEED = fuzz_seed(20240613)
#: Suffixes of the binary logs fuzzed here; folders holding metadata.yaml are ROS 2 bags.
SUFFIXES = (".bag", ".mcap", ".db3", ".parquet")

# A real signal of each log (``topics`` lists them); logs not named here get a
# made-up one, which still makes analyze open and check the log.
SIGNALS = {
    "plotjuggler/tilt_laser.bag": "/velocity.twist.linear.x",
    "plotjuggler/fake_joint_state.bag": "/fake_joints_state.position[0]",
    "plotjuggler/rosbag2_test": "/battery.voltage",
    "plotjuggler/rosbag2_test/rosbag2_test_0.db3": "/battery.voltage",
    "rosbagjs/example-lz4.bag": "/turtle1/pose.linear_velocity",
    "rosbagjs/example-bz2.bag": "/turtle1/pose.linear_velocity",
    "rosbagjs/example-unsorted-chunks.bag": "foo.data",
    "rosbagjs/no-messages.bag": "/any.data",
    "evo/tf_example.bag": "/tf",
    "evo/tf_example": "/tf",
    "evo/tf_example/tf_example.db3": "/tf",
    "evo/nav2_turtlebot.mcap": "/odom.twist.twist.linear.x",
    "rosbag2parquet/base_msgs": "/one_shot/twist.linear.x",
    "rosbag2parquet/base_msgs/base_msgs_0.mcap": "/one_shot/twist.linear.x",
    "rosbag2parquet/array_msgs": "/one_shot/imu.orientation.x",
    "rosbag2parquet/array_msgs/array_msgs_0.mcap": "/one_shot/imu.orientation.x",
    "rosbags-rs/test_bag_mcap": "/test/geometry_msgs/wrench_stamped.wrench.force.x",
    "rosbags-rs/test_bag_mcap/test_bag_mcap.mcap": "/test/std_msgs/float64.data",
    "rosbags-rs/test_bag_sqlite3": "/test/geometry_msgs/wrench_stamped.wrench.force.x",
    "rosbags-rs/test_bag_sqlite3/test_bag_sqlite3.db3": "/test/std_msgs/float64.data",
    "rosbag2/mcap/wbag": "AAA.data",
    "rosbag2/mcap/cdr_test": "/test_topic.float64_value",
    "rosbag2/mcap/cdr_test/cdr_test_0.mcap": "/test_topic.float64_value",
    "rosbag2/sqlite3/cdr_test": "/test_topic.float64_value",
    "rosbag2/sqlite3/cdr_test/cdr_test_0.db3": "/test_topic.float64_value",
    "rosbag2/mcap/talker": "/rosout.stamp.sec",
    "rosbag2/mcap/talker/talker.mcap": "/rosout.stamp.sec",
    "rosbag2/sqlite3/talker": "/rosout.stamp.sec",
    "rosbag2/sqlite3/talker/talker.db3": "/rosout.stamp.sec",
    "panda-comanip/symbol17_rec5.parquet": "Fz",
    "smooth_interaction.parquet": "velocity",
    "stiff_interaction.parquet": "velocity",
}
# Options that let the slow logs (a few Hz) through the analysis too, so that a
# damaged file that still reads is analysed and written, not refused for its rate.
WINDOWS = ("--wide-window", "20", "--narrow-window", "2")


# --------------------------------------------------------------------------- sources


@dataclass(frozen=True)
class Source:
    """One log to mutate: a file, or a ROS 2 bag folder (its files mutated one at a time)."""

    name: str  # relative to its root, for reports and SIGNALS
    path: Path

    @property
    def is_folder(self) -> bool:
        return self.path.is_dir()

    @property
    def signal(self) -> str:
        # a storage file of a bag folder holds the folder's topics
        folder = str(Path(self.name).parent)
        return SIGNALS.get(self.name) or SIGNALS.get(folder) or "/topic.field"

    def targets(self) -> list[Path]:
        """The files a mutation may touch (a folder: its metadata.yaml and storage files)."""
        if not self.is_folder:
            return [self.path]
        return sorted(p for p in self.path.iterdir() if p.is_file())


def sources() -> list[Source]:
    """Every binary log of the real fixtures and the samples (found, not listed by hand)."""
    found = []
    for root in (REALDATA, SAMPLE):
        if not root.is_dir():
            continue
        for path in sorted(root.rglob("*")):
            name = str(path.relative_to(root))
            if "_no-license" in name:
                continue
            if path.is_file() and path.suffix in SUFFIXES:
                found.append(Source(name, path))
            elif path.is_dir() and (path / "metadata.yaml").is_file():
                found.append(Source(name, path))
    return found


# --------------------------------------------------------------------------- length fields


@cache
def length_fields(path: Path) -> tuple[tuple[int, int], ...]:
    """``(offset, width)`` of the length and offset fields of a clean log, by its format.

    The walk follows the record framing of each format (ROS 1 bag records and
    header fields, MCAP records and the first fields of each, the SQLite
    header, the Parquet footer length); mutating these is what makes readers
    allocate what a file says.
    """
    data = path.read_bytes()
    if data.startswith(b"#ROSBAG V2.0\n"):
        return tuple(_bag1_fields(data))
    if data.startswith(b"\x89MCAP0\r\n"):
        return tuple(_mcap_fields(data, 8, len(data) - 8))
    if data.startswith(b"SQLite format 3\x00"):
        return ((16, 2), *((o, 4) for o in range(24, 100, 4)))
    if data.startswith(b"PAR1"):
        return ((len(data) - 8, 4),)
    return ()


@cache
def hot_spans(path: Path) -> tuple[tuple[int, int], ...]:
    """Byte spans whose damage readers decode without a checksum: pandas metadata, type definitions."""
    data = path.read_bytes()
    spans = []
    for marker in (b'{"index_columns"', b"message_definition=", b"MSG: ", b"ros2msg"):
        at = data.find(marker)
        if at >= 0:
            spans.append((at, min(len(data), at + 2048)))
    return tuple(spans)


def _bag1_fields(data: bytes, pos: int = 13, end: int | None = None) -> Iterator[tuple[int, int]]:
    end = len(data) if end is None else end
    while pos + 4 <= end:
        (header_len,) = struct.unpack_from("<I", data, pos)
        yield pos, 4
        fields_end = pos + 4 + header_len
        if fields_end + 4 > end:
            return
        field, op, compression = pos + 4, None, None
        while field + 4 <= fields_end:
            (size,) = struct.unpack_from("<I", data, field)
            yield field, 4
            name, _, value = data[field + 4 : field + 4 + size].partition(b"=")
            value_at = field + 4 + len(name) + 1
            if len(value) in (4, 8):
                yield value_at, len(value)
            op = value[0] if name == b"op" else op
            compression = value if name == b"compression" else compression
            field += 4 + size
        (data_len,) = struct.unpack_from("<I", data, fields_end)
        yield fields_end, 4
        if op == 0x05 and compression == b"none":  # a chunk: its records too
            yield from _bag1_fields(data, fields_end + 4, fields_end + 4 + data_len)
        pos = fields_end + 4 + data_len


def _mcap_fields(data: bytes, pos: int, end: int) -> Iterator[tuple[int, int]]:
    while pos + 9 <= end:
        opcode = data[pos]
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        yield pos + 1, 8
        body = pos + 9
        # the first fields of every record type hold its lengths, counts and offsets
        for off in range(0, min(length, 64), 4):
            yield body + off, 4
            if off % 8 == 0:
                yield body + off, 8
        if opcode == 0x06:  # chunk: start, end, uncompressed size, crc, compression, records
            (clen,) = struct.unpack_from("<I", data, body + 28)
            records = body + 32 + clen + 8
            if data[body + 32 : body + 32 + clen] == b"":
                yield from _mcap_fields(data, records, body + length)
        pos = body + length


# --------------------------------------------------------------------------- mutations

HOSTILE_U32 = (0, 1, 0x7FFFFFFF, 0xFFFFFFFF, 0x80000000)
HOSTILE_U64 = (0, 0x7FFFFFFFFFFFFFFF, 0xFFFFFFFFFFFFFFFF, 0x8000000000000000, 1 << 40)
HOSTILE_U16 = (0, 1, 0xFFFF)


def mutate_bytes(
    data: bytes,
    fields: tuple[tuple[int, int], ...],
    spans: tuple[tuple[int, int], ...],
    rng: random.Random,
) -> tuple[bytes, str]:
    """One mutation of ``data``: ``(mutated bytes, what was done)``.

    ``fields`` are its length fields (see :func:`length_fields`), ``spans`` the
    parts decoded without a checksum (see :func:`hot_spans`).
    """
    n = len(data)
    kind = rng.choice(("cut", "cut", "flip", "length", "length", "length", "zero"))
    if kind == "length" and not fields:
        kind = "flip"
    if kind == "cut":
        at = rng.choice(
            (rng.randrange(n), rng.randrange(min(n, 4096)), n - rng.randrange(1, min(n, 64)))
        )
        return data[:at], f"cut at {at} of {n}"
    out = bytearray(data)
    if kind == "flip":
        spots = [rng.randrange(n) for _ in range(rng.randint(1, 8))]
        if fields and rng.random() < 0.4:  # near the framing, where readers look first
            spots = [min(n - 1, fields[rng.randrange(len(fields))][0] + rng.randrange(16))]
        elif spans and rng.random() < 0.5:
            start, end = spans[rng.randrange(len(spans))]
            spots = [rng.randrange(start, end) for _ in range(rng.randint(1, 3))]
        for at in spots:
            out[at] ^= rng.randrange(1, 256)
        return bytes(out), f"flipped bytes at {spots}"
    if kind == "zero":
        at = rng.randrange(n)
        size = rng.choice((1, 8, 64, 512, 4096))
        out[at : at + size] = bytes(len(out[at : at + size]))
        return bytes(out), f"zeroed {size} bytes at {at}"
    at, width = fields[rng.randrange(len(fields))]
    pool = {2: HOSTILE_U16, 4: HOSTILE_U32, 8: HOSTILE_U64}[width]
    value = rng.choice((*pool, n, n + 1, n // 2))
    value %= 1 << (8 * width)
    order = "little" if rng.random() < 0.85 else "big"  # SQLite is big-endian
    out[at : at + width] = value.to_bytes(width, order)
    return bytes(out), f"u{8 * width} at {at} := {value:#x} ({order})"


_YAML_VALUES = (
    "abc",
    "-1",
    "1.5",
    "1e400",
    "99999999999999999999999999",
    "[1, 2]",
    "{a: 1}",
    "~",
    "true",
    "''",
    "!!binary AAAA",
    "*undefined",
    "'\\xff'",
    "[[[[[[[[[[]]]]]]]]]]",
)


def mutate_yaml(text: bytes, rng: random.Random) -> tuple[bytes, str]:
    """One mutation of a metadata.yaml: a value of the wrong type, a lost line, a cut, bad bytes."""
    lines = text.split(b"\n")
    kind = rng.choice(("value", "value", "value", "drop", "cut", "bytes"))
    if kind == "value":
        keyed = [i for i, line in enumerate(lines) if re.match(rb"\s*-?\s*[\w]+:", line)]
        i = rng.choice(keyed)
        key = re.match(rb"(\s*-?\s*[\w]+:)", lines[i]).group(1)
        value = rng.choice(_YAML_VALUES)
        lines[i] = key + b" " + value.encode()
        return b"\n".join(lines), f"line {i + 1}: {lines[i].decode(errors='replace').strip()}"
    if kind == "drop":
        i = rng.randrange(len(lines))
        del lines[i]
        return b"\n".join(lines), f"deleted line {i + 1}"
    if kind == "cut":
        at = rng.randrange(len(text))
        return text[:at], f"cut at {at} of {len(text)}"
    out = bytearray(text)
    at = rng.randrange(len(out))
    out[at] = rng.choice((0x00, 0xFF, 0xC3, 0x09, 0x3A))
    return bytes(out), f"byte {at} := {out[at]:#x}"


@dataclass(frozen=True)
class Case:
    """One mutated log: where it is, what was done, and the signal to ask for."""

    source: Source
    path: Path
    what: str


def mutated(source: Source, rng: random.Random, where: Path) -> Case:
    """A copy of ``source`` under ``where`` with one of its files mutated."""
    where.mkdir(parents=True)
    if source.is_folder:
        root = where / source.path.name
        shutil.copytree(source.path, root)
        for copied in root.iterdir():
            copied.chmod(0o644)
        target = rng.choice(source.targets())
        inside = root / target.name
    else:
        root = inside = where / source.path.name
        target = source.path
    data = target.read_bytes()
    if target.name == "metadata.yaml":
        new, what = mutate_yaml(data, rng)
    else:
        new, what = mutate_bytes(data, length_fields(target), hot_spans(target), rng)
    inside.write_bytes(new)
    return Case(source, root, f"{source.name}: {target.name} {what}")


def commands(case: Case, out: Path) -> list[list[object]]:
    """The runs of one case: analyze (writing into ``out``) and topics."""
    signal = case.source.signal
    analyze = ["analyze", case.path, "--signal", signal, "-o", out / "t.csv"]
    if not case.path.suffix == ".parquet":
        analyze += WINDOWS
    return [analyze, ["topics", case.path]]


# --------------------------------------------------------------------------- the fuzz test


GROUPS = ("ros1", "ros2-folders", "mcap", "db3-parquet")


def _group(source: Source) -> str:
    if source.is_folder:
        return "ros2-folders"
    return {".bag": "ros1", ".mcap": "mcap"}.get(source.path.suffix, "db3-parquet")


def json_mcap(folder: Path) -> Source:
    """An MCAP of JSON messages (no real log has one), decoded by ``mcap``, not rosbags."""
    from bag_helpers import write_json_mcap

    records = [
        ("/json", 1_700_000_000 * 10**9 + k * 2_000_000, _json_message(k)) for k in range(300)
    ]
    folder.mkdir(parents=True, exist_ok=True)
    path = write_json_mcap(folder / "json.mcap", records)
    SIGNALS["made/json.mcap"] = "/json.force.x"
    return Source("made/json.mcap", path)


def _json_message(k: int) -> dict:
    ns = 1_700_000_000 * 10**9 + k * 2_000_000
    stamp = {"sec": ns // 10**9, "nanosec": ns % 10**9}
    return {"header": {"stamp": stamp}, "force": {"x": float(k % 7), "y": -1.5}}


@pytest.fixture(scope="module")
def made(tmp_path_factory) -> list[Source]:
    """Logs written here with the real writers, for the encodings the real logs lack."""
    return [json_mcap(tmp_path_factory.mktemp("made"))]


@pytest.mark.parametrize("group", GROUPS)
def test_mutated_logs_keep_the_promise(hostile, tmp_path, group, made):
    """Every log of ``group``, mutated once a round: one round in CI, 25 with VIBTOOL_FUZZ=long."""
    chosen = [s for s in sources() + made if _group(s) == group]
    if not chosen:
        pytest.skip("no logs of this kind in the fixtures")
    rounds = fuzz_budget(ci=1, long=25)
    rng = random.Random(f"{SEED}-{group}")
    failures, runs = [], 0
    for i in range(rounds * len(chosen)):
        case = mutated(chosen[i % len(chosen)], rng, tmp_path / f"c{i}")
        for args in commands(case, tmp_path / f"o{i}"):
            out = tmp_path / f"o{i}"
            out.mkdir(exist_ok=True)
            outcome = hostile.run(args)
            runs += 1
            found = problems(outcome, out if args[0] == "analyze" else None)
            if found:
                failures.append(f"{case.what}\n{describe(outcome, found)}")
            shutil.rmtree(out)
        shutil.rmtree(tmp_path / f"c{i}")
    shown = "\n".join(failures[:10])
    assert not failures, f"{len(failures)} of {runs} runs broke the promise:\n{shown}"


# --------------------------------------------------------------------------- issue 13's examples


def _bag_folder(tmp_path: Path, relative: str) -> Path:
    """A writable copy of a real ROS 2 bag folder."""
    source = realdata(relative)
    copy = tmp_path / source.name
    shutil.copytree(source, copy)
    for file in copy.iterdir():
        file.chmod(0o644)
    return copy


def _real(relative: str) -> Path:
    return realdata(relative)


def _error(outcome) -> str:
    """The one Error line of a run that failed as promised."""
    assert outcome.returncode == 2, outcome.stderr
    (line,) = [x for x in outcome.stderr.decode().splitlines() if x.startswith("Error: ")]
    return line


def _refused(hostile, tmp_path: Path, command: str, log: Path, signal: str) -> str:
    """Run ``command`` (``analyze`` writing into a folder, or ``topics``) on ``log``; its Error line."""
    out = tmp_path / "out"
    out.mkdir()
    args: list[object] = [command, log]
    if command == "analyze":
        args += ["--signal", signal, "-o", out / "t.csv"]
    outcome = hostile.run(args)
    assert problems(outcome, out) == []
    return _error(outcome)


@pytest.mark.parametrize("command", ["analyze", "topics"])
def test_metadata_message_count_that_is_not_an_integer(hostile, tmp_path, command):
    bag = _bag_folder(tmp_path, "rosbag2/sqlite3/cdr_test")
    meta = bag / "metadata.yaml"
    # a topic's count sits at 6 spaces of indent (the bag's total, at 2, is read by nothing)
    count = r"(?m)^      message_count: \d+$"
    meta.write_text(re.sub(count, "      message_count: abc", meta.read_text(), count=1))
    line = _refused(hostile, tmp_path, command, bag, "/test_topic.float64_value")
    assert "metadata.yaml" in line and "message count of topic" in line
    assert "'abc', not an integer" in line


def test_metadata_yaml_is_loaded_safely(hostile, tmp_path):
    bag = _bag_folder(tmp_path, "rosbag2/sqlite3/cdr_test")
    meta = bag / "metadata.yaml"
    planted = tmp_path / "planted"
    meta.write_text(
        meta.read_text().replace(
            "custom_data: ~", f"custom_data: !!python/object/apply:os.system ['touch {planted}']"
        )
    )
    outcome = hostile.run(["topics", bag])
    assert problems(outcome) == []
    assert "not valid YAML" in _error(outcome)
    assert not planted.exists()


@pytest.mark.parametrize(
    ("value", "needle"),
    [
        ("9" * 5000, "not valid YAML: rewrite it"),
        ("2021-13-45", "not valid YAML: rewrite it"),
        ("'a: 2021-13-45'", "metadata.yaml is damaged: fix it"),
    ],
)
def test_metadata_yaml_values_its_constructors_refuse(hostile, tmp_path, value, needle):
    """Found by fuzzing: ruamel's constructors raise ValueError (Python's 4300-digit limit,
    a date that is no date), once a traceback in analyze and topics."""
    bag = _bag_folder(tmp_path, "rosbag2/sqlite3/cdr_test")
    meta = bag / "metadata.yaml"
    text = meta.read_text()
    if value.startswith("'"):  # inside the YAML string the QoS profiles are
        text = re.sub(r"offered_qos_profiles: .*", f"offered_qos_profiles: {value}", text, count=1)
    else:
        text = re.sub(r"message_count: \d+", f"message_count: {value}", text, count=1)
    meta.write_text(text)
    for command in ("topics", "analyze"):
        (tmp_path / command).mkdir()
        line = _refused(hostile, tmp_path / command, command, bag, "/test_topic.float64_value")
        assert needle in line and "metadata.yaml" in line and len(line) < 400, line
        why = "an integer of more than 4300 digits" if value[0] == "9" else "month must be in 1..12"
        assert why in line, line


def _set(data: bytes, offset: int, fmt: str, value: int) -> bytes:
    out = bytearray(data)
    struct.pack_into(fmt, out, offset, value)
    return bytes(out)


def _first_chunk(data: bytes) -> int:
    """The offset of the first Chunk record of an MCAP file."""
    pos = 8
    while data[pos] != 0x06:
        pos += 9 + struct.unpack_from("<Q", data, pos + 1)[0]
    return pos


@pytest.mark.parametrize("command", ["analyze", "topics"])
def test_mcap_chunk_with_an_absurd_uncompressed_size(hostile, tmp_path, command):
    """The zstd frames say their own size, so the chunk still reads (the fast path, which
    decompresses by the chunk's size, declines it): the values are the intact file's."""
    source = _real("evo/nav2_turtlebot.mcap")  # zstd chunks
    data = source.read_bytes()
    path = tmp_path / "absurd.mcap"
    path.write_bytes(_set(data, _first_chunk(data) + 9 + 16, "<Q", 2**64 - 1))
    runs = {}
    for log in (source, path):
        out = tmp_path / log.stem
        out.mkdir()
        args = [command, log] + (
            ["--signal", "/odom.twist.twist.linear.x", "-o", out / "t.csv", *WINDOWS]
            if command == "analyze"
            else []
        )
        outcome = hostile.run(args)
        assert problems(outcome, out) == [] and outcome.returncode == 0, outcome.stderr
        runs[log] = (out / "t.csv").read_bytes() if command == "analyze" else outcome.stdout
    assert runs[path] == runs[source].replace(
        bytes(str(source), "utf-8"), bytes(str(path), "utf-8")
    )


def test_fast_cdr_path_declines_a_chunk_it_cannot_decompress(tmp_path):
    # below the framing check: the fast path itself declines (the caller then reports)

    from vibtool.readers.messages._fastcdr import fast_fields
    from vibtool.readers.messages.files import keep_open
    from vibtool.readers.messages.rosbag import open_rosbags

    source = _real("evo/nav2_turtlebot.mcap")
    data = source.read_bytes()
    path = tmp_path / "absurd.mcap"
    path.write_bytes(_set(data, _first_chunk(data) + 9 + 16, "<Q", 2**64 - 1))
    msgtype, steps = "nav_msgs/msg/Odometry", [("twist", "twist", "linear", "x")]
    for log, read in ((source, True), (path, False)):
        with keep_open(), open_rosbags(log, str(log), None) as reader:
            got = fast_fields(reader, "/odom", msgtype, steps, reader.typestore)
        assert (got[0] is not None) == read


def _damaged_pandas_metadata(tmp_path: Path, damage: str) -> Path:
    import pyarrow.parquet as pq

    table = pq.read_table(SAMPLE / "stiff_interaction.parquet")
    meta = table.schema.metadata[b"pandas"]
    if damage == "cut":
        meta = meta[: len(meta) // 2]  # not JSON
    elif damage == "bytes":
        meta = meta.replace(b'"columns"', b'"col\xffmns"')  # not UTF-8
    else:
        meta = meta.replace(b'"columns": [', b'"columns": [5, ')  # JSON, not pandas' layout
    path = tmp_path / f"{damage}.parquet"
    pq.write_table(table.replace_schema_metadata({b"pandas": meta}), path)
    return path


@pytest.mark.parametrize("damage", ["cut", "bytes", "layout"])
def test_parquet_with_damaged_pandas_metadata(hostile, tmp_path, damage):
    path = _damaged_pandas_metadata(tmp_path, damage)
    out = tmp_path / "out"
    out.mkdir()
    outcome = hostile.run(["analyze", path, "--signal", "velocity", "-o", out / "t.csv"])
    assert problems(outcome, out) == []
    # the columns are intact: read as stored, with a warning naming what was left out
    assert outcome.returncode == 0, outcome.stderr
    assert b"Warning:" in outcome.stderr and b"pandas metadata" in outcome.stderr
    assert (out / "t.csv").stat().st_size > 0
    listed = hostile.run(["topics", path])
    assert listed.returncode == 0 and b"velocity" in listed.stdout


def test_a_small_parquet_file_of_too_many_rows_is_refused_before_reading(hostile, tmp_path):
    # 30 M rows of zeros: a few hundred KB of file, gigabytes once decoded; the harness
    # allows 2 GiB more than its worker has, so reading them would fail (or, without a
    # limit, be killed) instead of saying why
    import numpy as np
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = tmp_path / "zeros.parquet"
    zeros = pa.array(np.zeros(1_000_000))
    block = pa.table({"time": zeros, "velocity": zeros})
    with pq.ParquetWriter(path, block.schema, compression="zstd") as writer:
        for _ in range(30):
            writer.write_table(block)
    assert path.stat().st_size < 4_000_000
    out = tmp_path / "out"
    out.mkdir()
    for args in (["analyze", path, "--signal", "velocity", "-o", out / "t.csv"], ["topics", path]):
        outcome = hostile.run(args)
        assert problems(outcome, out) == [] and outcome.returncode == 2, outcome.stderr
        line = outcome.stderr.decode().strip()
        assert "holds 30,000,000 rows of 2 column(s)" in line and "more than the" in line


def test_ros1_bag_with_a_damaged_header_says_what_it_declares(hostile, tmp_path):
    source = _real("evo/tf_example.bag")
    data = source.read_bytes()
    path = tmp_path / "header.bag"
    path.write_bytes(_set(data, 13, "<I", 0xFFFFFF00))  # the bag header record's length
    outcome = hostile.run(["topics", path])
    assert problems(outcome) == []
    line = _error(outcome)
    assert "MemoryError" not in line
    assert f"{0xFFFFFF00} bytes" in line and f"of its {len(data)}" in line
    at = data.index(b"index_pos=") + len(b"index_pos=")
    path.write_bytes(_set(data, at, "<Q", 2**62))
    line = _error(hostile.run(["topics", path]))
    assert f"at byte {2**62}" in line and f"{len(data)} bytes" in line


@pytest.mark.parametrize(
    ("relative", "kind"),
    [
        ("evo/tf_example.bag", "ROS 1 bag"),
        ("evo/tf_example/tf_example.db3", "ROS 2 bag"),
        ("panda-comanip/symbol17_rec5.parquet", "Parquet"),
    ],
)
@pytest.mark.parametrize("size", [4, 12])
def test_a_few_bytes_of_a_binary_log_are_not_read_as_text(hostile, tmp_path, relative, kind, size):
    source = _real(relative)
    head = source.read_bytes()[:size]
    for name in (source.name, "no_suffix"):
        path = tmp_path / name
        path.write_bytes(head)
        for args in (["topics", path], ["analyze", path, "--signal", "x"]):
            outcome = hostile.run(args)
            assert problems(outcome) == []
            line = _error(outcome)
            assert f"detected as {kind}" in line and "truncated" in line, line
    piped = hostile.run(["analyze", "-", "--signal", "x"], stdin=head)
    line = _error(piped)
    assert "comment lines" not in line and "no data rows" not in line
    assert "standard input" in line or "truncated" in line, line


def test_listings_in_messages_fit_a_terminal(hostile):
    log = _real("rosbags-rs/test_bag_mcap/test_bag_mcap.mcap")  # 94 topics of common types
    for signal in ("/nope", "/test/sensor_msgs/imu"):
        outcome = hostile.run(["analyze", log, "--signal", signal])
        assert problems(outcome) == []
        assert "more)" in _error(outcome)


def test_a_topic_name_no_ros_log_has_is_refused_in_a_line(hostile, tmp_path):
    import sqlite3

    path = tmp_path / "long.db3"
    shutil.copyfile(_real("rosbag2/sqlite3/cdr_test/cdr_test_0.db3"), path)
    path.chmod(0o644)
    with sqlite3.connect(path) as db:
        db.execute("UPDATE topics SET name = ? WHERE name = '/test_topic'", ("/x" * 5000,))
    outcome = hostile.run(["topics", path])
    assert problems(outcome) == []  # one line that fits a terminal
    assert "not a name of at most 1024 characters" in _error(outcome)


@pytest.mark.parametrize(
    ("definition", "analyzed"),
    [
        ("float64 x\nfoo/Rec[] inner\n", "cannot decode message 1 of type foo/msg/Rec"),
        (
            "float64 x\nfoo/Other y\n" + "=" * 80 + "\nMSG: foo/Other\nfoo/Rec[3] back\n",
            "cannot decode message 1 of type foo/msg/Rec",
        ),
        ("float64 x\nfoo/Rec inner\n", "message type foo/msg/Rec holds itself"),
    ],
)
def test_a_message_type_that_holds_itself_is_refused(hostile, tmp_path, definition, analyzed):
    """Found by fuzzing (``string`` made ``Header`` in a schema): rosbags recursed without
    end building the type's deserializer, a RecursionError traceback. Now a listing shows
    what the type says and reading it is one Error line."""
    from mcap.writer import Writer

    path = tmp_path / "rec.mcap"
    with path.open("wb") as handle:
        writer = Writer(handle)
        writer.start(profile="ros2")
        schema = writer.register_schema(
            name="foo/msg/Rec", encoding="ros2msg", data=definition.encode()
        )
        channel = writer.register_channel(topic="/rec", message_encoding="cdr", schema_id=schema)
        for k in range(50):
            data = b"\x00\x01\x00\x00" + struct.pack("<dI", k * 0.1, 0)
            writer.add_message(channel_id=channel, log_time=k, publish_time=k, data=data)
        writer.finish()
    listed = hostile.run(["topics", path])
    assert problems(listed) == [] and listed.returncode == 0, listed.stderr
    (tmp_path / "analyze").mkdir()
    line = _refused(hostile, tmp_path / "analyze", "analyze", path, "/rec.x")
    assert analyzed in line, line


def test_a_real_schema_made_to_hold_itself_is_read_with_the_distribution_type(hostile, tmp_path):
    data = _real("evo/nav2_turtlebot.mcap").read_bytes()
    path = tmp_path / "header.mcap"
    path.write_bytes(data.replace(b"string frame_id", b"Header frame_id"))  # same length
    fallback = "decoded them with the humble definition instead (--ros-distro)"
    listed = hostile.run(["topics", path])
    assert problems(listed) == [] and listed.returncode == 0, listed.stderr
    assert fallback in listed.stderr.decode()
    analyzed = hostile.run(["analyze", path, "--signal", "/odom.twist.twist.linear.x"])
    assert problems(analyzed) == []
    assert "the log is sampled at 27.78 Hz" in _error(analyzed)  # read: too slow to tune


def test_parquet_columns_pandas_would_stumble_on(hostile, tmp_path):
    """Found by fuzzing: a binary column (strings not marked UTF-8) holding bytes that are not
    UTF-8 was a UnicodeDecodeError traceback, and a name twice an AttributeError one. Binary
    columns read as text, and repeated names as pandas' CSV reader makes them (``v.1``)."""
    import numpy as np
    import pyarrow as pa
    import pyarrow.parquet as pq

    t = np.arange(600) / 500.0
    v = 0.01 * np.sin(2 * np.pi * 3 * t)
    path = tmp_path / "odd.parquet"
    columns = [pa.array(t), pa.array(v), pa.array(2 * v), pa.array([b"\x00\xff"] * 600)]
    columns.append(pa.array([repr(float(x)).encode() for x in v], pa.binary()))  # numbers as bytes
    names = ["time", "velocity", "velocity", "blob", "text_velocity"]
    pq.write_table(pa.Table.from_arrays(columns, names=names), path)
    listed = hostile.run(["topics", path])
    assert problems(listed) == [] and listed.returncode == 0, listed.stderr
    shown = [c["name"] for c in json.loads(listed.stdout)["columns"]]
    assert shown == ["time", "velocity", "velocity.1", "blob", "text_velocity"]
    timelines = {}
    for signal in ("velocity", "velocity.1", "text_velocity"):
        out = tmp_path / signal
        out.mkdir()
        outcome = hostile.run(["analyze", path, "--signal", signal, "-o", out / "t.csv"])
        assert problems(outcome, out) == [] and outcome.returncode == 0, outcome.stderr
        timelines[signal] = np.genfromtxt(out / "t.csv", delimiter=",", names=True)
    assert np.array_equal(timelines["velocity"]["value"], v)
    assert np.array_equal(timelines["velocity.1"]["value"], 2 * v)
    assert np.array_equal(timelines["text_velocity"]["value"], v)
    line = _refused(hostile, tmp_path, "analyze", path, "blob")
    assert "column 'blob' holds text such as '\\x00\ufffd', not numbers" in line, line


def test_parquet_text_cells_longer_than_a_log_cell_are_left_out(hostile, tmp_path):
    """Found by fuzzing: 50 KB of Parquet holding 300 MB of repeated text took 1.6 GB (pandas
    copies it cell by cell to look for numbers). Such a column (an image, a blob) cannot be
    a signal: it is left out with a warning, and the log is read."""
    import pandas as pd

    t = np.arange(600) / 500.0
    frame = pd.DataFrame({"time": t, "velocity": 0.01 * np.sin(20 * t)})
    frame["image"] = [b"\x00" * 70_000] * len(t)
    frame["note"] = ["x" * 100_000] * len(t)
    path = tmp_path / "blobs.parquet"
    frame.to_parquet(path)
    assert path.stat().st_size < 200_000  # 102 MB of cells
    listed = hostile.run(["topics", path])
    assert problems(listed) == [] and listed.returncode == 0, listed.stderr
    assert [c["name"] for c in json.loads(listed.stdout)["columns"]] == ["time", "velocity"]
    said = listed.stderr.decode()
    assert "left out the column(s) 'image' (70000 bytes), 'note' (100000 bytes)" in said, said
    out = tmp_path / "out"
    out.mkdir()
    outcome = hostile.run(["analyze", path, "--signal", "velocity", "-o", out / "t.csv"])
    assert problems(outcome, out) == [] and outcome.returncode == 0, outcome.stderr
    rows = np.genfromtxt(out / "t.csv", delimiter=",", names=True)
    assert np.array_equal(rows["value"], frame["velocity"].to_numpy())


def test_parquet_fixed_size_binary_columns_are_read_as_the_others(hostile, tmp_path):
    """Found in review: a fixed-size binary column skipped the long-cell check (70 KB cells,
    1 GB to read a 25 KB file) and was copied cell by cell; a short one is text as any."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    t = np.arange(600) / 500.0
    v = 0.01 * np.sin(20 * t)
    columns = [pa.array(t), pa.array(v), pa.array([b"\x00" * 70_000] * 600, pa.binary(70_000))]
    columns.append(pa.array([b"ok"] * 600, pa.binary(2)))
    path = tmp_path / "fixed.parquet"
    table = pa.Table.from_arrays(columns, names=["time", "velocity", "image", "tag"])
    pq.write_table(table, path, compression="zstd")
    listed = hostile.run(["topics", path])
    assert problems(listed) == [] and listed.returncode == 0, listed.stderr
    names = [c["name"] for c in json.loads(listed.stdout)["columns"]]
    assert names == ["time", "velocity", "tag"]
    assert "left out the column(s) 'image' (70000 bytes)" in listed.stderr.decode()
    line = _refused(hostile, tmp_path, "analyze", path, "tag")
    assert "column 'tag' holds text such as 'ok', not numbers" in line, line
