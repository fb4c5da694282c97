"""The stream reader (``analyze --stream``) reads CSV exactly as the offline reader does.

For every input the offline reader accepts, :class:`CsvStream` must give the same
``(t, y)`` samples bit for bit, whatever the chunking of its input; for every
input offline rejects, the same kind of error about the same row. Each test
builds the CSV bytes, reads them offline with ``read_signal`` and as a stream,
and compares.
"""

from __future__ import annotations

import os
import re
import tempfile
import threading
import time
import warnings
from pathlib import Path
from unittest import mock

import numpy as np
import pandas as pd
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from vibtool.errors import DataError, InputError, VibtoolError
from vibtool.readers import read_signal
from vibtool.readers.tabular import text as line_input
from vibtool.readers.tabular.csv import WARMUP_ROWS, CsvStream
from vibtool.readers.tabular.text import head, read_dialect
from vibtool.series.request import SignalRequest

ROWS = re.compile(r"\brow (\d+)")


def detect_delimiter(text: str) -> str | None:
    """The delimiter read from the header of ``text`` and the lines after it."""
    _, header, after = head(text)
    return read_dialect(header, after).delimiter


# --------------------------------------------------------------------------- helpers


def shown(exc: VibtoolError) -> str:
    """The message of ``exc`` as the command line shows it: arguments spelled as flags."""
    return exc.spelled(lambda name: "--" + name.replace("_", "-"))


def read_offline(path: Path, request: SignalRequest):
    """``("ok", t, y, notes)`` or ``("error", class, message)`` (see :func:`shown`)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            signal = read_signal(path, request)
        except VibtoolError as exc:
            return "error", type(exc), shown(exc)
    return "ok", signal.time, signal.value, list(signal.notes)


def read_stream(path: Path, request: SignalRequest, block: int | None = None):
    """As :func:`read_offline`, through :class:`CsvStream` with reads of ``block`` bytes."""
    patch = mock.patch.object(line_input, "BLOCK_BYTES", block or line_input.BLOCK_BYTES)
    with patch, open(path, "rb") as raw:
        try:
            stream = CsvStream(raw, request, source=str(path))
            parts = list(stream.chunks())
        except VibtoolError as exc:
            return "error", type(exc), shown(exc)
    t = np.concatenate([p[0] for p in parts]) if parts else np.empty(0)
    y = np.concatenate([p[1] for p in parts]) if parts else np.empty(0)
    return "ok", t, y, list(stream.notes)


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    a, b = np.ascontiguousarray(a, np.float64), np.ascontiguousarray(b, np.float64)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


def assert_agree(path: Path, request: SignalRequest, block: int | None = None, notes=True):
    """Offline and stream give the same samples (or the same error); return offline's."""
    off = read_offline(path, request)
    on = read_stream(path, request, block)
    if off[0] == "ok":
        assert on[0] == "ok", f"offline read it, the stream says: {on[2]}"
        assert same_bits(off[1], on[1]), "times differ"
        assert same_bits(off[2], on[2]), "values differ"
        if notes:
            assert off[3] == on[3]
    else:
        assert on[0] == "error", f"offline says {off[2]!r}, the stream read it"
        assert on[1] is off[1], (off[2], on[2])
        assert ROWS.findall(on[2]) == ROWS.findall(off[2]), (off[2], on[2])
        assert "np.float64" not in on[2]
    return off


def write(tmp_path: Path, data: str | bytes, name: str = "log.csv") -> Path:
    path = tmp_path / name
    path.write_bytes(data.encode() if isinstance(data, str) else data)
    return path


def lines(n: int, start: float = 0.0, step: float = 0.002, fmt=repr, sep=",") -> str:
    return "".join(f"{fmt(start + k * step)}{sep}{fmt(0.01 * ((k * 7) % 11))}\n" for k in range(n))


BLOCKS = [None, 1, 7, 64, 1000]
Y = SignalRequest(signal="y")


# --------------------------------------------------------------------------- 1. time unit


def test_relative_integer_nanoseconds_in_a_file(tmp_path):
    text = "stamp,y\n" + "".join(f"{k * 2_000_000},{k % 5}\n" for k in range(600))
    path = write(tmp_path, text)
    for block in BLOCKS:
        off = assert_agree(path, SignalRequest(), block)
    assert off[1][1] == 0.002 and any("nanoseconds" in n for n in off[3])


def test_short_stream_decides_on_all_its_rows(tmp_path):
    """Fewer rows than the warm-up: decided at the end, as offline on those rows."""
    text = "stamp,y\n" + "".join(f"{k * 2_000_000},{k % 5}\n" for k in range(40))
    assert_agree(write(tmp_path, text), SignalRequest(), block=1)


def test_unit_decided_on_the_first_warmup_rows_only(tmp_path):
    """Whole numbers: the first WARMUP_ROWS rows decide, then the unit is kept."""
    text = "time,y\n" + "".join(f"{k},{k % 3}\n" for k in range(WARMUP_ROWS + 50))
    _, t, _, notes = read_stream(write(tmp_path, text), SignalRequest(), block=5)
    assert t[-1] == WARMUP_ROWS + 49 and any("read as seconds" in n for n in notes)


def test_fractional_seconds_need_no_warmup():
    """Plain float seconds are decided from the first rows: output need not wait."""
    read_fd, write_fd = os.pipe()
    got = threading.Event()
    with os.fdopen(read_fd, "rb") as raw:
        os.write(write_fd, b"time,y\n0.0,1.0\n0.002,2.0\n")
        stream = CsvStream(raw, Y)
        chunks = stream.chunks()

        def close_later():
            got.wait(30)
            os.close(write_fd)

        closer = threading.Thread(target=close_later)
        closer.start()
        t, y = next(chunks)
        got.set()
        closer.join()
        assert t.tolist() == [0.0, 0.002] and y.tolist() == [1.0, 2.0]
        assert list(chunks) == []


def test_pipe_one_line_at_a_time_reads_relative_nanoseconds(tmp_path):
    """``tail -f``: every read returns one row; the unit must still be nanoseconds."""
    rows = ["stamp,y\n"] + [f"{k * 1_000_000},{(k % 9) * 0.1!r}\n" for k in range(400)]
    path = write(tmp_path, "".join(rows))
    read_fd, write_fd = os.pipe()

    def writer():
        for row in rows:
            os.write(write_fd, row.encode())
            time.sleep(0.0005)
        os.close(write_fd)

    thread = threading.Thread(target=writer)
    thread.start()
    reads = []
    with os.fdopen(read_fd, "rb") as raw:
        stream = CsvStream(raw, SignalRequest())
        for t, y in stream.chunks():
            reads.append((t, y))
    thread.join()
    t = np.concatenate([r[0] for r in reads])
    y = np.concatenate([r[1] for r in reads])
    off = read_offline(path, SignalRequest())
    assert any("nanoseconds" in n for n in stream.notes), stream.notes
    assert same_bits(t, off[1]) and same_bits(y, off[2])
    assert t[1] == 0.001 and len(reads) > 2


# --------------------------------------------------------------------------- 2. dialects


DIALECTS = {
    "trailing delimiter": "t,y,\n" + lines(300).replace("\n", ",\n"),
    "comma in quoted header": '"time","vel, m/s"\n' + lines(300),
    "quoted values": '"time","y"\n'
    + "".join(f'"{k * 0.002!r}","{k % 4 * 0.5!r}"\n' for k in range(300)),
    "decimal commas after semicolons": "t;y\n" + lines(300, sep=";").replace(".", ","),
    "semicolons and a comma in the header": "time;vel, m/s\n" + lines(300, sep=";"),
    "bom and crlf": "\ufefftime,y\r\n" + lines(300).replace("\n", "\r\n"),
    "tabs": "time\ty\n" + lines(300, sep="\t"),
    "pipes": "time|y\n" + lines(300, sep="|"),
    "whitespace": "time   y\n" + lines(300, sep="   "),
    "spaces around cells": " time ,  y \n" + lines(300, sep=" ,  "),
    "blank lines": "t,y\n\n" + lines(150) + "\n   \n" + lines(150, start=1.0),
    "headerless": lines(300),
    "text column": "time,label,y\n"
    + "".join(f"{k * 0.002!r},{'ab'[k % 2]},{k % 3}\n" for k in range(300)),
    "integer seconds": "time,y\n" + "".join(f"{k},{k % 3}\n" for k in range(300)),
    "integer epoch nanoseconds": "%time,y\n"
    + "".join(f"{1_700_000_000_000_000_000 + k * 1_000_003},{k % 3}\n" for k in range(300)),
    "iso datetimes": "timestamp,y\n"
    + "".join(f"2024-03-01T12:00:{k // 100:02d}.{k % 100:02d}0Z,{k % 3}\n" for k in range(300)),
    "long decimals": "t,y\n" + "".join(f"{k * 0.002:.20f},{np.sin(k):.25e}\n" for k in range(300)),
}


@pytest.mark.parametrize("block", BLOCKS)
@pytest.mark.parametrize("case", sorted(DIALECTS))
def test_dialects_read_alike(tmp_path, case, block):
    request = (
        SignalRequest(time="1", signal="2")
        if case == "headerless"
        else SignalRequest(signal="y" if "y" in DIALECTS[case].split("\n")[0] else None)
    )
    off = assert_agree(write(tmp_path, DIALECTS[case]), request, block)
    assert off[0] == "ok", off[2]
    assert off[1].size >= 300


def test_dialect_details():
    assert read_dialect('"time","vel, m/s"').names == ("time", "vel, m/s")
    assert read_dialect("t,y,").names == ("t", "y", "Unnamed: 2")
    assert read_dialect("a,a,b").names == ("a", "a.1", "b")
    assert read_dialect("\ufefftime,y\r\n").names == ("time", "y")
    assert read_dialect("0.5;1.5").headerless
    assert read_dialect("time;vel, m/s", ["0.0;1.5", "0.1;2.5"]).delimiter == ";"
    assert detect_delimiter("# a, b; c\n# x\nt\ty\n0\t1\n") == "\t"


@pytest.mark.parametrize("block", [None, 3])
@pytest.mark.parametrize(
    ("where", "row"), [(1, 1), (2, 2), (200, 200), (WARMUP_ROWS + 1, WARMUP_ROWS + 1)]
)
def test_row_with_an_extra_field_is_an_error_naming_it(tmp_path, where, row, block):
    body = lines(400).splitlines()
    body[where - 1] += ",9"
    path = write(tmp_path, "t,y\n" + "\n".join(body) + "\n")
    off = assert_agree(path, Y, block)
    assert off[0] == "error" and off[1] is InputError and f"row {row} has 3 fields" in off[2]


@pytest.mark.parametrize("nan", ["error", "drop"])
def test_short_row_is_a_missing_value(tmp_path, nan):
    body = lines(400).splitlines()
    body[299] = body[299].split(",")[0]
    off = assert_agree(
        write(tmp_path, "t,y\n" + "\n".join(body) + "\n"),
        SignalRequest(signal="y", nan=nan),
        block=64,
    )
    if nan == "error":
        assert "row 300" in off[2] and "--nan drop" in off[2]
    else:
        assert off[2].size == 399


# --------------------------------------------------------------------------- 3. comments


@pytest.mark.parametrize("block", [None, 5])
def test_leading_comment_lines_are_skipped(tmp_path, block):
    text = "# logged by x\n#   rate: 500 Hz\n\n  # indented\ntime,y\n" + lines(300)
    off = assert_agree(write(tmp_path, text), Y, block)
    assert off[0] == "ok" and off[1].size == 300


def test_only_comments(tmp_path):
    off = assert_agree(write(tmp_path, "# nothing\n# here\n"), Y)
    assert off[1] is InputError and "comment" in off[2]


# --------------------------------------------------------------------------- 4. bad times


def with_bad_time(tmp_path, row: int, cell: str) -> Path:
    body = lines(600).splitlines()
    body[row - 1] = cell + "," + body[row - 1].split(",")[1]
    return write(tmp_path, "t,y\n" + "\n".join(body) + "\n")


@pytest.mark.parametrize("cell", ["", "abc", "nan"])
@pytest.mark.parametrize("row", [3, 499])
def test_bad_time_cell_is_reported_like_offline(tmp_path, row, cell):
    for block in (None, 11):
        off = assert_agree(with_bad_time(tmp_path, row, cell), Y, block)
        assert off[1] is DataError
        assert f"row {row}" in off[2] and "--nan drop" in off[2] and "time column 't'" in off[2]


@pytest.mark.parametrize("cell", ["", "abc"])
@pytest.mark.parametrize("row", [3, 499])
def test_nan_drop_drops_bad_times(tmp_path, row, cell):
    request = SignalRequest(signal="y", nan="drop")
    for block in (None, 11):
        off = assert_agree(with_bad_time(tmp_path, row, cell), request, block)
        assert off[0] == "ok" and off[1].size == 599
        assert off[3] == [
            f"dropped 1 row with missing or non-numeric values (the first is row {row})"
        ]


def test_nan_drop_of_bad_values_and_the_note(tmp_path):
    body = lines(600).splitlines()
    for row in (5, 260, 599):
        body[row - 1] = body[row - 1].split(",")[0] + ",oops"
    path = write(tmp_path, "t,y\n" + "\n".join(body) + "\n")
    off = assert_agree(path, SignalRequest(signal="y", nan="drop"), block=100)
    assert off[3] == ["dropped 3 rows with missing or non-numeric values (the first is row 5)"]


def test_nan_drop_with_rate_keeps_the_row_count_in_time(tmp_path):
    values = [f"{k % 7}" for k in range(400)]
    values[10] = "nan"
    path = write(tmp_path, "y\n" + "\n".join(values) + "\n")
    off = assert_agree(path, SignalRequest(rate=100.0, nan="drop"), block=9)
    assert off[1][10] == 11 / 100.0


# --------------------------------------------------------------------------- 5. time order


@pytest.mark.parametrize("kind", ["duplicate", "decreasing"])
@pytest.mark.parametrize("row", [2, 100, WARMUP_ROWS, WARMUP_ROWS + 1, 1500])
def test_time_order_errors_name_the_row(tmp_path, row, kind):
    body = lines(2000).splitlines()
    prev = float(body[row - 2].split(",")[0])
    t = prev if kind == "duplicate" else prev - 0.001
    body[row - 1] = f"{t!r},{body[row - 1].split(',')[1]}"
    path = write(tmp_path, "t,y\n" + "\n".join(body) + "\n")
    for block in (None, 1, 40, 4096):
        off = assert_agree(path, Y, block)
        assert off[1] is DataError
        assert f"at row {row}: t = {t!r} s after t = {prev!r} s at row {row - 1}" in off[2]
        assert "sort the log" in off[2]


def test_time_order_across_a_chunk_boundary(tmp_path):
    """A duplicate exactly where one read ends and the next begins."""
    head = "t,y\n" + lines(300)
    dup = head.splitlines()[-1] + "\n"
    path = write(tmp_path, head + dup + lines(10, start=1.0))
    _, cls, message = read_stream(path, Y, block=len(head.encode()))
    assert cls is DataError and "repeats at row 301" in message and "at row 300" in message
    assert_agree(path, Y, block=len(head.encode()))


def test_first_bad_row_wins(tmp_path):
    """A backwards time before a bad value is what both report, whatever the chunks."""
    body = lines(600).splitlines()
    body[99] = "0.0," + body[99].split(",")[1]
    body[499] = body[499].split(",")[0] + ",nan"
    path = write(tmp_path, "t,y\n" + "\n".join(body) + "\n")
    for block in (None, 17):
        off = assert_agree(path, Y, block)
        assert "row 100" in off[2] and "backwards" in off[2]


# --------------------------------------------------------------------------- 6. Parquet


def test_parquet_is_refused_clearly(tmp_path):
    path = tmp_path / "log.csv"
    pd.DataFrame({"time": [0.0, 0.1], "y": [1.0, 2.0]}).to_parquet(path)
    with open(path, "rb") as raw, pytest.raises(InputError) as info:
        CsvStream(raw, Y, source=str(path))
    assert "is Parquet; --stream reads CSV: run without --stream" in shown(info.value)
    read_fd, write_fd = os.pipe()
    os.write(write_fd, path.read_bytes()[:1000])
    os.close(write_fd)
    with os.fdopen(read_fd, "rb") as raw, pytest.raises(InputError, match="<stdin> is Parquet"):
        CsvStream(raw, Y)


# --------------------------------------------------------------------------- 7. unit names


@pytest.mark.parametrize(
    ("name", "scale"),
    [
        ("time_ms", 1e-3),
        ("time [s]", 1.0),
        ("t (us)", 1e-6),
        ("stamp_ns", 1e-9),
        ("Time_S", 1.0),
        ("timestamp(ms)", 1e-3),
    ],
)
def test_time_columns_named_with_a_unit(tmp_path, name, scale):
    text = f'"{name}",y\n' + "".join(f"{k * 2},{k % 3}\n" for k in range(300))
    for block in (None, 13):
        off = assert_agree(write(tmp_path, text), SignalRequest(), block)
        assert off[0] == "ok", off[2]
        np.testing.assert_allclose(off[1][:3], np.array([0, 2, 4]) * scale)


def test_unit_names_are_not_guessed_from_other_words(tmp_path):
    text = "position_s,y\n" + lines(10)
    off = assert_agree(write(tmp_path, text), SignalRequest(signal="y"))
    assert off[1] is InputError and "no time column" in off[2]


# --------------------------------------------------------------------------- misc errors


@pytest.mark.parametrize(
    ("text", "request_"),
    [
        ("", Y),
        ("\n \n", Y),
        ("t,y\n", Y),
        ("t,y\n0.0,1\n", Y),
        ("t,y\n" + lines(20), SignalRequest(signal="speed")),
        ("t,a,b\n0.0,1,2\n0.1,3,4\n", SignalRequest()),
        ("t,label,y\n0.0,a,2\n0.1,b,4\n0.2,c,5\n", SignalRequest()),
        ("t,y\n0.0,abc\n0.1,def\n", Y),
        ("t,y\n0.0,1\n0.1,inf\n0.2,2\n", Y),
        (
            "t,y\n" + "".join(f"{k * 0.002!r},{k}\n" for k in range(2)),
            SignalRequest(signal="y", nan="drop"),
        ),
    ],
)
def test_other_inputs_agree(tmp_path, text, request_):
    assert_agree(write(tmp_path, text), request_, block=4, notes=False)


def test_interpolate_is_refused(tmp_path):
    with open(write(tmp_path, "t,y\n0,1\n"), "rb") as raw, pytest.raises(InputError):
        CsvStream(raw, SignalRequest(nan="interpolate"))


# --------------------------------------------------------------------------- property


@st.composite
def csv_logs(draw):
    """Random valid logs: delimiter, quoting, line ends, numbers, blank lines."""
    delimiter = draw(st.sampled_from([",", ";", "\t"]))
    quote = draw(st.sampled_from(["never", "always", "sometimes"]))
    newline = draw(st.sampled_from(["\n", "\r\n"]))
    decimal_comma = delimiter != "," and draw(st.booleans())
    n = draw(st.integers(2, 400))
    start = draw(st.floats(0, 1e6, allow_nan=False))
    step = draw(st.floats(1e-4, 10.0))
    t = start + step * np.arange(n)
    t = t[np.concatenate(([True], np.diff(t) > 0))]
    kind = draw(st.sampled_from(["float", "int", "digits", "gaps"]))
    ys = draw(st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=t.size, max_size=t.size))
    with_text = draw(st.booleans())
    nan = "drop" if kind == "gaps" else "error"

    def number(x: float, k: int) -> str:
        if kind == "int":
            text = str(int(x))
        elif kind == "digits":
            text = f"{x:.{draw(st.integers(0, 25))}f}"
        else:
            text = repr(float(x))
        if kind == "gaps" and k % 37 == 5:
            text = ""
        if decimal_comma:
            text = text.replace(".", ",")
        if quote == "always" or (quote == "sometimes" and k % 3 == 0):
            text = f'"{text}"'
        return text

    names = ["time", "y"] + (["note"] if with_text else [])
    out = [delimiter.join(names)]
    for k, (a, b) in enumerate(zip(t.tolist(), ys, strict=True)):
        cells = [number(a, 0 if kind == "gaps" else k), number(b, k)]
        if with_text:
            cells.append(draw(st.sampled_from(["ok", "x y", "", "ABC"])))
        out.append(delimiter.join(cells))
        if draw(st.integers(0, 50)) == 0:
            out.append("")
    text = newline.join(out) + (newline if draw(st.booleans()) else "")
    return text, nan, draw(st.sampled_from([None, 1, 2, 17, 256, 4096]))


@given(csv_logs())
def test_random_logs_read_alike(log):
    text, nan, block = log
    with tempfile.TemporaryDirectory() as tmp:
        path = write(Path(tmp), text)
        off = assert_agree(path, SignalRequest(signal="y", nan=nan), block)
    event("read" if off[0] == "ok" else f"refused: {off[2].split(':')[1][:30]}")


@given(
    cells=st.lists(
        st.text(alphabet='0123456789+-.eE_ xinfa,;"\t', min_size=1, max_size=8),
        min_size=1,
        max_size=30,
    ),
    block=st.sampled_from([None, 3, 50]),
)
def test_odd_number_cells_read_alike(cells, block):
    """numpy's fast path must accept exactly the cells pandas reads, with the same values.

    The cells come once in the warm-up rows (read by pandas) and once after them
    (read by numpy where it can).
    """
    filler = ["1"] * WARMUP_ROWS
    rows = [f"{k * 0.5!r};{c}" for k, c in enumerate(cells + filler + cells)]
    with tempfile.TemporaryDirectory() as tmp:
        path = write(Path(tmp), "t;y\n" + "\n".join(rows) + "\n")
        assert_agree(path, SignalRequest(signal="y", nan="drop"), block)


# --------------------------------------------------------------------------- duplicates


@st.composite
def logs_with_repeats(draw):
    """A log whose rows are each written 1 to 3 times, some as plain numbers, some not."""
    n = draw(st.integers(2, 120))
    counts = draw(st.lists(st.integers(1, 3), min_size=n, max_size=n))
    values = draw(st.lists(st.sampled_from([0.0, 1.5, -2.25, 7.0]), min_size=n, max_size=n))
    quoted = draw(st.booleans())
    warm = draw(st.booleans())  # past the warm-up: later rows go through numpy
    rows = []
    first = WARMUP_ROWS if warm else 0
    for k in range(first):
        rows.append((k * 0.002, 0.5))
    for k, (count, y) in enumerate(zip(counts, values, strict=True)):
        rows += [((first + k) * 0.002, y)] * count
    cell = (lambda x: f'"{x!r}"') if quoted else repr
    text = "t,y\n" + "".join(f"{cell(t)},{cell(y)}\n" for t, y in rows)
    unique = first + n
    return text, unique, sum(c - 1 for c in counts), draw(st.sampled_from([None, 1, 9, 300]))


@given(logs_with_repeats())
def test_dedupe_reads_alike_for_any_chunking(log):
    text, unique, repeats, block = log
    with tempfile.TemporaryDirectory() as tmp:
        path = write(Path(tmp), text)
        off = assert_agree(path, SignalRequest(signal="y", dedupe=True), block)
        plain = assert_agree(path, Y, block)
    assert off[0] == "ok" and off[1].size == unique
    assert np.all(np.diff(off[1]) > 0)
    if repeats:
        assert off[3][-1].startswith(f"dropped {repeats} repeated sample")
        assert plain[0] == "error" and "pass --dedupe" in plain[2]
    else:
        assert plain[0] == "ok"


@pytest.mark.parametrize("row", [2, WARMUP_ROWS, WARMUP_ROWS + 1, 700])
def test_repeat_across_chunks_is_dropped_or_named_alike(tmp_path, row):
    body = lines(1000).splitlines()
    body.insert(row - 1, body[row - 2])
    path = write(tmp_path, "t,y\n" + "\n".join(body) + "\n")
    for block in (None, 1, 40, len("t,y\n") + sum(len(b) + 1 for b in body[: row - 1])):
        off = assert_agree(path, SignalRequest(signal="y", dedupe=True), block)
        assert off[1].size == 1000 and off[3] == [
            f"dropped 1 repeated sample (--dedupe: the same time and value as the sample "
            f"before; the first is row {row})"
        ]
        err = assert_agree(path, Y, block)
        assert f"repeats at row {row}" in err[2] and "pass --dedupe" in err[2]
