"""Tests of vibtool.series: column choice, time parsing, NaN policy, timing checks.

Names are read as the readers read them (:data:`vibtool.series.columns.LOG_NAMING`).
"""

from __future__ import annotations

import re
import warnings
from functools import partial
from typing import Any

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vibtool.errors import DataError, InputError, VibtoolWarning
from vibtool.series import clock, columns, whole
from vibtool.series.columns import LOG_NAMING, TIME_COLUMN_NAMES, ColumnNaming
from vibtool.series.request import Signal, SignalRequest
from vibtool.series.whole import signal_from_plain

SRC = "log.csv"

# The series functions with the naming the readers give them.
SampleBuilder = partial(whole.SampleBuilder, naming=LOG_NAMING)
signal_from_frame = partial(whole.signal_from_frame, naming=LOG_NAMING)
choose_columns = partial(columns.choose_columns, naming=LOG_NAMING)
header_columns = partial(columns.header_columns, naming=LOG_NAMING)


def parse_time_unit(
    column: pd.Series, unit: str = "auto", *, naming: ColumnNaming = LOG_NAMING, **options: Any
) -> tuple[np.ndarray, str, str | None]:
    """Seconds, unit and note of a time column, read with the naming the readers give."""
    read = clock.read_time_column(column, unit, naming=naming, **options)
    return read.seconds, read.unit, read.note


def parse_time(
    column: pd.Series, unit: str = "auto", **options: Any
) -> tuple[np.ndarray, str | None]:
    seconds, _, note = parse_time_unit(column, unit, **options)
    return seconds, note


is_time_name = LOG_NAMING.is_time_name


def cli(problem: Exception | Warning) -> str:
    """The message of an error or warning as the command line shows it (flags for arguments)."""
    return problem.spelled(lambda name: "--" + name.replace("_", "-"))  # type: ignore[union-attr]


def uniform_frame(n: int = 50, rate: float = 100.0, **extra) -> pd.DataFrame:
    t = np.arange(n) / rate
    return pd.DataFrame({"time": t, "velocity": np.sin(t), **extra})


def read(frame: pd.DataFrame, **request) -> Signal:
    return signal_from_frame(frame, SignalRequest(**request), source=SRC)


# --------------------------------------------------------------------------- request


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"time": "t", "rate": 100.0}, ["--time", "--rate", "not both"]),
        ({"time_unit": "hours"}, ["'hours'", "auto", "datetime"]),
        ({"nan": "ignore"}, ["'ignore'", "drop", "interpolate"]),
        ({"rate": 0.0}, ["--rate", "positive"]),
        ({"rate": float("nan")}, ["--rate"]),
    ],
)
def test_request_rejects_bad_options(kwargs, words):
    with pytest.raises(InputError) as info:
        SignalRequest(**kwargs)
    for word in words:
        assert word in cli(info.value)


# --------------------------------------------------------------------------- columns


def test_signal_by_exact_name_case_insensitive_name_and_position():
    frame = uniform_frame(force=np.ones(50))
    assert read(frame, signal="velocity").name == "velocity"
    assert read(frame, signal="VELOCITY").name == "velocity"
    assert read(frame, signal="3").name == "force"
    assert read(frame, signal=" force ").name == "force"


def test_exact_name_beats_position():
    frame = pd.DataFrame({"time": [0.0, 1.0, 2.0], "2": [5.0, 6.0, 7.0], "x": [1.0, 2.0, 3.0]})
    assert read(frame, signal="2").name == "2"


def test_ambiguous_case_insensitive_name():
    frame = pd.DataFrame({"t": [0.0, 1.0], "Force": [1.0, 2.0], "FORCE": [3.0, 4.0]})
    with pytest.raises(InputError, match="several columns") as info:
        read(frame, signal="force")
    assert "'Force'" in str(info.value) and "'FORCE'" in str(info.value)


def test_unknown_column_lists_columns_and_suggests():
    frame = uniform_frame(force=np.ones(50))
    with pytest.raises(InputError) as info:
        read(frame, signal="velo")
    message = str(info.value)
    for name in ("'time'", "'velocity'", "'force'", "did you mean", SRC):
        assert name in message


def test_position_out_of_range():
    with pytest.raises(InputError, match="position 9 is out of range.*3 columns"):
        read(uniform_frame(force=np.ones(50)), signal="9")
    with pytest.raises(InputError, match="positions start at 1"):
        read(uniform_frame(), signal="0")


def test_one_numeric_column_is_picked():
    frame = uniform_frame(label=["a"] * 50)
    signal = read(frame)
    assert signal.name == "velocity" and signal.time_name == "time"


def test_several_numeric_columns_need_signal_flag():
    with pytest.raises(InputError) as info:
        read(uniform_frame(force=np.ones(50), torque=np.ones(50)))
    message = str(info.value)
    assert "signal='NAME'" in message and "--signal NAME" in cli(info.value)
    assert "'velocity'" in message and "'force'" in message and "'torque'" in message
    assert "'time'" not in message.split(":", 1)[1]


def test_no_numeric_column():
    frame = pd.DataFrame({"time": [0.0, 1.0], "label": ["a", "b"]})
    with pytest.raises(InputError, match="no numeric column.*signal='NAME'"):
        read(frame)


def test_text_signal_column_is_refused():
    frame = pd.DataFrame({"time": [0.0, 1.0], "label": ["joint_0", "joint_1"]})
    with pytest.raises(InputError, match="'label' holds text such as 'joint_0'"):
        read(frame, signal="label")


@pytest.mark.parametrize("name", TIME_COLUMN_NAMES + ("TIME", "Timestamp"))
def test_time_column_found_by_name(name):
    frame = pd.DataFrame({"y": np.arange(5.0), name: np.arange(5) / 10.0})
    signal = read(frame)
    assert signal.time_name == name and signal.name == "y"


@pytest.mark.parametrize(
    ("name", "unit"),
    [
        ("time_ms", "ms"),
        ("time [s]", "s"),
        ("t (us)", "us"),
        ("stamp_ns", "ns"),
        ("Timestamp(ms)", "ms"),
        ("TIME_S", "s"),
        ("t_µs", "us"),
    ],
)
def test_time_column_with_a_unit_is_found_and_its_unit_used(name, unit):
    assert is_time_name(name)
    frame = pd.DataFrame({"y": np.arange(5.0), name: np.arange(5) * 10})
    signal = read(frame)
    assert signal.time_name == name
    scale = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}[unit]
    np.testing.assert_allclose(signal.time, np.arange(5) * 10 * scale)


@pytest.mark.parametrize("name", ["ts", "position_s", "times", "dt_ms", "speed (s)"])
def test_other_names_with_a_unit_are_not_time(name):
    assert not is_time_name(name)


def test_exact_time_name_beats_one_with_a_unit():
    frame = pd.DataFrame({"time_ms": np.arange(5.0), "t": np.arange(5) / 10.0, "y": np.ones(5)})
    assert read(frame, signal="y").time_name == "t"


def test_header_columns_decide_what_names_can():
    names = ["time", "a", "b"]
    assert header_columns(names, SignalRequest(signal="b"), source=SRC) == ("b", "time")
    assert header_columns(names, SignalRequest(), source=SRC) == (None, "time")
    assert header_columns(names, SignalRequest(rate=5.0), source=SRC) == (None, None)
    with pytest.raises(InputError, match="no signal column 'c'"):
        header_columns(names, SignalRequest(signal="c"), source=SRC)
    with pytest.raises(InputError, match="no time column"):
        header_columns(["a", "b"], SignalRequest(signal="a"), source=SRC)
    with pytest.raises(InputError, match="no column to use as the signal"):
        header_columns(["time"], SignalRequest(), source=SRC)


def test_time_column_by_flag_name_and_position():
    frame = pd.DataFrame({"clock": np.arange(5) / 10.0, "y": np.arange(5.0)})
    assert read(frame, time="clock").time_name == "clock"
    assert read(frame, time="1").time_name == "clock"
    assert read(frame, time="CLOCK").time_name == "clock"


def test_no_time_column_suggests_time_and_rate():
    frame = pd.DataFrame({"clock": np.arange(5) / 10.0, "y": np.arange(5.0)})
    with pytest.raises(InputError) as info:
        read(frame, signal="y")
    message = cli(info.value)
    assert "--time NAME" in message and "--rate HZ" in message and "'clock'" in message


def test_signal_cannot_be_the_time_column():
    with pytest.raises(InputError, match="is the time column"):
        read(uniform_frame(), signal="time")


def test_rate_synthesises_times_and_hides_time_column():
    frame = uniform_frame(n=10, rate=3.0)
    signal = read(frame, rate=250.0)
    np.testing.assert_array_equal(signal.time, np.arange(10) / 250.0)
    assert signal.name == "velocity" and signal.time_name is None
    assert any("ignored time column 'time'" in note for note in signal.notes)
    assert any("250 Hz" in note for note in signal.notes)


def test_rate_without_any_time_column():
    signal = read(pd.DataFrame({"y": [1.0, 2.0, 3.0]}), rate=10.0)
    np.testing.assert_allclose(signal.time, [0.0, 0.1, 0.2])


def test_choose_columns_without_types_for_streams():
    names = ["time", "velocity"]
    assert choose_columns(names, SignalRequest(), source=SRC) == ("velocity", "time")
    with pytest.raises(InputError, match="2 columns besides the time"):
        choose_columns(["t", "a", "b"], SignalRequest(), source=SRC)
    assert choose_columns(names, SignalRequest(rate=5.0), source=SRC) == ("velocity", None)


def test_non_string_column_names():
    frame = pd.DataFrame({0: [0.0, 0.1, 0.2], 1: [1.0, 2.0, 3.0]})
    signal = read(frame, time="0", signal="1")
    assert signal.name == "1" and signal.time_name == "0"


# --------------------------------------------------------------------------- parse_time


def test_float_seconds():
    seconds, note = parse_time(pd.Series([0.0, 0.5, 1.0]), "auto", name="t")
    np.testing.assert_array_equal(seconds, [0.0, 0.5, 1.0])
    assert note is None


def test_integer_seconds_note_says_how_to_override():
    seconds, note = parse_time(pd.Series([0, 1, 2, 3]), "auto", name="t")
    np.testing.assert_array_equal(seconds, [0.0, 1.0, 2.0, 3.0])
    assert "read as seconds" in note and "--time-unit" in note


def test_integer_nanoseconds_by_step_and_by_size():
    stamps = pd.Series(np.array([0, 1_000_000, 2_000_000, 3_000_000], dtype=np.int64))
    seconds, note = parse_time(stamps, "auto", name="stamp")
    np.testing.assert_allclose(seconds, [0.0, 0.001, 0.002, 0.003])
    assert "'stamp'" in note and "nanoseconds" in note
    epoch = pd.Series(np.array([1486559106139796569, 1486559106140360682], dtype=np.int64))
    seconds, note = parse_time(epoch, "auto", name="%time")
    assert "nanoseconds" in note
    # Whole and fractional seconds are split before dividing, so the step keeps
    # its microseconds even at epoch magnitudes.
    assert seconds[0] == pytest.approx(1486559106.1397966, abs=1e-6)
    assert np.diff(seconds)[0] == pytest.approx(564113e-9, abs=5e-7)


def test_integer_nanoseconds_with_gaps():
    stamps = pd.Series([1_000_000_000, None, 3_000_000_000], dtype="Int64")
    seconds, _ = parse_time(stamps, "ns", name="t")
    assert seconds[0] == 1.0 and np.isnan(seconds[1]) and seconds[2] == 3.0


@pytest.mark.parametrize(("unit", "scale"), [("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)])
def test_explicit_units(unit, scale):
    seconds, _ = parse_time(pd.Series([0, 10, 20]), unit, name="t")
    np.testing.assert_allclose(seconds, np.array([0, 10, 20]) * scale)
    seconds, _ = parse_time(pd.Series([0.0, 10.5]), unit, name="t")
    np.testing.assert_allclose(seconds, np.array([0.0, 10.5]) * scale)


@pytest.mark.parametrize(
    ("name", "scale"), [("time_ms", 1e-3), ("t [us]", 1e-6), ("stamp(ns)", 1e-9), ("time_s", 1.0)]
)
def test_unit_written_in_the_name(name, scale):
    seconds, _ = parse_time(pd.Series([0, 10, 20]), "auto", name=name)
    np.testing.assert_allclose(seconds, np.array([0, 10, 20]) * scale)


def test_iso_datetimes_with_and_without_zone():
    text = pd.Series(["2021-01-20T10:11:32Z", "2021-01-20T10:11:32.5+00:00", "2021-01-20 10:11:33"])
    seconds, note = parse_time(text, "auto", name="stamp")
    start = pd.Timestamp("2021-01-20T10:11:32Z").timestamp()
    np.testing.assert_allclose(seconds, [start, start + 0.5, start + 1.0])
    assert "'stamp'" in note and "1970-01-01 UTC" in note


def test_offset_datetimes_become_utc():
    seconds, _ = parse_time(pd.Series(["2021-01-20T12:00:00+02:00"]), "datetime", name="t")
    assert seconds[0] == pd.Timestamp("2021-01-20T10:00:00Z").timestamp()


def test_non_iso_datetimes_fall_back_to_mixed_parsing():
    seconds, _ = parse_time(
        pd.Series(["01/20/2021 10:11:32.332", "01/20/2021 10:11:32.532"]), "auto", name="t"
    )
    assert np.diff(seconds)[0] == pytest.approx(0.2, abs=1e-6)


def test_datetime_dtype_columns():
    stamps = pd.Series(
        pd.to_datetime(["2024-05-01 00:00:00", "2024-05-01 00:00:00.25"], format="ISO8601")
    )
    seconds, note = parse_time(stamps, "auto", name="t")
    assert seconds[1] - seconds[0] == pytest.approx(0.25)
    assert seconds[0] == pd.Timestamp("2024-05-01", tz="UTC").timestamp()
    assert note is not None
    aware = stamps.dt.tz_localize("Europe/Paris")
    seconds_aware, _ = parse_time(aware, "datetime", name="t")
    assert seconds_aware[0] == seconds[0] - 7200  # Paris is UTC+2 in May


def test_timedelta_columns():
    seconds, _ = parse_time(pd.Series(pd.to_timedelta([0, 500], unit="ms")), "auto", name="t")
    np.testing.assert_allclose(seconds, [0.0, 0.5])


def test_unit_that_does_not_fit_the_column():
    with pytest.raises(DataError, match="holds numbers, not dates"):
        parse_time(pd.Series([1.0, 2.0]), "datetime", name="t")
    with pytest.raises(DataError, match="time_unit='datetime'"):
        parse_time(pd.Series(pd.to_datetime(["2024-05-01"])), "ms", name="t")
    with pytest.raises(DataError, match="true/false"):
        parse_time(pd.Series([True, False]), "auto", name="t")


def test_unparseable_time_gives_row_number():
    text = pd.Series(["2021-01-20T10:00:00", "2021-01-20T10:00:01", "soon", "2021-01-20T10:00:03"])
    frame = pd.DataFrame({"stamp": text, "y": [1.0, 2.0, 3.0, 4.0]})
    with pytest.raises(DataError) as info:
        read(frame, time="stamp")
    assert "row 3" in str(info.value) and "'soon'" in str(info.value)
    seconds, _ = parse_time(text, "auto", name="stamp")
    assert np.isnan(seconds[2]) and np.isfinite(seconds[[0, 1, 3]]).all()


def test_nothing_parses_is_an_error():
    with pytest.raises(DataError, match="row 1"):
        parse_time(pd.Series(["a", "b"]), "auto", name="t")


def test_missing_time_cells_are_nan_not_errors():
    seconds, _ = parse_time(pd.Series(["0.0", "", None, "0.3"]), "auto", name="t")
    assert np.isnan(seconds[1:3]).all() and seconds[3] == 0.3


# --------------------------------------------------------------------------- NaN policy


def frame_with_gap() -> pd.DataFrame:
    y = np.arange(10, dtype=float)
    y[4] = np.nan
    y[6] = np.inf
    return pd.DataFrame({"t": np.arange(10) / 10.0, "y": y})


def test_nan_error_names_first_row_value_and_fixes():
    with pytest.raises(DataError) as info:
        read(frame_with_gap())
    message = cli(info.value)
    assert "row 5" in message and "'y'" in message and "missing value" in message
    assert "2 bad rows" in message
    assert "--nan drop" in message and "--nan interpolate" in message
    assert "nan='drop'" in str(info.value) and "nan='interpolate'" in str(info.value)


def test_non_numeric_signal_text_is_quoted():
    frame = pd.DataFrame({"t": [0.0, 0.1, 0.2, 0.3], "y": ["1.0", "2.0", "oops", "4.0"]})
    with pytest.raises(DataError, match=r"the text 'oops' at row 3"):
        read(frame)
    signal = read(frame, nan="interpolate")
    np.testing.assert_allclose(signal.value, [1.0, 2.0, 3.0, 4.0])


def test_inf_is_reported_as_value():
    frame = pd.DataFrame({"t": [0.0, 0.1, 0.2], "y": [1.0, np.inf, 2.0]})
    with pytest.raises(DataError, match="inf at row 2"):
        read(frame)


def test_nan_drop_removes_rows():
    with pytest.warns(VibtoolWarning):  # the dropped rows leave gaps
        signal = read(frame_with_gap(), nan="drop")
    np.testing.assert_allclose(signal.value, [0, 1, 2, 3, 5, 7, 8, 9])
    np.testing.assert_allclose(signal.time, [0, 0.1, 0.2, 0.3, 0.5, 0.7, 0.8, 0.9])
    assert any("dropped 2 rows" in n and "row 5" in n for n in signal.notes)


def test_nan_drop_leaves_gaps_that_count_as_jitter():
    with pytest.warns(VibtoolWarning, match="resample=True"):
        read(frame_with_gap(), nan="drop", resample=False)


def test_nan_interpolate_fills_inside_and_drops_edges():
    y = np.array([np.nan, 1.0, 2.0, np.nan, np.nan, 5.0, 6.0, np.nan])
    frame = pd.DataFrame({"t": np.arange(8) / 10.0, "y": y})
    signal = read(frame, nan="interpolate")
    np.testing.assert_allclose(signal.value, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    np.testing.assert_allclose(signal.time, np.arange(1, 7) / 10.0)
    assert any("interpolated 2" in n and "row 4" in n for n in signal.notes)
    assert any("dropped 2 rows" in n for n in signal.notes)


def test_bad_times_are_reported_then_dropped():
    frame = pd.DataFrame({"t": ["0.0", "0.1", "", "0.3", "0.4"], "y": [1.0, 2.0, 3.0, 4.0, 5.0]})
    with pytest.raises(DataError) as info:
        read(frame)
    assert "time column 't'" in str(info.value) and "row 3" in str(info.value)
    assert "interpolate" not in str(info.value)
    with pytest.warns(VibtoolWarning):
        signal = read(frame, nan="interpolate")
    np.testing.assert_allclose(signal.time, [0.0, 0.1, 0.3, 0.4])
    np.testing.assert_allclose(signal.value, [1.0, 2.0, 4.0, 5.0])


def test_interpolate_needs_two_finite_values():
    frame = pd.DataFrame({"t": [0.0, 0.1, 0.2], "y": [np.nan, 1.0, np.nan]})
    with pytest.raises(DataError, match="only 1 finite"):
        read(frame, nan="interpolate")


# --------------------------------------------------------------------------- timing


def test_non_increasing_time_gives_rows_and_both_times():
    frame = pd.DataFrame({"t": [0.0, 0.1, 0.2, 0.15, 0.4], "y": np.ones(5)})
    with pytest.raises(DataError) as info:
        read(frame)
    message = str(info.value)
    assert "row 4" in message and "row 3" in message
    assert "0.15" in message and "0.2" in message and "strictly increase" in message


def test_duplicate_time():
    frame = pd.DataFrame({"t": [0.0, 0.1, 0.1, 0.3], "y": np.ones(4)})
    with pytest.raises(DataError, match="repeats at row 3"):
        read(frame)


def test_row_numbers_survive_dropping():
    frame = pd.DataFrame({"t": [0.0, 0.1, np.nan, 0.3, 0.25], "y": np.ones(5)})
    with pytest.raises(DataError, match="row 5.*row 4"):
        read(frame, nan="drop")


def test_too_few_samples():
    with pytest.raises(DataError, match="1 usable samples.*at least 2"):
        read(pd.DataFrame({"t": [0.0], "y": [1.0]}))
    with pytest.raises(DataError, match="0 usable"):
        read(pd.DataFrame({"t": [0.0, 0.1], "y": [np.nan, np.nan]}), nan="drop")


def test_header_only_frame():
    with pytest.raises(DataError, match="has a header but no data rows"):
        read(pd.DataFrame({"t": [], "y": []}))


def test_jitter_warning_names_row_and_resample():
    t = np.arange(20) / 100.0
    t[7] += 0.002  # 20% of T_s
    frame = pd.DataFrame({"t": t, "y": np.ones(20)})
    with pytest.warns(VibtoolWarning) as record:
        read(frame)
    message = cli(record[0].message)
    assert "row 8" in message and "--resample" in message and "0.012" in message


def test_small_jitter_is_quiet():
    t = np.arange(20) / 100.0 + np.tile([0.0, 0.0002], 10)  # 4% of T_s
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read(pd.DataFrame({"t": t, "y": np.ones(20)}))


def test_resample_puts_samples_on_a_uniform_grid():
    t = np.array([0.0, 0.01, 0.02, 0.034, 0.04, 0.05])
    frame = pd.DataFrame({"t": t, "y": 2.0 * t})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        signal = read(frame, resample=True)
    np.testing.assert_allclose(signal.time, np.arange(6) * 0.01, atol=1e-15)
    np.testing.assert_allclose(signal.value, 2.0 * signal.time, atol=1e-12)
    assert any("resampled 6 samples" in n and "100 Hz" in n for n in signal.notes)


def test_arrays_are_contiguous_float64():
    frame = pd.DataFrame({"t": np.arange(5, dtype=np.int64), "y": np.arange(5, dtype=np.int32)})
    signal = read(frame)
    for array in (signal.time, signal.value):
        assert array.dtype == np.float64 and array.flags.c_contiguous
    assert signal.source == SRC


def test_first_bad_row_wins():
    frame = pd.DataFrame({"t": [0.0, 0.1, 0.05, 0.3, 0.4], "y": [1.0, 2.0, 3.0, np.nan, 5.0]})
    with pytest.raises(DataError, match="backwards at row 3"):
        read(frame)
    frame = pd.DataFrame({"t": [0.0, 0.1, 0.2, 0.3, 0.25], "y": [1.0, np.nan, 3.0, 4.0, 5.0]})
    with pytest.raises(DataError, match="'y' has a missing value .*at row 2"):
        read(frame)


def test_negative_zero_is_zero():
    """'-0' is 0 in an integer column and -0.0 in a float one; both read as 0.0."""
    signal = read(pd.DataFrame({"t": [-0.0, 1.0], "y": [-0.0, 2.5]}))
    assert np.signbit(signal.time).sum() == 0 and np.signbit(signal.value).sum() == 0


def test_integer_and_float_cells_give_the_same_seconds():
    """A cell's seconds do not depend on whether its column was read as ints or floats."""
    ints = pd.Series(np.array([0, 1_234_567_891, 987_654_321_987], dtype=np.int64))
    for unit in ("ms", "us", "ns"):
        a, _, _ = parse_time_unit(ints, unit, name="t")
        b, _, _ = parse_time_unit(ints.astype(np.float64), unit, name="t")
        c, _, _ = parse_time_unit(ints.astype("Int64"), unit, name="t")
        assert a.tobytes() == b.tobytes() == c.tobytes()


def test_big_integer_times_stay_exact_with_gaps():
    big = pd.Series([1_700_000_000_123_456_789, None, 1_700_000_000_123_456_790], dtype="Int64")
    seconds, _, _ = parse_time_unit(big, "ns", name="t")
    assert seconds[2] - seconds[0] == pytest.approx(1e-9, abs=3e-7)
    exact, _, _ = parse_time_unit(big.dropna().astype(np.int64), "ns", name="t")
    assert seconds[[0, 2]].tobytes() == exact.tobytes()


def test_chunk_after_the_first_is_read_cell_by_cell():
    """Later chunks may be all bad cells: NaN for the NaN policy, not column errors."""
    text = pd.Series(["a", "b"])
    seconds, _, _ = parse_time_unit(text, "s", name="t", column_checks=False)
    assert np.isnan(seconds).all()
    with pytest.raises(DataError, match="row 1"):
        parse_time_unit(text, "s", name="t")
    empty = pd.Series([np.nan, np.nan])
    seconds, _, _ = parse_time_unit(empty, "datetime", name="t", column_checks=False)
    assert np.isnan(seconds).all()


def test_builder_across_chunks_checks_order_and_counts_rows():
    builder = SampleBuilder(SignalRequest(signal="y", nan="drop"), source=SRC)
    first = builder.add_frame(pd.DataFrame({"t": [0.0, 0.1, np.nan], "y": [1.0, 2.0, 3.0]}))
    assert first.rows.tolist() == [1, 2] and builder.unit == "s"
    later = builder.add_frame(pd.DataFrame({"t": ["0.2", "x"], "y": ["4", "5"]}))
    assert later.rows.tolist() == [4] and later.t.tolist() == [0.2]
    builder.add_numbers(np.array([0.3]), np.array([6.0]))
    with pytest.raises(DataError, match=r"repeats at row 7: t = 0\.3 s after t = 0\.3 s at row 6"):
        builder.add_numbers(np.array([0.3]), np.array([7.0]))
    assert builder.notes == [
        "dropped 2 rows with missing or non-numeric values (the first is row 3)"
    ]


def test_builder_from_names_alone_decides_like_a_table():
    for name, times in (("time", [0.0, 0.5]), ("stamp_ms", [0.0, 2.0])):
        frame = pd.DataFrame({name: times, "y": [1.0, 2.0]})
        table = SampleBuilder(SignalRequest(), source=SRC)
        table.add_frame(frame)
        names = SampleBuilder(SignalRequest(), source=SRC)
        names.start_numbers([name, "y"], np.array(times))
        assert (names.signal_name, names.time_name, names.unit, names.notes) == (
            table.signal_name,
            table.time_name,
            table.unit,
            table.notes,
        )
    with pytest.raises(ValueError, match="whole-number"):
        SampleBuilder(SignalRequest(), source=SRC).start_numbers(["t", "y"], np.array([0.0, 1.0]))


@settings(max_examples=50, deadline=None)
@given(
    ys=st.lists(st.one_of(st.floats(-1e6, 1e6), st.just(float("nan"))), min_size=2, max_size=80),
    cuts=st.lists(st.integers(0, 80), max_size=6),
    nan=st.sampled_from(["error", "drop"]),
)
def test_chunked_builder_equals_one_table(ys, cuts, nan):
    frame = pd.DataFrame({"t": np.arange(len(ys)) / 10.0, "y": ys})
    request = SignalRequest(signal="y", nan=nan)

    def run(bounds):
        builder = SampleBuilder(request, source=SRC)
        try:
            parts = [
                builder.add_frame(frame.iloc[a:b].reset_index(drop=True))
                for a, b in zip(bounds[:-1], bounds[1:], strict=True)
            ]
        except DataError as exc:
            return re.sub(r" \(\d+ bad rows in all\)", "", str(exc))
        return (
            np.concatenate([p.t for p in parts]).tobytes(),
            np.concatenate([p.y for p in parts]).tobytes(),
            builder.notes,
        )

    bounds = sorted({0, len(ys), *[c for c in cuts if 0 < c < len(ys)]})
    assert run(bounds) == run([0, len(ys)])


# --------------------------------------------------------------------------- properties


steps = st.floats(min_value=1e-4, max_value=10.0, allow_nan=False)
values = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)


@settings(max_examples=50, deadline=None)
@given(step=steps, start=st.floats(-1e3, 1e3), ys=st.lists(values, min_size=2, max_size=60))
def test_clean_uniform_input_passes_through(step, start, ys):
    t = start + np.arange(len(ys)) * step
    signal = read(pd.DataFrame({"time": t, "y": ys}))
    np.testing.assert_array_equal(signal.time, t)
    np.testing.assert_array_equal(signal.value, ys)
    assert signal.notes == ()


@settings(max_examples=50, deadline=None)
@given(data=st.lists(st.tuples(values, st.booleans()), min_size=4, max_size=60))
def test_drop_equals_manual_filter_and_interpolate_is_finite(data):
    y = np.array([v for v, _ in data])
    bad = np.array([b for _, b in data])
    y[bad] = np.nan
    t = np.arange(y.size) / 50.0
    frame = pd.DataFrame({"t": t, "y": y})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", VibtoolWarning)
        if (~bad).sum() < 2:
            with pytest.raises(DataError):
                read(frame, nan="drop")
            return
        dropped = read(frame, nan="drop")
        filled = read(frame, nan="interpolate")
    np.testing.assert_array_equal(dropped.value, y[~bad])
    np.testing.assert_array_equal(dropped.time, t[~bad])
    assert np.isfinite(filled.value).all()
    good = np.flatnonzero(~bad)
    inner = t[good[0] : good[-1] + 1]
    np.testing.assert_array_equal(filled.time, inner)
    np.testing.assert_allclose(filled.value, np.interp(inner, t[~bad], y[~bad]))


# --------------------------------------------------------------------------- duplicates, gaps


def test_dedupe_drops_exact_repeats_and_notes_them():
    frame = pd.DataFrame({"t": [0.0, 0.1, 0.1, 0.1, 0.2, 0.3, 0.3], "y": [1, 2, 2, 2, 3, 4, 4.0]})
    with pytest.raises(DataError) as info:
        read(frame)
    assert "repeats at row 3" in str(info.value) and "same value 2.0" in str(info.value)
    assert "pass --dedupe" in cli(info.value) and "pass dedupe=True" in str(info.value)
    signal = read(frame, dedupe=True)
    assert signal.time.tolist() == [0.0, 0.1, 0.2, 0.3]
    assert signal.value.tolist() == [1.0, 2.0, 3.0, 4.0]
    assert signal.notes == (
        "dropped 3 repeated samples (--dedupe: the same time and value as the sample "
        "before; the first is row 3)",
    )


def test_repeated_time_with_another_value_stays_an_error():
    frame = pd.DataFrame({"t": [0.0, 0.1, 0.1, 0.2], "y": [1.0, 2.0, 5.0, 3.0]})
    for dedupe in (False, True):
        with pytest.raises(DataError) as info:
            read(frame, dedupe=dedupe)
        message = cli(info.value)
        assert "repeats at row 3" in message and "different value (2.0, then 5.0)" in message
        assert "--dedupe drops only repeats" in message and "sort the log" in message


def test_dedupe_keeps_a_repeated_value_at_a_new_time():
    frame = pd.DataFrame({"t": [0.0, 0.1, 0.2], "y": [1.0, 1.0, 1.0]})
    assert read(frame, dedupe=True).time.size == 3


def test_dedupe_after_nan_drop_compares_kept_samples():
    frame = pd.DataFrame({"t": [0.0, 0.1, np.nan, 0.1, 0.2], "y": [1.0, 2.0, 9.0, 2.0, 3.0]})
    signal = read(frame, nan="drop", dedupe=True)
    assert signal.time.tolist() == [0.0, 0.1, 0.2]
    assert any("first is row 4" in n and "repeated" in n for n in signal.notes)


def test_time_going_backwards_does_not_suggest_dedupe():
    frame = pd.DataFrame({"t": [0.0, 0.2, 0.1], "y": [1.0, 2.0, 2.0]})
    with pytest.raises(DataError, match="goes backwards at row 3") as info:
        read(frame, dedupe=True)
    assert "dedupe" not in str(info.value)


def test_gaps_are_counted_in_the_one_jitter_warning():
    t = np.arange(100) * 0.01
    t[40:] += 0.05  # a gap of 6 T_s before row 41
    t[70:] += 0.01  # a gap of 2 T_s before row 71
    frame = pd.DataFrame({"t": t, "y": np.ones(100)})
    with pytest.warns(VibtoolWarning) as record:
        read(frame)
    assert len(record) == 1
    message = cli(record[0].message)
    assert "2 gaps (steps longer than 1.5 T_s" in message
    assert "the largest is 0.06 s (6 T_s) before row 41 (0.45 s in)" in message
    assert (
        "the first before row 41" in message
        and "--resample to interpolate onto a uniform grid" in message
    )


def test_steps_up_to_one_and_a_half_periods_are_jitter_not_gaps():
    t = np.arange(50) * 0.125  # binary fractions: the 1.5 T_s step is exact
    t[20:] += 0.0625
    with pytest.warns(VibtoolWarning) as record:
        read(pd.DataFrame({"t": t, "y": np.ones(50)}))
    message = str(record[0].message)
    assert "gap" not in message and "the step before row 21 (2.5625 s in) is 0.1875 s" in message


def test_one_gap_and_a_worse_short_step():
    t = np.arange(60) * 0.01
    t[10:] += 0.007  # 1.7 T_s before row 11: a gap, 0.7 T_s off
    t[30:] -= 0.0099  # 0.01 T_s before row 31: not a gap, but 0.99 T_s off
    with pytest.warns(VibtoolWarning) as record:
        read(pd.DataFrame({"t": t, "y": np.ones(60)}))
    message = str(record[0].message)
    assert "1 gap (steps longer" in message and "0.017 s (1.7 T_s) before row 11" in message
    assert "the first" not in message
    assert re.search(r"the most irregular step is 0\.0001\d* s before row 31", message)


# --------------------------------------------------------------------------- arrays without pandas


def _outcome(make):
    """What a signal builder gives: the signal and its warnings, or the error's text."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            got = make()
        except (DataError, InputError) as exc:
            return ("error", type(exc).__name__, str(exc))
    return (
        "ok",
        got.time.tobytes(),
        got.value.tobytes(),
        got.name,
        got.notes,
        [str(w.message) for w in caught],
    )


@given(
    steps=st.lists(
        st.sampled_from([0.0, 0.002, 0.002, 0.002, 0.005, -0.001]), min_size=1, max_size=40
    ),
    values=st.lists(st.sampled_from([0.0, -0.0, 1.5, 1.5, -2.25, 1e300]), min_size=41, max_size=41),
    dedupe=st.booleans(),
    resample=st.booleans(),
)
@settings(deadline=None)
def test_signal_from_plain_is_signal_from_frame(steps, values, dedupe, resample):
    # Bags hand their samples over as arrays; the result, notes, warnings and errors
    # must be those of the same samples as a two-column table.
    t = np.concatenate(([0.0], np.cumsum(steps)))
    y = np.asarray(values[: t.size])
    name = "/wrench.wrench.force.x"
    request = SignalRequest(
        signal=name, time="time", time_unit="s", dedupe=dedupe, resample=resample
    )
    frame = pd.DataFrame({"time": t, name: y})
    by_frame = _outcome(lambda: signal_from_frame(frame, request, source="log"))
    by_numbers = _outcome(lambda: signal_from_plain(["time", name], t, y, request, source="log"))
    assert by_numbers == by_frame


# --------------------------------------------------------------------------- one naming


def test_the_series_functions_read_names_as_the_readers_do():
    # vibtool.series by itself, with no naming passed: PlotJuggler's __time, rostopic's
    # field. prefix and a unit in a name, as every reader reads them (one naming).
    frame = pd.DataFrame({"__time": [0.0, 0.1, 0.2], "field.position0": [1.0, 2.0, 3.0]})
    plain = whole.signal_from_frame(frame, SignalRequest(signal="position0"), source=SRC)
    assert plain.name == "field.position0" and plain.time_name == "__time"
    assert plain.value.tolist() == read(frame, signal="position0").value.tolist()
    assert parse_time_unit(pd.Series([0, 1, 2]), name="time_ms")[1] == "ms"
    sparse = pd.DataFrame({"__time": [0.0, 0.1, 0.2, 0.3], "y": [1.0, np.nan, 3.0, 4.0]})
    with pytest.warns(VibtoolWarning):  # the skipped row leaves a gap
        skipped = whole.signal_from_frame(sparse, SignalRequest(time="__time"), source=SRC)
    assert skipped.value.tolist() == [1.0, 3.0, 4.0] and "PlotJuggler" in skipped.notes[0]
