"""A small CSV read without pandas gives what the table gives: times, values, notes, warnings, errors.

:func:`vibtool.readers.tabular.csv.plain_signal` reads a small log's rows
as plain numbers, or answers None and leaves the log to the table. Each test
reads the same file both ways through :func:`vibtool.read_signal` (the table
alone with the plain path turned off) and compares the outcomes bit
for bit; generated logs cover delimiters, decimal commas, quoted headers,
units in headers, blank and ``nan`` cells, text, repeated and backward times,
epoch times in s, ms and ns, line ends, comments and blank lines.
"""

from __future__ import annotations

import random
import warnings
from pathlib import Path
from unittest import mock

import pytest
from cli_helpers import SMOOTH_CSV, STIFF_CSV
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from test_csv_dialects import CSV_FILES, real

import vibtool.readers.tabular.csv as csv_module
from vibtool.errors import VibtoolError
from vibtool.readers import read_signal
from vibtool.series.request import SignalRequest


def outcome(path: Path, request: SignalRequest, *, plain: bool) -> tuple[tuple, bool]:
    """What reading ``path`` gives (a Signal's every field, or the error) and whether
    the plain path gave it."""
    taken: list[bool] = []
    read_plain = csv_module.plain_signal

    def spy(*args, **kwargs):
        got = read_plain(*args, **kwargs) if plain else None
        taken.append(got is not None)
        return got

    with (
        mock.patch.object(csv_module, "plain_signal", spy),
        warnings.catch_warnings(record=True) as caught,
    ):
        warnings.simplefilter("always")
        try:
            s = read_signal(path, request)
        except VibtoolError as exc:
            said = [str(w.message) for w in caught]
            return ("error", type(exc).__name__, str(exc), said), bool(taken and taken[0])
    said = [str(w.message) for w in caught]
    fields = (s.time.dtype, s.time.tobytes(), s.value.dtype, s.value.tobytes())
    return (
        ("ok", *fields, s.name, s.time_name, s.source, s.notes, s.unit, s.start_utc_ns, said),
        bool(taken and taken[0]),
    )


def assert_same(path: Path, request: SignalRequest) -> bool:
    """Both ways give the same; returns whether the plain path was taken."""
    table, _ = outcome(path, request, plain=False)
    got, taken = outcome(path, request, plain=True)
    assert got == table
    return taken


# --------------------------------------------------------------------------- generated logs
TIME_NAMES = ["time", "t", "Time (s)", "time_ms", "timestamp", "t [us]", "Time"]
SIGNAL_NAMES = ["force", "Fx (N)", "velocity", "v [m/s]", "y"]
OTHER_NAMES = ["other", "Fz (N)", "note", ""]


@st.composite
def times_for(draw, n: int) -> list[str]:
    kind = draw(st.sampled_from(["fraction", "fraction", "epoch", "whole", "ms", "ns", "float"]))
    rng = random.Random(draw(st.integers(0, 2**32 - 1)))
    step = draw(st.sampled_from([0.002, 0.001, 0.01, 1.0]))
    if kind == "fraction":
        cells = [repr(0.5 * step + k * step) for k in range(n)]
    elif kind == "epoch":
        cells = [repr(1.7e9 + 0.25 + k * step) for k in range(n)]
    elif kind == "whole":
        cells = [str(k * (1 + int(step))) for k in range(n)]
    elif kind == "ms":
        cells = [str(1_700_000_000_000 + 2 * k) for k in range(n)]
    elif kind == "ns":
        cells = [str(1_700_000_000_000_000_000 + 2_000_000 * k) for k in range(n)]
    else:
        cells = [f"{k * step:.3f}" for k in range(n)]
    for k in range(1, n):  # repeats and steps back, now and then
        r = rng.random()
        if r < draw(st.sampled_from([0.0, 0.0, 0.05])):
            cells[k] = cells[k - 1]
        elif r < draw(st.sampled_from([0.0, 0.0, 0.02])):
            cells[k], cells[k - 1] = cells[k - 1], cells[k]
    return cells


@st.composite
def value_cells(draw, n: int, comma: bool) -> list[str]:
    odd = draw(st.sampled_from([0.0, 0.0, 0.05, 0.3]))
    rng = random.Random(draw(st.integers(0, 2**32 - 1)))
    plain = draw(st.lists(st.floats(-1e6, 1e6, allow_subnormal=True), min_size=n, max_size=n))
    repeat = draw(st.sampled_from([0.0, 0.3]))
    cells = []
    for k, x in enumerate(plain):
        cell = repr(x)
        if k and rng.random() < repeat:
            cell = cells[-1]
        elif rng.random() < odd:
            cell = rng.choice(
                ["", "nan", "NaN", "NA", "abc", "-0.0", "3", "1e300", '"1.5"', " 2.5", "inf"]
                + ["12345678901234567890", "0.1000000000000000055511151231257827"]
            )
        if comma and rng.random() < 0.5:
            cell = cell.replace(".", ",")
        cells.append(cell)
    return cells


@st.composite
def logs(draw) -> tuple[bytes, SignalRequest]:
    delimiter = draw(st.sampled_from([",", ",", ";", "\t", "|", " "]))
    comma = delimiter != "," and draw(st.booleans())
    time_name = draw(st.sampled_from(TIME_NAMES))
    signal_name = draw(st.sampled_from(SIGNAL_NAMES))
    others = draw(st.lists(st.sampled_from(OTHER_NAMES), max_size=2, unique=True))
    names = [time_name, signal_name, *others]
    order = draw(st.permutations(range(len(names)))) if draw(st.booleans()) else range(len(names))
    names = [names[i] for i in order]
    n = draw(st.integers(0, 30))
    columns = {
        time_name: draw(times_for(n)),
        signal_name: draw(value_cells(n, comma)),
        **{o: draw(value_cells(n, comma)) for o in others},
    }
    sep = delimiter if delimiter != " " else draw(st.sampled_from([" ", "  ", "\t "]))
    header = [f'"{name}"' if draw(st.integers(0, 9)) == 0 else name for name in names]
    lines = [sep.join(header)]
    lines += [sep.join(columns[name][k] for name in names) for k in range(n)]
    end = draw(st.sampled_from(["\n", "\n", "\r\n"]))
    text = end.join(lines)
    text = draw(st.sampled_from(["", "", "# logged by x" + end, end])) + text
    text += draw(st.sampled_from([end, end, "", end + end, end + "  " + end]))
    if n > 2 and draw(st.integers(0, 9)) == 0:  # a blank line between rows
        cut = text.index(end, len(lines[0])) + len(end)
        text = text[:cut] + end + text[cut:]
    rate = draw(st.sampled_from([None, None, None, 500.0]))
    request = SignalRequest(
        signal=draw(st.sampled_from([signal_name, signal_name, None, "2"])),
        time=None if rate is not None else draw(st.sampled_from([None, None, time_name])),
        time_unit=draw(st.sampled_from(["auto", "auto", "auto", "s", "ms"])),
        rate=rate,
        nan=draw(st.sampled_from(["error", "error", "drop", "interpolate"])),
        dedupe=draw(st.booleans()),
    )
    return text.encode(), request


@given(log=logs())
@settings(
    deadline=None, max_examples=400, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
def test_generated_logs_read_alike_with_and_without_the_table(tmp_path, log):
    data, request = log
    path = tmp_path / "log.csv"
    path.write_bytes(data)
    taken = assert_same(path, request)
    event("plain path" if taken else "table")


# --------------------------------------------------------------------------- known dialects
CASES = {
    "comma": "time,force,velocity\n0.0,1.5,2\n0.002,-0.0,3\n0.004,2.25,4\n",
    "units in headers": "Time (s),Fx (N),Fz (N)\n0.5,1,2\n1.5,3,4\n2.5,5,6\n",
    "semicolon, decimal commas": "time;x (m);y\n0,5;1,25;3\n1,5;2,5;4\n2,5;3,75;5\n",
    "tab": "t\tv [m/s]\n0.1\t1\n0.2\t2\n0.3\t3\n",
    "pipe": "time|force\n0.25|1\n0.5|2\n0.75|3\n",
    "whitespace": "time  force\n0.1   1\n0.2   2\n0.3  3\n",
    "crlf, comment, blank lines": "# logged by x\r\n\r\ntime,force\r\n0.1,1\r\n0.2,2\r\n\r\n",
    "epoch seconds": "time,force\n1700000000.25,1\n1700000000.252,2\n1700000000.254,3\n",
    "ms in the name": "time_ms,force\n1700000000000,1\n1700000000002,2\n1700000000004,3\n",
    "repeated samples": "time,force\n0.1,1\n0.1,1\n0.2,2\n0.3,3\n",
    "no final line end": "time,force\n0.1,1\n0.2,2\n0.3,3",
    "text in another column": "time,force,note\n0.1,1,ok\n0.2,2,fine\n0.3,3,\n",
    "quoted header": '"time","force"\n0.1,1\n0.2,2\n0.3,3\n',
    "quoted cells": 'time,force\n"0.1","1"\n"0.2","2"\n"0.3","3"\n',
}


@pytest.mark.parametrize("case", list(CASES))
def test_common_dialects_take_the_plain_path(tmp_path, case):
    path = tmp_path / "log.csv"
    path.write_text(CASES[case], encoding="utf-8", newline="")
    request = SignalRequest(signal="2", dedupe=case == "repeated samples")
    assert assert_same(path, request), f"{case}: read by the table"


ROUTED = {
    "blank cell": "time,force\n0.1,1\n0.2,\n0.3,3\n",
    "nan cell": "time,force\n0.1,1\n0.2,nan\n0.3,3\n",
    "whole-number times": "time,force\n0,1\n1,2\n2,3\n",
    "ns epoch times": "time,force\n1700000000000000000,1\n1700000000002000000,2\n",
    "unnamed column": "time,force,\n0.1,1,\n0.2,2,\n0.3,3,\n",
    "unknown column": "time,force\n0.1,1\n0.2,2\n",
    "dates": "time,force\n2024-01-01T00:00:00,1\n2024-01-01T00:00:01,2\n",
}


@pytest.mark.parametrize("case", list(ROUTED))
def test_what_the_table_must_decide_goes_to_the_table(tmp_path, case):
    path = tmp_path / "log.csv"
    path.write_text(ROUTED[case], encoding="utf-8", newline="")
    signal = "nope" if case == "unknown column" else "force"
    request = SignalRequest(signal=signal, nan="drop" if "cell" in case else "error")
    assert not assert_same(path, request), f"{case}: read as plain numbers"


@pytest.mark.parametrize(
    "text",
    ["time,force\n0.1,1\n\n0.2,2\n0.3,3\n", "time,force,x\n0.1,1,1\n0.2,2\n0.3,3,3\n"],
    ids=["blank line between rows", "a field missing outside the columns used"],
)
def test_rows_the_one_tokenizer_reads_alike_take_the_plain_path(tmp_path, text):
    path = tmp_path / "log.csv"
    path.write_text(text, encoding="utf-8")
    assert assert_same(path, SignalRequest(signal="force"))


@pytest.mark.parametrize("path", [STIFF_CSV, SMOOTH_CSV], ids=["stiff", "smooth"])
@pytest.mark.parametrize("signal", ["force", "velocity", "desired_velocity"])
def test_sample_data_takes_the_plain_path(path, signal):
    assert assert_same(path, SignalRequest(signal=signal))


@pytest.mark.parametrize("name", CSV_FILES)
@pytest.mark.parametrize("nan", ["error", "drop"])
def test_real_logs_read_alike_with_and_without_the_table(name, nan):
    path = real(name)
    for signal in (None, "2", "3"):
        assert_same(path, SignalRequest(signal=signal, nan=nan))
