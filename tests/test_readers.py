"""Tests of vibtool.readers: format choice, CSV dialects, Parquet, stdin, real logs."""

from __future__ import annotations

import ast
import contextlib
import io
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from bag_helpers import realdata
from hypothesis import given, settings
from hypothesis import strategies as st

from vibtool import readers
from vibtool.cli.topics import format_inventory
from vibtool.errors import DataError, InputError, VibtoolWarning
from vibtool.readers import inventory, open_source, read_signal, reader_for
from vibtool.readers.base import BaseReader
from vibtool.readers.contents import FieldInfo, LogInventory, Timing, TopicInfo
from vibtool.readers.tabular import text as text_module
from vibtool.readers.tabular.csv import CsvReader
from vibtool.series.request import SignalRequest


def read_table(source):
    """A tabular log as its reader reads it (the library has no other way in for tables)."""
    handle, reader = open_source(source)
    return reader.read_table(handle)


def detect_delimiter(text: str) -> str | None:
    """The delimiter read from the header of ``text`` and the lines after it."""
    _, header, after = text_module.head(text)
    return text_module.read_dialect(header, after).delimiter


def real(name: str) -> Path:
    return realdata(f"plotjuggler/{name}")


def write(tmp_path: Path, text: str, name: str = "log.csv", encoding: str = "utf-8") -> Path:
    path = tmp_path / name
    path.write_bytes(text.encode(encoding))
    return path


REQ = SignalRequest(signal="y")
ROWS = "".join(f"{k / 100:.2f}{{d}}{k * k}\n" for k in range(10))


# --------------------------------------------------------------------------- CSV dialects


@pytest.mark.parametrize("delimiter", [",", ";", "\t", "|", " ", "   "])
def test_delimiters(tmp_path, delimiter):
    path = write(tmp_path, f"t{delimiter}y\n" + ROWS.format(d=delimiter))
    signal = read_signal(path, REQ)
    np.testing.assert_allclose(signal.time, np.arange(10) / 100)
    np.testing.assert_allclose(signal.value, np.arange(10) ** 2)


def test_delimiter_detection_picks_only_listed_characters():
    assert detect_delimiter("a;b;c\n1;2;3\n") == ";"
    assert detect_delimiter("a\tb\n1\t2\n") == "\t"
    assert detect_delimiter("a b\n1 2\n") is None
    assert detect_delimiter("a\n1\n2\n") == ","


def test_spaces_around_names_and_values_and_quotes(tmp_path):
    path = write(tmp_path, ' "time" ,  velocity \n 0.0 , 1.5\n0.1,  " 2.5 "\n 0.2 ,3.5 \n')
    signal = read_signal(path, SignalRequest())
    assert signal.name == "velocity" and signal.time_name == "time"
    np.testing.assert_allclose(signal.value, [1.5, 2.5, 3.5])


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(allow_nan=False, allow_infinity=False, width=64), min_size=2, max_size=50),
    st.sampled_from(["repr", "%.17g", "%.17e"]),
)
def test_floats_read_back_bit_for_bit(tmp_path_factory, values, style):
    """Every float written with enough digits reads back exactly, in a table and as a signal
    (the parser's conversion is correctly rounded, not pandas' fast one)."""
    cells = [repr(v) if style == "repr" else style % v for v in values]
    text = "time,y,note\n" + "".join(
        f"{k * 0.001!r},{c},{'x' if k % 2 else ''}\n" for k, c in enumerate(cells)
    )
    path = write(tmp_path_factory.mktemp("floats"), text)
    table = read_table(path)
    # (cells such as "1" make an int64 column, whose values are the same)
    column = table["y"].to_numpy(dtype=np.float64)
    expected = np.array(values, dtype=np.float64)
    if table["y"].dtype.kind in "iu":  # "-0" in a column of integers is 0: ints have no sign bit
        expected = expected + 0.0
    assert column.tobytes() == expected.tobytes()
    signal = read_signal(path, REQ)
    assert signal.value.tobytes() == (np.array(values, dtype=np.float64) + 0.0).tobytes()


def test_decimal_commas_with_semicolons(tmp_path):
    path = write(tmp_path, "t;y\n0,0;1,5\n0,1;2,5\n0,2;-3,5\n")
    signal = read_signal(path, SignalRequest())
    np.testing.assert_allclose(signal.time, [0.0, 0.1, 0.2])
    np.testing.assert_allclose(signal.value, [1.5, 2.5, -3.5])


def test_bom_and_latin1(tmp_path):
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbftime,y\n0,1\n1,2\n")
    assert read_signal(bom, SignalRequest()).time_name == "time"
    latin = write(tmp_path, "time,temp °C\n0.0,20\n0.1,21\n", "latin.csv", "latin-1")
    assert read_signal(latin, SignalRequest()).name == "temp °C"


def test_headerless_numbers_get_positional_names(tmp_path):
    path = write(tmp_path, "0.0,5\n0.1,6\n0.2,7\n")
    frame = read_table(path)
    assert list(frame.columns) == ["column_1", "column_2"] and len(frame) == 3
    signal = read_signal(path, SignalRequest(time="1", signal="2"))
    np.testing.assert_allclose(signal.value, [5, 6, 7])


def test_trailing_delimiter_makes_no_extra_column(tmp_path):
    path = write(tmp_path, "t,y,\n0.0,1,\n0.1,2,\n")
    assert list(read_table(path).columns) == ["t", "y"]
    assert read_signal(path, SignalRequest()).name == "y"


def test_row_with_too_many_fields(tmp_path):
    path = write(tmp_path, "t,y\n0.0,1\n0.1,2,3\n")
    with pytest.raises(InputError, match="log.csv.*delimited.*row 2 has 3 fields"):
        read_signal(path, REQ)


@pytest.mark.parametrize(
    "rows", ["0.0,1,5\n0.1,2,6\n", "0.0,1,\n0.1,2\n", "\n0.0,1,5\n", '0.0,"1",5\n']
)
def test_first_row_with_too_many_fields_is_no_index(tmp_path, rows):
    """pandas would take an extra first field as the index, or drop an empty one."""
    with pytest.raises(InputError, match="row 1 has 3 fields, the header has 2"):
        read_signal(write(tmp_path, "t,y\n" + rows), REQ)


def test_quoted_cell_over_a_line_break_is_refused(tmp_path):
    text = 't,y,note\n0.0,1,ok\n0.1,2,"oops\n0.2,3,ok\n0.3,4,"\n'
    with pytest.raises(InputError, match="row 2 has a quoted cell"):
        read_signal(write(tmp_path, text), REQ)
    with pytest.raises(InputError, match="row 2 has a quoted cell"):
        read_signal(write(tmp_path, 't,y\n0.0,1\n0.1,"2\n'), REQ)


def test_leading_comments_are_skipped(tmp_path):
    path = write(tmp_path, "# logged by x\n#  at 500 Hz\n\ntime,y\n0.0,1\n0.1,2\n")
    assert read_signal(path, SignalRequest()).value.tolist() == [1.0, 2.0]
    assert detect_delimiter("# a;b|c\nt\ty\n") == "\t"
    with pytest.raises(InputError, match="only comment lines"):
        read_signal(write(tmp_path, "# a\n# b\n"), REQ)


def test_header_delimiter_outside_quotes_wins(tmp_path):
    path = write(tmp_path, '"time","vel, m/s"\n0.0,1.5\n0.1,2.5\n')
    assert read_table(path).columns.tolist() == ["time", "vel, m/s"]
    path = write(tmp_path, "time;vel, m/s\n0.0;1.5\n0.1;2.5\n")
    assert read_signal(path, SignalRequest()).value.tolist() == [1.5, 2.5]


def test_decimal_commas_cell_by_cell(tmp_path):
    """A junk cell does not stop the decimal commas around it being numbers."""
    path = write(tmp_path, "t;y\n0,0;1,5\n0,1;oops\n0,2;2,5\n")
    with pytest.raises(DataError, match="'oops' at row 2"):
        read_signal(path, SignalRequest())
    dropped = read_signal(path, SignalRequest(nan="drop"))
    assert dropped.value.tolist() == [1.5, 2.5]


def test_epoch_nanoseconds_with_gaps_stay_exact(tmp_path):
    stamps = [1_700_000_000_000_000_001 + k * 1_000_003 for k in range(4)]
    text = "stamp,y\n" + "".join(f"{s},{k}\n" for k, s in enumerate(stamps))
    full = read_signal(write(tmp_path, text), SignalRequest())
    gappy = text.replace(f"{stamps[2]},", ",")
    with pytest.warns(VibtoolWarning, match="irregular"):
        dropped = read_signal(write(tmp_path, gappy), SignalRequest(nan="drop"))
    assert dropped.time.tobytes() == full.time[[0, 1, 3]].tobytes()


def test_mixed_text_column_reports_the_bad_cell(tmp_path):
    path = write(tmp_path, "t,y\n0.0,1\n0.1,2\n0.2,n/a!\n0.3,4\n")
    with pytest.raises(DataError) as info:
        read_signal(path, SignalRequest())
    assert "row 3" in str(info.value) and "'n/a!'" in str(info.value)


# --------------------------------------------------------------------------- columns and time


def test_column_by_name_and_position(tmp_path):
    path = write(tmp_path, "time,force,velocity\n0,1,10\n0.5,2,20\n1.0,3,30\n")
    assert read_signal(path, SignalRequest(signal="velocity")).value.tolist() == [10, 20, 30]
    assert read_signal(path, SignalRequest(signal="2")).name == "force"


def test_unknown_column_lists_columns(tmp_path):
    path = write(tmp_path, "time,force,velocity\n0,1,10\n0.5,2,20\n")
    with pytest.raises(InputError) as info:
        read_signal(path, SignalRequest(signal="torque"))
    for part in ("'torque'", "'time'", "'force'", "'velocity'", "log.csv"):
        assert part in str(info.value)


def test_integer_nanosecond_times(tmp_path):
    start = 1_700_000_000_000_000_000
    rows = "".join(f"{start + k * 2_000_000},{k}\n" for k in range(5))
    signal = read_signal(write(tmp_path, "stamp,y\n" + rows), SignalRequest())
    # float64 epoch seconds are quantised to 2.4e-7 s (one ulp at 1.7e9).
    # stamps since 1970: seconds from the first sample, exact; the start is kept
    np.testing.assert_allclose(np.diff(signal.time), 0.002, atol=1e-12)
    assert signal.time[0] == 0.0 and signal.start_utc_ns == pytest.approx(1.7e18, rel=1e-6)
    assert any("nanoseconds" in note for note in signal.notes)


def test_iso_datetime_times(tmp_path):
    rows = "".join(f"2024-03-01T12:00:00.{k:03d}Z,{k}\n" for k in range(0, 500, 100))
    signal = read_signal(write(tmp_path, "timestamp,y\n" + rows), SignalRequest())
    assert signal.time[0] == 0.0
    assert signal.start_utc_ns == pd.Timestamp("2024-03-01T12:00:00Z").value
    np.testing.assert_allclose(np.diff(signal.time), 0.1, rtol=1e-12)
    assert any("1970-01-01 UTC" in note for note in signal.notes)


def test_rate_for_a_log_without_times(tmp_path):
    signal = read_signal(write(tmp_path, "y\n1\n2\n3\n4\n"), SignalRequest(rate=500.0))
    np.testing.assert_allclose(signal.time, np.arange(4) / 500.0)
    assert signal.time_name is None


def test_nan_error_drop_interpolate(tmp_path):
    path = write(tmp_path, "t,y\n0.0,1\n0.1,2\n0.2,\n0.3,4\n0.4,5\n")
    with pytest.raises(DataError) as info:
        read_signal(path, REQ)
    assert "row 3" in str(info.value) and "nan='drop'" in str(info.value)
    with pytest.warns(VibtoolWarning):
        dropped = read_signal(path, SignalRequest(signal="y", nan="drop"))
    assert dropped.value.tolist() == [1, 2, 4, 5]
    filled = read_signal(path, SignalRequest(signal="y", nan="interpolate"))
    assert filled.value.tolist() == [1, 2, 3, 4, 5]


def test_non_increasing_times(tmp_path):
    path = write(tmp_path, "t,y\n0.0,1\n0.1,2\n0.2,3\n0.1,4\n")
    with pytest.raises(DataError, match=r"row 4: t = 0\.1 s after t = 0\.2 s at row 3"):
        read_signal(path, REQ)


def test_jitter_warning_and_resample(tmp_path):
    path = write(tmp_path, "t,y\n0.0,0\n0.01,1\n0.02,2\n0.035,3\n0.04,4\n0.05,5\n")
    with pytest.warns(VibtoolWarning, match="row 4.*resample=True"):
        read_signal(path, REQ)
    signal = read_signal(path, SignalRequest(signal="y", resample=True))
    np.testing.assert_allclose(np.diff(signal.time), 0.01)
    assert any("resampled" in note for note in signal.notes)


# --------------------------------------------------------------------------- files


def test_missing_file(tmp_path):
    path = tmp_path / "nope.csv"
    with pytest.raises(InputError, match="nope.csv.*does not exist"):
        read_signal(path, REQ)


def test_directory(tmp_path):
    with pytest.raises(InputError, match="is a directory"):
        read_signal(tmp_path, REQ)


@pytest.mark.parametrize("content", ["", "\n\n  \n"])
def test_empty_file(tmp_path, content):
    with pytest.raises(InputError, match="is empty"):
        read_signal(write(tmp_path, content), REQ)


def test_header_only(tmp_path):
    path = write(tmp_path, "t,y\n")
    with pytest.raises(DataError, match="has a header but no data rows"):
        read_signal(path, REQ)
    assert list(read_table(path).columns) == ["t", "y"] and read_table(path).empty


def test_unknown_binary_format_lists_known_formats(tmp_path):
    path = tmp_path / "log.bin"
    path.write_bytes(b"\x89BIN\x00\x01\x02")
    with pytest.raises(InputError) as info:
        read_signal(path, REQ)
    assert "'.bin'" in str(info.value)
    assert "csv (.csv" in str(info.value) and "parquet (.parquet" in str(info.value)


def test_reader_choice_content_first_then_suffix():
    assert reader_for(Path("x.csv"), b"PAR1\x15\x04").name == "parquet"
    assert reader_for(Path("x.parquet"), b"t,y\n0,1\n").name == "csv"
    assert reader_for(Path("x.pq"), b"\x00\x01").name == "parquet"
    assert reader_for(Path("x.TSV"), b"\xff\xfe\x00").name == "csv"
    assert reader_for(Path("x.dat"), b"t y\n0 1\n").name == "csv"


def test_csv_sniff_accepts_text_cut_mid_character():
    assert CsvReader().sniff(b"t," + "°".encode()[:1])  # "°" is two bytes; cut after one
    assert not CsvReader().sniff(b"\x89MCAP0\r\n")
    assert not CsvReader().sniff(b"#ROSBAG V2.0\n\x00\x00")


def test_register_puts_new_readers_first(monkeypatch, tmp_path):
    class Upper(BaseReader):
        name = "upper"
        suffixes = (".up",)

        def sniff(self, head: bytes) -> bool:
            return head.startswith(b"UP\n")

        def read_table(self, source):
            return pd.DataFrame({"t": [0.0, 1.0], "y": [1.0, 2.0]})

    monkeypatch.setattr(readers, "_READERS", list(readers.readers()))
    readers.register(Upper())
    assert readers.readers()[0].name == "upper"
    path = tmp_path / "a.txt"
    path.write_bytes(b"UP\nwhatever")
    assert read_signal(path, SignalRequest()).value.tolist() == [1.0, 2.0]
    readers.register(Upper())
    assert [r.name for r in readers.readers()].count("upper") == 1


def test_stdin(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"time,y\n0,1\n1,2\n")))
    signal = read_signal("-", SignalRequest())
    assert signal.source == "<stdin>" and signal.value.tolist() == [1.0, 2.0]


def test_empty_stdin(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"")))
    with pytest.raises(InputError, match="<stdin> is empty"):
        read_signal("-", SignalRequest())


# --------------------------------------------------------------------------- Parquet


def test_parquet_roundtrip_equals_csv(tmp_path):
    n = 200
    frame = pd.DataFrame(
        {
            "time": np.arange(n) / 1000.0,
            "force": np.cos(np.arange(n) / 7.0),
            "velocity": np.sin(np.arange(n) / 5.0),
        }
    )
    csv_path = tmp_path / "log.csv"
    frame.to_csv(csv_path, index=False, float_format="%.17g")
    pq_path = tmp_path / "log.parquet"
    frame.to_parquet(pq_path, index=False)
    request = SignalRequest(signal="velocity")
    from_csv, from_pq = read_signal(csv_path, request), read_signal(pq_path, request)
    np.testing.assert_array_equal(from_csv.time, from_pq.time)
    np.testing.assert_array_equal(from_csv.value, from_pq.value)
    assert (from_csv.name, from_csv.time_name) == (from_pq.name, from_pq.time_name)
    pd.testing.assert_frame_equal(read_table(csv_path), read_table(pq_path))


def test_parquet_datetime_and_index(tmp_path):
    stamps = pd.date_range("2024-01-01", periods=5, freq="10ms", tz="UTC")
    frame = pd.DataFrame({"y": np.arange(5.0)}, index=pd.Index(stamps, name="timestamp"))
    path = tmp_path / "log.pq"
    frame.to_parquet(path)
    signal = read_signal(path, SignalRequest())
    assert signal.time_name == "timestamp"
    np.testing.assert_allclose(np.diff(signal.time), 0.01, rtol=1e-12)
    assert signal.time[0] == 0.0 and signal.start_utc_ns == stamps[0].value


def test_parquet_by_content_whatever_the_name(tmp_path):
    path = tmp_path / "log.csv"
    pd.DataFrame({"t": [0.0, 0.5], "y": [1.0, 2.0]}).to_parquet(path)
    assert read_signal(path, SignalRequest()).value.tolist() == [1.0, 2.0]


def test_corrupt_parquet(tmp_path):
    path = tmp_path / "log.parquet"
    path.write_bytes(b"PAR1" + b"\x00" * 64)
    with pytest.raises(InputError, match="log.parquet is not a readable Parquet file"):
        read_signal(path, REQ)


# --------------------------------------------------------------------------- real logs


def test_real_motor_data():
    signal = read_signal(real("motor_data.csv"), SignalRequest(signal="velocity"))
    assert signal.time_name == "t" and signal.time.size == 756
    assert np.median(np.diff(signal.time)) == pytest.approx(0.001)
    assert signal.value[:3].tolist() == [0.0, 0.054, 0.108]
    with pytest.raises(InputError, match="signal='NAME'") as info:
        read_signal(real("motor_data.csv"), SignalRequest())
    assert "'velocity'" in str(info.value) and "'motor_speed'" in str(info.value)


def test_real_simple_fft_one_numeric_column():
    signal = read_signal(real("simple_fft.csv"), SignalRequest())
    assert (signal.name, signal.time_name, signal.time.size) == ("data", "time", 2000)
    assert 1.0 / np.median(np.diff(signal.time)) == pytest.approx(1000.0)
    by_rate = read_signal(real("simple_fft.csv"), SignalRequest(rate=1000.0))
    np.testing.assert_array_equal(by_rate.value, signal.value)
    np.testing.assert_allclose(by_rate.time, signal.time, atol=1e-12)


def test_real_simple_blank_cells():
    path = real("simple.csv")
    with pytest.raises(DataError, match="'A'.*row 1"):
        read_signal(path, SignalRequest(signal="A"))
    filled = read_signal(path, SignalRequest(signal="D", nan="interpolate"))
    np.testing.assert_allclose(filled.value, [0.0, 0.5, 1.0, 0.5, 0.0])
    dropped = read_signal(path, SignalRequest(signal="A", nan="drop"))
    assert dropped.value.tolist() == [4.0, 5.0, 6.0, 7.0]


def test_real_datetime_stamps():
    signal = read_signal(
        real("simple_parse_timestamp.csv"), SignalRequest(signal="C", resample=True)
    )
    assert signal.time[0] == 0.0
    assert signal.start_utc_ns == pd.Timestamp("2021-01-20T10:11:32.332Z").value
    assert any("dates and times" in note for note in signal.notes)


def test_real_nanosecond_log():
    path = real("fake_joints.csv")
    signal = read_signal(path, SignalRequest(signal="field.position0", resample=True))
    assert signal.time_name == "%time"
    assert any("nanoseconds" in note for note in signal.notes)
    assert 1.0 / np.median(np.diff(signal.time)) == pytest.approx(1000.0, rel=0.01)


# --------------------------------------------------------------------------- the registry is the plugin


class _ToyStream:
    """A stream of the toy format: two chunks of three samples."""

    def __init__(self, label: str) -> None:
        self.source, self.signal_name, self.time_name, self.notes = label, "y", "t", []

    def chunks(self):
        yield np.array([0.0, 0.1, 0.2]), np.array([1.0, 2.0, 3.0])
        yield np.array([0.3, 0.4, 0.5]), np.array([4.0, 5.0, 6.0])

    def pending(self) -> bool:
        return False


class Toy(BaseReader):
    """A format no vibtool module knows: files starting with TOY, or folders holding TOY.txt."""

    name = "toy"
    kind = "toy log"
    suffixes = (".toy",)
    folder_marker = "TOY.txt"

    def sniff(self, head: bytes) -> bool:
        return head.startswith(b"TOY\n")

    def read_table(self, source):
        return pd.DataFrame({"t": [0.0, 0.5, 1.0], "y": [7.0, 8.0, 9.0]})

    @contextlib.contextmanager
    def open_stream(self, source, request, *, label):
        yield _ToyStream(label)

    def inventory(self, source, *, label, ros_distro=None, timing=True):
        timing = Timing.of_ns(np.array([0, 500_000_000, 1_000_000_000]))
        topic = TopicInfo("/toy", "toy/Sample", timing, (FieldInfo("y", "float64"),))
        return LogInventory(label, self.name, (topic,))


class ToyTwice(BaseReader):
    """Another format no vibtool module knows, by its suffix alone, that vibtool cannot read."""

    name = "toy_twice"
    kind = "doubled toy log"
    suffixes = (".twice",)


@pytest.fixture
def toy_registry(monkeypatch):
    monkeypatch.setattr(readers, "_READERS", list(readers.readers()))
    readers.register(Toy())
    readers.register(ToyTwice())


def test_a_registered_format_is_read_listed_and_streamed(toy_registry, tmp_path):
    """One class and one register() call: no other module knows the toy format."""
    path = tmp_path / "run.log"  # not its suffix: the content says toy
    path.write_bytes(b"TOY\nanything")
    assert reader_for(path, b"TOY\n").name == "toy"
    assert read_signal(path, SignalRequest(signal="y")).value.tolist() == [7.0, 8.0, 9.0]
    listed = inventory(path)
    assert (listed.format, listed.source, listed.topics[0].name) == ("toy", str(path), "/toy")
    assert "/toy: y" in format_inventory(listed)
    with readers.open_stream(path, SignalRequest(signal="y")) as stream:
        values = np.concatenate([y for _t, y in stream.chunks()])
    assert stream.source == str(path) and values.tolist() == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    by_suffix = tmp_path / "b.toy"
    by_suffix.write_bytes(b"\x00binary")
    assert read_signal(by_suffix, SignalRequest(signal="y")).name == "y"


def test_a_registered_folder_format(toy_registry, tmp_path):
    folder = tmp_path / "run"
    folder.mkdir()
    (folder / "TOY.txt").write_text("toy\n")
    assert readers.open_source(folder)[1].name == "toy"
    assert read_signal(folder, SignalRequest(signal="y")).value.tolist() == [7.0, 8.0, 9.0]
    assert inventory(folder).format == "toy"
    (folder / "TOY.txt").unlink()
    with pytest.raises(InputError, match="without TOY.txt or metadata.yaml"):
        read_signal(folder, SignalRequest(signal="y"))


def test_capabilities_a_reader_lacks_are_refused_by_name(toy_registry, tmp_path):
    twice = tmp_path / "a.twice"
    twice.write_bytes(b"\x00twice")
    with pytest.raises(InputError, match="a.twice is a doubled toy log, which holds no table"):
        read_table(twice)
    with pytest.raises(InputError, match="a.twice is a doubled toy log, which holds no table"):
        read_signal(twice, SignalRequest(signal="y"))
    with pytest.raises(
        InputError, match="a.twice is a doubled toy log, which stream=True cannot read"
    ):
        with readers.open_stream(twice, SignalRequest(signal="twice")):
            pass


def test_streams_are_chosen_by_the_registry(tmp_path, monkeypatch):
    path = write(tmp_path, "t,y\n0.0,1\n0.1,2\n0.2,3\n")
    with readers.open_stream(path, SignalRequest(signal="y")) as stream:
        values = np.concatenate([y for _t, y in stream.chunks()])
    assert values.tolist() == [1.0, 2.0, 3.0] and stream.time_name == "t"
    parquet = tmp_path / "log.parquet"
    pd.DataFrame({"t": [0.0, 0.5], "y": [1.0, 2.0]}).to_parquet(parquet)
    with pytest.raises(InputError, match="is a Parquet, which stream=True cannot read"):
        with readers.open_stream(parquet, SignalRequest(signal="y")):
            pass
    piped = write(tmp_path, "t,y\n0,5\n1,6\n", "piped.csv")
    with piped.open("rb") as raw:  # streams read a file descriptor, as stdin has
        monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(raw))
        with readers.open_stream("-", SignalRequest(signal="y")) as stream:
            values = np.concatenate([y for _t, y in stream.chunks()])
    assert stream.source == "<stdin>" and values.tolist() == [5.0, 6.0]


@pytest.mark.parametrize("name", ["rosbag1", "rosbag2", "mcap"])
def test_a_deferred_message_reader_declares_what_its_class_does(name):
    from vibtool.readers.messages.mcap import McapReader
    from vibtool.readers.messages.rosbag import Rosbag1Reader, Rosbag2Reader

    real = {r.name: r for r in (Rosbag1Reader(), Rosbag2Reader(), McapReader())}[name]
    deferred = next(r for r in readers.readers() if r.name == name)
    for attr in ("kind", "suffixes", "magic", "folder_marker"):
        assert getattr(deferred, attr) == getattr(real, attr), attr
    heads = [real.magic, real.magic[:-1], b"#ROSBAG V1.2\n", b"\x89MCAP", b"time,x\n", b""]
    for head in heads:
        assert deferred.sniff(head) == real.sniff(head), head
    assert deferred.read_table.__func__ is real.read_table.__func__  # the rest: the class's


def test_a_csv_run_imports_no_message_reader():
    import subprocess

    code = (
        "import sys; from vibtool.readers import read_signal; from vibtool.series.request import "
        "SignalRequest; read_signal(sys.argv[1], SignalRequest(signal='velocity')); "
        "print(sorted(m for m in sys.modules if m.startswith('vibtool.readers.messages.')))"
    )
    sample = Path(__file__).resolve().parents[1] / "sample_data" / "stiff_interaction.csv"
    done = subprocess.run(
        [sys.executable, "-c", code, str(sample)], capture_output=True, text=True, check=True
    )
    # files and rosmsg (the ROS types ``--ros2-csv`` needs) are small; the readers are not
    loaded = set(ast.literal_eval(done.stdout))
    assert loaded <= {"vibtool.readers.messages.files", "vibtool.readers.messages.rosmsg"}, loaded


@pytest.mark.filterwarnings("ignore:a library's own:RuntimeWarning")  # pytest.warns re-issues it
def test_a_readers_own_warnings_are_data_and_others_pass_through(monkeypatch, tmp_path):
    """vibtool's warnings go into ``Signal.warnings`` (and are said once); a library's are
    shown as they would be without vibtool, and are not data."""

    class Noisy(BaseReader):
        name = "noisy"
        suffixes = (".noisy",)

        def read_table(self, source):
            import warnings

            warnings.warn("a library's own", RuntimeWarning, stacklevel=1)
            warnings.warn("the clock jumps", VibtoolWarning, stacklevel=1)
            return pd.DataFrame({"t": [0.0, 1.0], "y": [1.0, 2.0]})

    monkeypatch.setattr(readers, "_READERS", list(readers.readers()))
    readers.register(Noisy())
    path = tmp_path / "a.noisy"
    path.write_bytes(b"\x00")
    with pytest.warns(VibtoolWarning, match="the clock jumps") as seen:
        signal = read_signal(path, SignalRequest(signal="y"))
    assert signal.warnings == ("the clock jumps",)
    assert [str(w.message) for w in seen if w.category is RuntimeWarning] == ["a library's own"]
    assert [str(w.message) for w in seen].count("the clock jumps") == 1
