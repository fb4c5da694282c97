"""CSV dialects of real robot logs: PlotJuggler exports, ``rostopic echo -p``, preambles.

Each real file in ``../shared/realdata`` (see its SOURCES.md) is read through
vibtool and compared with the same file parsed here with the ``csv`` module;
the stream reader must agree with the offline reader on each.
"""

from __future__ import annotations

import csv
import warnings
from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest
from bag_helpers import realdata
from cli_helpers import assert_clean_error, run
from test_stream_reader import assert_agree, shown

from vibtool.errors import DataError, InputError, VibtoolError
from vibtool.readers import read_signal
from vibtool.readers.tabular.dialects import preamble_rate
from vibtool.readers.tabular.text import read_dialect
from vibtool.series.request import SignalRequest

CSV_FILES = [
    "panda-comanip/symbol17_rec2.csv",
    "panda-comanip/symbol17_rec3.csv",
    "plotjuggler/fake_joints.csv",
    "plotjuggler/motor_data.csv",
    "plotjuggler/simple.csv",
    "plotjuggler/simple_fft.csv",
    "plotjuggler/simple_parse_timestamp.csv",
    "plotjuggler/turtle.csv",
    "tecnalia-force/Trial_3.csv",
]


def real(name: str) -> Path:
    return realdata(name)


def rows(path: Path, delimiter: str = ",") -> tuple[list[str], list[list[str]]]:
    """Header and data rows, cells stripped, as the csv module reads them."""
    with open(path, newline="", encoding="utf-8") as handle:
        table = [[c.strip() for c in row] for row in csv.reader(handle, delimiter=delimiter)]
    return table[0], [r for r in table[1:] if r]


def quiet_read(path: Path, request: SignalRequest):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_signal(path, request)


# --------------------------------------------------------------------------- every file


def test_the_list_covers_every_csv_in_realdata():
    shared = realdata()
    found = {
        str(p.relative_to(shared)) for p in shared.rglob("*.csv") if "_no-license" not in p.parts
    }
    assert found == set(CSV_FILES)


@pytest.mark.parametrize("name", CSV_FILES)
def test_every_real_csv_reads_or_says_what_to_pass(name):
    """With no options: a signal, or one error naming the columns and the flag to pass."""
    path = real(name)
    try:
        signal = quiet_read(path, SignalRequest())
    except VibtoolError as exc:
        message = shown(exc)
        assert "--signal" in message or "--nan" in message, message
        assert "np.float64" not in message
        return
    assert signal.time.size >= 2


@pytest.mark.parametrize(
    ("name", "signal"),
    [
        ("panda-comanip/symbol17_rec2.csv", "Fz"),
        ("plotjuggler/fake_joints.csv", "position0"),
        ("plotjuggler/motor_data.csv", "force"),
        ("plotjuggler/simple.csv", "B"),
        ("plotjuggler/turtle.csv", "/turtle2/cmd_vel/linear/x"),
        ("tecnalia-force/Trial_3.csv", "objectLeftFx"),
    ],
)
@pytest.mark.parametrize("nan", ["error", "drop"])
def test_offline_and_stream_agree_on_real_files(name, signal, nan):
    # Blocks of 4 KiB cut every file into many chunks, at arbitrary places.
    for block in (None, 4096):
        assert_agree(real(name), SignalRequest(signal=signal, nan=nan), block)


# --------------------------------------------------------------------------- PlotJuggler


def test_plotjuggler_export_gives_one_topics_samples():
    path = real("plotjuggler/turtle.csv")
    names, data = rows(path)
    column = names.index("/turtle1/cmd_vel/linear/x")
    sampled = [r for r in data if r[column] != ""]
    signal = quiet_read(path, SignalRequest(signal="/turtle1/cmd_vel/linear/x"))
    assert signal.time_name == "__time"
    # epoch stamps: seconds from the column's first sample, which the summary gives
    start = Decimal(sampled[0][0])
    np.testing.assert_array_equal(signal.time, [float(Decimal(r[0]) - start) for r in sampled])
    assert signal.start_utc_ns == int(start * 10**9)
    np.testing.assert_array_equal(signal.value, [float(r[column]) for r in sampled])
    first = next(k for k, r in enumerate(data, 1) if r[column] == "")
    skipped = len(data) - len(sampled)
    assert skipped > 0 and any(
        n.startswith(f"skipped {skipped} rows where '/turtle1/cmd_vel/linear/x' is empty")
        and f"first is row {first})" in n
        for n in signal.notes
    )


def test_plotjuggler_rows_without_the_signal_are_not_missing_values(tmp_path):
    text = "__time,/a/x,/b/y\n" + "".join(
        f"{100 + k * 0.01!r},{k if k % 2 else ''},{'' if k % 2 else -k}\n" for k in range(40)
    )
    path = tmp_path / "pj.csv"
    path.write_text(text)
    for nan in ("error", "drop", "interpolate"):
        signal = read_signal(path, SignalRequest(signal="/a/x", nan=nan))
        assert signal.value.tolist() == list(range(1, 40, 2))
    assert_agree(path, SignalRequest(signal="/b/y"), block=7)


def test_plotjuggler_text_in_a_cell_is_still_a_bad_value(tmp_path):
    text = "__time,/a/x\n" + "".join(f"{k * 0.01!r},{'oops' if k == 5 else k}\n" for k in range(9))
    path = tmp_path / "pj.csv"
    path.write_text(text)
    off = assert_agree(path, SignalRequest(signal="/a/x"), block=5)
    assert off[1] is DataError and "'oops' at row 6" in off[2] and "--nan drop" in off[2]


def test_empty_cells_elsewhere_are_still_missing_values():
    """Only a PlotJuggler export (time column ``__time``) is sparse by design."""
    with pytest.raises(
        DataError, match=r"'A' has a missing value \(empty cell or NaN\) at row 1.*nan='drop'"
    ):
        read_signal(real("plotjuggler/simple.csv"), SignalRequest(signal="A"))


# --------------------------------------------------------------------------- rostopic echo -p


@pytest.mark.parametrize(
    "key",
    ["position1", "position[1]", "field.position1", "field.position[1]", "FIELD.POSITION1", "12"],
)
def test_rostopic_fields_by_any_name(key):
    path = real("plotjuggler/fake_joints.csv")
    names, data = rows(path)
    signal = quiet_read(path, SignalRequest(signal=key))
    assert signal.name == "field.position1" and signal.time_name == "%time"
    np.testing.assert_array_equal(signal.value, [float(r[names.index(signal.name)]) for r in data])
    ns = np.array([int(r[0]) for r in data])
    # epoch stamps: seconds from the first sample, exact from the integers
    np.testing.assert_array_equal(signal.time, (ns - ns[0]) / 1e9)
    assert signal.start_utc_ns == ns[0]
    assert "time column '%time' read as integer nanoseconds" in signal.notes


@pytest.mark.parametrize(
    "request_",
    [
        SignalRequest(signal="position0", time="field.header.stamp"),
        SignalRequest(signal="position0", time="header.stamp"),
        SignalRequest(signal="position0", time_source="header"),
    ],
)
def test_rostopic_header_stamp_as_the_time(request_):
    path = real("plotjuggler/fake_joints.csv")
    names, data = rows(path)
    signal = quiet_read(path, request_)
    assert signal.time_name == "field.header.stamp"
    stamps = np.array([int(r[names.index("field.header.stamp")]) for r in data])
    np.testing.assert_array_equal(signal.time, (stamps - stamps[0]) / 1e9)
    assert signal.start_utc_ns == stamps[0]
    assert_agree(path, request_, block=8192)


def test_time_source_header_without_a_stamp_column():
    with pytest.raises(InputError, match="time_source='header' needs one header stamp column"):
        read_signal(real("plotjuggler/motor_data.csv"), SignalRequest(time_source="header"))


def test_an_alias_matching_several_columns_is_refused(tmp_path):
    path = tmp_path / "a.csv"
    path.write_text("time,x (m),x [mm]\n0,1,2\n1,2,3\n")
    with pytest.raises(InputError, match=r"'x' could be any of 'x \(m\)', 'x \[mm\]'"):
        read_signal(path, SignalRequest(signal="x"))
    assert read_signal(path, SignalRequest(signal="x [mm]")).value.tolist() == [2.0, 3.0]


# --------------------------------------------------------------------------- preamble, units


def trial3() -> tuple[Path, list[str], list[list[str]]]:
    path = real("tecnalia-force/Trial_3.csv")
    names, data = rows(path, ";")
    return path, names, data


@pytest.mark.parametrize("key", ["2", "objectRightX(m)", "objectRightX", "objectrightx"])
def test_semicolon_preamble_file_by_position_or_name(key):
    path, names, data = trial3()
    signal = quiet_read(path, SignalRequest(signal=key))
    assert signal.name == "objectRightX(m)" and signal.time_name == "time"
    np.testing.assert_array_equal(signal.time, [int(r[0]) / 1000 for r in data])
    np.testing.assert_array_equal(signal.value, [float(r[1]) for r in data])
    assert signal.notes[0] == (
        "time column 'time' read as sample indices in ms (the header says "
        "'Freq 1000 --> Features', a sample rate of 1000 Hz)"
    )


def test_semicolon_preamble_file_force_column():
    path, names, data = trial3()
    signal = quiet_read(path, SignalRequest(signal="objectLeftFx (N)"))
    column = [n.strip() for n in names].index("objectLeftFx (N)")
    values = np.array([float(r[column]) for r in data])
    np.testing.assert_array_equal(signal.value, values)
    assert (signal.value.min(), signal.value.max()) == (values.min(), values.max())
    assert signal.time.size == 7606 and signal.time[-1] == 7.605


def test_preamble_rules():
    dialect = read_dialect("Freq 1000 --> Features: time; x (m); y (m)")
    assert dialect.names == ("time", "x (m)", "y (m)") and dialect.delimiter == ";"
    assert (
        dialect.preamble == "Freq 1000 --> Features" and preamble_rate(dialect.preamble) == 1000.0
    )
    assert (
        preamble_rate(read_dialect("rate: 2 kHz, info: t, x").preamble) is None
    )  # "t" is its own field
    assert preamble_rate(read_dialect("rate = 2 kHz: t;x").preamble) == 2000.0
    # Only a time name after the colon makes a preamble: other names stay whole.
    assert read_dialect("pos: x;time").names == ("pos: x", "time")


def test_preamble_rate_that_is_no_unit_suggests_rate(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text(
        "Freq 500 --> Features: time; x\n" + "".join(f"{k};{k % 3}\n" for k in range(9))
    )
    signal = quiet_read(path, SignalRequest())
    assert "pass --rate 500 if it counts samples" in signal.notes[0]
    by_rate = quiet_read(path, SignalRequest(rate=500.0))
    assert by_rate.time[1] == 1 / 500


def test_preamble_does_not_override_a_given_unit():
    path, _, data = trial3()
    signal = quiet_read(path, SignalRequest(signal="2", time_unit="s"))
    assert signal.time[-1] == float(data[-1][0])
    assert not any("sample indices" in n for n in signal.notes)


# --------------------------------------------------------------------------- end to end


def test_cli_reads_the_semicolon_file_by_position():
    path = real("tecnalia-force/Trial_3.csv")
    proc = run("analyze", path, "--signal", "2", "--format", "csv")
    assert proc.returncode == 0, proc.stderr.decode()
    out = proc.stdout.decode().splitlines()
    assert out[0] == "time,value,index_raw,index,eta" and len(out) == 1 + 7606
    assert out[2].startswith("0.001,-0.016289,")
    assert "read as sample indices in ms" in proc.stderr.decode()
    stream = run("analyze", path, "--signal", "2", "--format", "csv", "--stream")
    assert stream.returncode == 0 and stream.stdout == proc.stdout


def test_cli_plotjuggler_and_rostopic_files():
    proc = run(
        "analyze",
        real("plotjuggler/turtle.csv"),
        "--signal",
        "/turtle1/cmd_vel/linear/x",
        "--format",
        "csv",
        "--narrow-window",  # 33.3 Hz: T_s is exactly the default T_n of 0.03 s
        "0.06",
    )
    assert proc.returncode == 0, proc.stderr.decode()
    assert "Note: skipped 207 rows" in proc.stderr.decode()
    proc = run(
        "analyze", real("plotjuggler/fake_joints.csv"), "--signal", "position[0]", "--format", "csv"
    )
    assert proc.returncode == 0, proc.stderr.decode()
    err = proc.stderr.decode()
    assert "Warning:" in err and "8 gaps" in err and "--resample" in err


def test_cli_repeated_rows_suggest_dedupe(tmp_path):
    path = tmp_path / "twice.csv"
    rows_ = [f"{k * 0.002!r},{k % 5}" for k in range(400)]
    path.write_text("t,y\n" + "\n".join(r for row in rows_ for r in (row, row)) + "\n")
    for stream in ([], ["--stream"]):
        line = assert_clean_error(run("analyze", path, "--format", "csv", *stream))
        assert "repeats at row 2" in line and "pass --dedupe" in line
        proc = run("analyze", path, "--format", "csv", "--dedupe", *stream)
        assert proc.returncode == 0, proc.stderr.decode()
        assert len(proc.stdout.decode().splitlines()) == 401
        assert "dropped 400 repeated samples" in proc.stderr.decode()


def test_short_rows_with_huge_whole_numbers_and_gaps_are_read_without_a_traceback(tmp_path):
    # the exact-integer re-read (usecols) is stricter about short rows than the first read
    path = tmp_path / "short.csv"
    rows = [
        "0.001 0.0 1e300",
        "0.003 0.0 NA",
        *(f"{0.005 + 0.002 * k!r} 0.0 0.0" for k in range(20)),
    ]
    path.write_text('"time" Fx (N) "other"\n\n' + "\n".join(rows) + "\n")
    proc = run("analyze", path, "--signal", "Fx", "--rate", "500", "--format", "csv")
    assert b"Traceback" not in proc.stderr
    assert proc.returncode in (0, 2), proc.stderr.decode()
