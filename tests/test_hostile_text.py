"""Hostile text input: CSV files, stdin, ``--stream`` and ``ros2 topic echo --csv`` keep the promise.

Whatever the bytes, ``vibtool analyze`` and ``vibtool topics`` end with exit 0,
or exit 2 and one ``Error:`` line that fits a terminal; no traceback, nothing
left behind, within the hostile harness's time and memory bound
(:mod:`hostile`). The fuzz test makes CSV pathologies from real logs in
``../shared/realdata`` (where present) and logs of its own: encodings and byte-order
marks, line ends, quoting, extra and missing fields, huge cells, long lines, mixed
types, odd times, deep numbers, NUL bytes, truncation, byte flips, and hostile
time units and rates; it runs each through a file and standard input, offline
and with ``--stream``, and ``topics`` on the file. The seed is fixed; the number
of cases is :func:`hostile.fuzz_budget` (``VIBTOOL_FUZZ=long`` for the long
profile).

The named regression tests are the examples of issue 13 that are text input.
"""

from __future__ import annotations

import codecs
import functools
import random
from collections.abc import Callable
from pathlib import Path

import pytest
from bag_helpers import REALDATA
from cli_helpers import STIFF_CSV
from hostile import describe, fuzz_budget, fuzz_seed, problems

WRENCH = "geometry_msgs/msg/WrenchStamped"
#: Seconds a case may take here: cases are small files (a 2 MB cell at most).
CASE_SECONDS = 10.0


def run_case(hostile, tmp_path: Path, name: str, args: list[object], stdin: bytes | None = None):
    """Run ``vibtool *args`` (``{out}`` in ``args`` is an empty folder) and judge it."""
    out = tmp_path / f"out-{name}"
    out.mkdir()
    argv = [str(a).replace("{out}", str(out)) for a in args]
    outcome = hostile.run(argv, stdin=stdin, timeout=CASE_SECONDS)
    return outcome, problems(outcome, out)


def error_line(outcome) -> str:
    lines = [x for x in outcome.stderr.decode().splitlines() if x.startswith("Error: ")]
    assert len(lines) == 1, outcome.stderr
    return lines[0]


# --------------------------------------------------------------------------- logs


def synthetic_log(rng: random.Random) -> tuple[str, str]:
    """A clean log of our own: ``(text, signal column)``."""
    n = rng.randint(40, 400)
    step = rng.choice([0.001, 0.002, 0.01, 1e-4])
    start = rng.choice([0.0, 1.7e9, 12.5])
    rows = [
        f"{start + k * step:.9g},{rng.uniform(-1, 1):.6g},{rng.choice(['ok', 'x y', ''])}"
        for k in range(n)
    ]
    return "time,velocity,note\n" + "\n".join(rows) + "\n", "velocity"


REAL_CSV = {
    "panda-comanip/symbol17_rec2.csv": "Fz",
    "tecnalia-force/Trial_3.csv": "objectRightFx",
    "plotjuggler/motor_data.csv": "velocity",
    "plotjuggler/turtle.csv": "/turtle2/cmd_vel/linear/x",
    "plotjuggler/simple_parse_timestamp.csv": "B",
}


@functools.cache
def real_heads() -> list[tuple[str, str]]:
    """The first lines of the real CSV logs that are present: ``(text, signal column)``."""
    heads = []
    for relative, signal in REAL_CSV.items():
        path = REALDATA / relative
        if path.is_file():
            with path.open("rb") as handle:
                lines = handle.read(60_000).decode("utf-8", "replace").splitlines(keepends=True)
            heads.append(("".join(lines[:-1]), signal))
    return heads


def wrench_log(rng: random.Random) -> str:
    """``ros2 topic echo --csv`` of WrenchStamped messages, as ros2cli prints them."""
    ns = rng.randint(0, 2**31 - 100) * 10**9
    out = []
    for _ in range(rng.randint(30, 300)):
        ns += rng.choice([1_000_000, 2_000_000])
        forces = ",".join(f"{rng.uniform(-5, 5)!r}" for _ in range(6))
        out.append(f"{ns // 10**9},{ns % 10**9},base,{forces}\n")
    return "".join(out)


# --------------------------------------------------------------------------- mutations

ODD_CELLS = [
    "abc", "True", "", " ", "nan", "-inf", "1e999", "0x1F", "1_000", "١٢", "½", '""', '"1"',
    "3000-01-01T00:00:00", "1500-06-01 12:00", "2021-13-45T25:61", "01/20/2021 10:11:32.332",
    "2021-01-20T10:11:32.123456789+05:30", str(2**63 + 5), str(2**64 + 5), str(-(2**63) - 5),
    "1e-300", "-0", "0." + "0" * 5000 + "1", "1" * 5000, "1e-4000", "--1", "1,5", "1;5",
]  # fmt: skip


def _lines(text: str) -> list[str]:
    return text.split("\n")


def _cells(rng: random.Random, text: str, make: Callable[[random.Random], str], share: float):
    """Replace a share of the data cells of one column (or of any) with ``make(rng)``."""
    lines = _lines(text)
    column = rng.choice([0, 1, None])
    for i in range(1, len(lines)):
        if lines[i] and rng.random() < share:
            cells = lines[i].split(",")
            k = rng.randrange(len(cells)) if column is None else min(column, len(cells) - 1)
            cells[k] = make(rng)
            lines[i] = ",".join(cells)
    return "\n".join(lines)


def _odd_times(rng: random.Random, text: str) -> str:
    lines = _lines(text)
    kind = rng.choice(["year3000", "year1500", "ns_past_int64", "tiny", "same", "reverse", "huge"])
    for i in range(1, len(lines)):
        if not lines[i]:
            continue
        cells = lines[i].split(",")
        cells[0] = {
            "year3000": f"3000-01-01T00:00:{i % 60:02d}.{i:06d}",
            "year1500": f"1500-01-01 00:{i // 60 % 60:02d}:{i % 60:02d}",
            "ns_past_int64": str(2**63 - 10**9 + i * 10**7),
            "tiny": f"{i}e-300",
            "same": "1.0",
            "reverse": str(-i),
            "huge": f"{i}e300",
        }[kind]
        lines[i] = ",".join(cells)
    return "\n".join(lines)


def _huge_cell(rng: random.Random, text: str) -> str:
    size = rng.choice([70_000, 300_000, 1_200_000, 2_000_000])
    cell = rng.choice(["9", "x", "1.", "-"]) * size
    if rng.random() < 0.2:
        cell = f'"{cell}"'
    lines = _lines(text)
    i = rng.randrange(len(lines))
    cells = lines[i].split(",")
    cells[rng.randrange(len(cells))] = cell
    lines[i] = ",".join(cells)
    return "\n".join(lines)


def _long_line(rng: random.Random, text: str) -> str:
    lines = _lines(text)
    i = rng.randrange(len(lines))
    lines[i] = ",".join(["1"] * rng.choice([5_000, 60_000]))
    return "\n".join(lines)


def _quote(rng: random.Random, text: str) -> str:
    i = rng.randrange(len(text) + 1)
    return text[:i] + rng.choice(['"', '"\r', '"\n"', '""', '"a,b"', "'"]) + text[i:]


def _extra_fields(rng: random.Random, text: str) -> str:
    lines = _lines(text)
    for _ in range(rng.randint(1, 3)):
        i = rng.randrange(len(lines))
        lines[i] += rng.choice([",1,2", ",", ',3\r"x', ",\r", ',"a\rb",4', ",,,,,,,,"])
    return "\n".join(lines)


def _missing_fields(rng: random.Random, text: str) -> str:
    lines = _lines(text)
    i = rng.randrange(len(lines))
    lines[i] = lines[i].rsplit(",", 1)[0]
    return "\n".join(lines)


def _line_ends(rng: random.Random, text: str) -> str:
    kind = rng.choice(["cr", "crlf", "mixed", "lone_cr", "none"])
    if kind == "cr":
        return text.replace("\n", "\r")
    if kind == "crlf":
        return text.replace("\n", "\r\n")
    if kind == "none":
        return text.replace("\n", " ")
    lines = _lines(text)
    ends = ["\n", "\r\n", "\r"] if kind == "mixed" else ["\n", "\n", "\r"]
    return "".join(line + rng.choice(ends) for line in lines)


def _comments_and_blanks(rng: random.Random, text: str) -> str:
    lines = _lines(text)
    for _ in range(rng.randint(1, 20)):
        lines.insert(rng.randrange(len(lines) + 1), rng.choice(["", " ", "\t", "# note", "#"]))
    return "\n".join(lines)


def _delimiters(rng: random.Random, text: str) -> str:
    lines = _lines(text)
    new = rng.choice([";", "\t", "|", " ", ", "])
    for i in range(len(lines)):
        if rng.random() < rng.choice([0.1, 1.0]):
            lines[i] = lines[i].replace(",", new)
    return "\n".join(lines)


def _header(rng: random.Random, text: str) -> str:
    lines = _lines(text)
    kind = rng.choice(["drop", "dupe", "blank", "numbers", "only", "bom_inside", "long"])
    if kind == "drop":
        lines = lines[1:]
    elif kind == "dupe":
        lines[0] = lines[0] + "," + lines[0]
    elif kind == "blank":
        lines[0] = ",".join("" for _ in lines[0].split(","))
    elif kind == "numbers":
        lines[0] = ",".join(str(k) for k in range(len(lines[0].split(","))))
    elif kind == "only":
        lines = lines[:1]
    elif kind == "bom_inside":
        lines[0] = "\ufeff" + lines[0].replace(",", ",\ufeff")
    else:
        lines[0] = "time," + "n" * rng.choice([200, 70_000])
    return "\n".join(lines)


def _truncate(rng: random.Random, text: str) -> str:
    return text[: rng.randrange(len(text) + 1)]


def _few(rng: random.Random, text: str) -> str:
    return rng.choice(["", " \n\t\n", "\ufeff", "time\n", "time,velocity\n", "#\n# x\n", "\n" * 50])


TEXT_MUTATIONS: dict[str, Callable[[random.Random, str], str]] = {
    "odd_cells": lambda rng, t: _cells(rng, t, lambda r: r.choice(ODD_CELLS), rng.random() * 0.3),
    "odd_times": _odd_times,
    "huge_cell": _huge_cell,
    "long_line": _long_line,
    "quote": _quote,
    "extra_fields": _extra_fields,
    "missing_fields": _missing_fields,
    "line_ends": _line_ends,
    "comments_blanks": _comments_and_blanks,
    "delimiters": _delimiters,
    "header": _header,
    "truncate": _truncate,
    "few": _few,
}


def encode(rng: random.Random, text: str) -> tuple[str, bytes]:
    """Bytes of ``text`` in one of the encodings logs come in, or damaged."""
    kind = rng.choice(
        ["utf-8"] * 6
        + ["utf-8-sig", "utf-16", "utf-16-le", "utf-16-be-bom", "utf-32", "latin-1", "cp1252"]
        + ["bad-utf-8", "nul", "crash-zeros", "flips", "bom-only"]
    )
    if kind == "utf-16-be-bom":
        return kind, codecs.BOM_UTF16_BE + text.encode("utf-16-be", "replace")
    if kind in ("latin-1", "cp1252"):
        return kind, text.replace("velocity", "vélocity °C").encode(kind, "replace")
    if kind in ("utf-8-sig", "utf-16", "utf-16-le", "utf-32"):
        return kind, text.encode(kind, "replace")
    data = text.encode("utf-8", "replace")
    at = rng.randrange(len(data) + 1)
    if kind == "bad-utf-8":
        data = data[:at] + b"\xc3\x28\xa0\xa1\xff" + data[at:]
    elif kind == "nul":
        data = data[:at] + b"\x00" + data[at:]
    elif kind == "crash-zeros":
        data = data[:at] + b"\x00" * rng.choice([1, 512, 4096])
    elif kind == "flips":
        buf = bytearray(data)
        for _ in range(rng.randint(1, 8)):
            if buf:
                buf[rng.randrange(len(buf))] = rng.randrange(256)
        data = bytes(buf)
    elif kind == "bom-only":
        data = rng.choice([codecs.BOM_UTF8, codecs.BOM_UTF16_LE, codecs.BOM_UTF32_LE, b"\xff"])
    return kind, data


OPTIONS = [
    [], [], [], ["--nan", "drop"], ["--resample"], ["--dedupe"], ["--time-unit", "ns"],
    ["--time-unit", "ms"], ["--time-unit", "datetime"], ["--time-unit", "s"],
    ["--rate", "1e300"], ["--rate", "1e-300"], ["--rate", "1000"], ["--nan", "interpolate"],
]  # fmt: skip


def csv_case(rng: random.Random) -> tuple[str, bytes, list[str]]:
    """One hostile CSV log: ``(description, bytes, analyze options)``."""
    heads = real_heads()
    text, signal = rng.choice(heads) if heads and rng.random() < 0.4 else synthetic_log(rng)
    names = rng.sample(sorted(TEXT_MUTATIONS), rng.choice([1, 1, 2, 3]))
    for name in names:
        text = TEXT_MUTATIONS[name](rng, text)
    kind, data = encode(rng, text)
    options = list(rng.choice(OPTIONS))
    return f"{'+'.join(names)} in {kind} {' '.join(options)}", data, ["--signal", signal, *options]


def ros2_case(rng: random.Random) -> tuple[str, bytes, list[str]]:
    """One hostile ``ros2 topic echo --csv`` log of WrenchStamped."""
    text = wrench_log(rng)
    names = rng.sample(["odd_cells", "huge_cell", "quote", "extra_fields", "line_ends",
                        "comments_blanks", "truncate", "few", "missing_fields"], rng.choice([1, 2]))  # fmt: skip
    for name in names:
        text = TEXT_MUTATIONS[name](rng, text)
    kind, data = encode(rng, text)
    args = ["--ros2-csv", WRENCH, "--signal", "wrench.force.x"]
    return f"ros2 {'+'.join(names)} in {kind}", data, args


# --------------------------------------------------------------------------- fuzz

#: Cases (each one log, run in one of the ways below): in CI, and with VIBTOOL_FUZZ=long.
FUZZ_CASES = fuzz_budget(60, 1500)
WAYS = ["file", "stdin", "file --stream", "stdin --stream", "topics"]


def test_fuzzed_text_input_keeps_the_promise(hostile, tmp_path):
    rng = random.Random(fuzz_seed(13))
    failures = []
    for k in range(FUZZ_CASES):
        what, data, options = ros2_case(rng) if rng.random() < 0.15 else csv_case(rng)
        way = rng.choice(WAYS[:4] if "--ros2-csv" in options else WAYS)
        path = tmp_path / f"case{k}.csv"
        path.write_bytes(data)
        stream = ["--stream"] if "--stream" in way else []
        if way == "topics":
            args: list[object] = ["topics", path]
        elif way.startswith("file"):
            args = ["analyze", path, *options, *stream, "-o", "{out}/timeline.csv"]
        else:
            args = ["analyze", "-", *options, *stream, "-o", "{out}/timeline.csv"]
        outcome, found = run_case(
            hostile, tmp_path, str(k), args, stdin=data if way.startswith("stdin") else None
        )
        if found:
            failures.append(f"case {k} ({what}, {way}): {describe(outcome, found)}")
        path.unlink()
    assert not failures, f"{len(failures)} of {FUZZ_CASES} cases broke the promise:\n" + "\n".join(
        failures[:10]
    )


# --------------------------------------------------------------------------- regressions


def lines_of(n: int, step: float = 0.002) -> str:
    return "".join(f"{k * step:.6g},{(-1) ** k * 0.01 * (k % 7)}\n" for k in range(n))


LOG = "time,velocity\n" + lines_of(600)


@pytest.mark.parametrize("stream", [[], ["--stream"]])
def test_cr_only_line_ends_read_as_lines(hostile, tmp_path, stream):
    args = ["analyze", "-", "--signal", "velocity", "--format", "csv", *stream]
    lf, _ = run_case(hostile, tmp_path, "lf", args, stdin=LOG.encode())
    cr, found = run_case(hostile, tmp_path, "cr", args, stdin=LOG.replace("\n", "\r").encode())
    assert found == [] and cr.returncode == 0, cr.stderr
    assert cr.stdout == lf.stdout and lf.stdout.count(b"\n") == 601


@pytest.mark.parametrize("stream", [[], ["--stream"]])
def test_a_three_million_digit_time_is_refused_at_once(hostile, tmp_path, stream):
    data = b"time,velocity\n" + b"1" * 3_000_000 + b",1\n0.1,2\n"
    args = ["analyze", "-", "--signal", "velocity", *stream, "-o", "{out}/t.csv"]
    outcome, found = run_case(hostile, tmp_path, "digits", args, stdin=data)
    assert found == [] and outcome.returncode == 2
    line = error_line(outcome)
    assert "line 2 is longer than 1048576 bytes" in line and len(line) < 250


def test_a_megabyte_failing_cell_is_quoted_short(hostile, tmp_path):
    path = tmp_path / "log.csv"
    path.write_bytes(b"time,velocity\n0,1\n0.01," + b"x" * 900_000 + b"\n0.02,3\n")
    for args in (["analyze", path, "--signal", "velocity"],):  # (topics lists text cells)
        outcome, found = run_case(hostile, tmp_path, args[0], args)
        assert found == [] and outcome.returncode == 2
        line = error_line(outcome)
        assert "row 2" in line and "'xxxx" in line and "(900000 characters)" in line
        assert len(line) - len(str(path)) < 250


def test_a_year_3000_iso_time_is_an_error_naming_the_row(hostile, tmp_path):
    dates = "".join(f"2021-01-01T00:00:00.{k:03d},{k % 3}\n" for k in range(40))
    data = ("time,velocity\n" + dates + "3000-01-01T00:00:00,1\n").encode()
    for stream in ([], ["--stream"]):
        args = ["analyze", "-", "--signal", "velocity", *stream, "-o", "{out}/t.csv"]
        outcome, found = run_case(hostile, tmp_path, f"y3000{len(stream)}", args, stdin=data)
        assert found == [] and outcome.returncode == 2
        line = error_line(outcome)
        assert "'3000-01-01T00:00:00' at row 41" in line and "1677-2262" in line


def test_a_year_1500_time_written_otherwise_is_an_error_too(hostile, tmp_path):
    # Not ISO: parsed element by element, which once raised OutOfBoundsDatetime.
    dates = "".join(f"01/20/2021 10:11:32.{k:03d},{k % 3}\n" for k in range(40))
    data = ("time,velocity\n" + "1500-01-20 10:11:31.000,1\n" + dates).encode()
    outcome, found = run_case(hostile, tmp_path, "y1500", ["analyze", "-"], stdin=data)
    assert found == [] and outcome.returncode == 2
    assert "at row 1" in error_line(outcome) and "1677-2262" in error_line(outcome)


@pytest.mark.parametrize("stream", [[], ["--stream"]])
def test_integer_ns_past_int64_do_not_wrap(hostile, tmp_path, stream):
    near = 2**63 - 10**9  # in range: 2262-04-11
    rows = "".join(f"{near + k * 10**6},{k % 3}\n" for k in range(150))
    args = ["analyze", "-", "--signal", "velocity", *stream, "-o", "{out}/t.csv"]
    outcome, found = run_case(
        hostile, tmp_path, "near", args, stdin=f"time,velocity\n{rows}".encode()
    )
    assert found == [] and outcome.returncode == 0, outcome.stderr
    # Past 2**63 (read as unsigned), the times would wrap to 1677 if read as int64.
    past = "".join(f"{2**63 + 10**9 + k * 10**6},{k % 3}\n" for k in range(150))
    outcome, found = run_case(
        hostile, tmp_path, "past", args, stdin=f"time,velocity\n{past}".encode()
    )
    assert found == [] and outcome.returncode == 2
    line = error_line(outcome)
    assert f"the value {2**63 + 10**9} at row 1" in line and "1677-2262" in line, line


def test_time_unit_ns_on_a_log_in_seconds_is_refused_with_the_figures(hostile, tmp_path):
    args = ["analyze", STIFF_CSV, "--signal", "velocity", "--time-unit", "ns", "-o", "{out}/t.csv"]
    outcome, found = run_case(hostile, tmp_path, "ns", args)
    assert found == [] and outcome.returncode == 2
    line = error_line(outcome)
    assert "read in ns, the median step is 2e-12 s (5e+11 Hz" in line
    assert "pass --time-unit s (T_s = 0.002 s, 500 Hz)" in line


@pytest.mark.parametrize("stream", [[], ["--stream"]])
def test_steps_of_1e_300_seconds_are_refused(hostile, tmp_path, stream):
    data = ("time,velocity\n" + "".join(f"{k}e-300,{k % 3}\n" for k in range(1, 60))).encode()
    args = ["analyze", "-", "--signal", "velocity", *stream, "-o", "{out}/t.csv"]
    outcome, found = run_case(hostile, tmp_path, "tiny", args, stdin=data)
    assert found == [] and outcome.returncode == 2
    assert "the median step is 1e-300 s" in error_line(outcome)


@pytest.mark.parametrize("rate", ["1e300", "1e12", "1e-300"])
def test_an_absurd_rate_on_three_rows_is_refused(hostile, tmp_path, rate):
    for stream in ([], ["--stream"]):
        args = ["analyze", "-", "--signal", "velocity", "--rate", rate, *stream]
        args += ["-o", "{out}/t.csv"]
        outcome, found = run_case(
            hostile, tmp_path, f"rate{len(stream)}", args, stdin=b"velocity\n1\n2\n3\n"
        )
        assert found == [] and outcome.returncode == 2
        line = error_line(outcome)
        # A stream sizes its observer from the rate before the first row: the
        # observer's bounds speak first there.
        assert stream or ("times made from the rate" in line and "--rate HZ" in line), line


def test_a_resampling_grid_is_bounded_by_the_memory_budget(hostile, tmp_path):
    data = ("time,velocity\n" + lines_of(100, 0.001) + "1e7,1\n").encode()
    args = ["analyze", "-", "--signal", "velocity", "--resample", "-o", "{out}/t.csv"]
    outcome, found = run_case(hostile, tmp_path, "grid", args, stdin=data)
    assert found == [] and outcome.returncode == 2
    line = error_line(outcome)
    assert "would hold 1e+10 samples, more than the 67108864" in line and "--resample" in line


BAD_ROWS = {
    "extra fields, CR and quote": '0.1,2,3\r"x\n',
    "CR then quote": '1,2,3\r\r"\n',
    "quoted CR": '0.1,"a\rb",4\n',
    "extra fields after a quote": '0.1,2,3,a\rb"\n',
}


@pytest.mark.parametrize("bad", sorted(BAD_ROWS))
def test_extra_fields_cr_and_quotes_are_one_error_line(hostile, tmp_path, bad):
    data = ("time,velocity\n0,1\n" + BAD_ROWS[bad]).encode()
    path = tmp_path / "log.csv"
    path.write_bytes(data)
    ways = [
        (["analyze", path, "--signal", "velocity", "-o", "{out}/t.csv"], None),
        (["analyze", "-", "--signal", "velocity", "--stream", "-o", "{out}/t.csv"], data),
        (["topics", path], None),
    ]
    for k, (args, stdin) in enumerate(ways):
        outcome, found = run_case(hostile, tmp_path, str(k), args, stdin=stdin)
        assert found == [] and outcome.returncode == 2, outcome.stderr
        error_line(outcome)


@pytest.mark.parametrize(
    "encoding", ["utf-16", "utf-16-le-bom", "utf-16-be-bom", "utf-32", "utf-8-sig", "latin-1"]
)
def test_other_encodings_read_as_utf8(hostile, tmp_path, encoding):
    text = "time,velocity (°/s)\n" + lines_of(300)
    if encoding.endswith("-bom"):
        codec = encoding[: -len("-bom")]
        mark = codecs.BOM_UTF16_LE if codec.endswith("le") else codecs.BOM_UTF16_BE
        data = mark + text.encode(codec)
    else:
        data = text.encode(encoding)
    base = ["analyze", "-", "--signal", "velocity", "--format", "csv"]
    want, _ = run_case(hostile, tmp_path, "utf8", base, stdin=text.encode())
    for stream in ([], ["--stream"]):
        outcome, found = run_case(hostile, tmp_path, f"enc{len(stream)}", base + stream, stdin=data)
        assert found == [] and outcome.returncode == 0, outcome.stderr
        assert outcome.stdout == want.stdout


@pytest.mark.parametrize("stream", [[], ["--stream"]])
def test_nul_bytes_are_refused_naming_the_line(hostile, tmp_path, stream):
    data = LOG.encode()[:4000] + b"\x00" * 4096  # a file cut short by a crash
    args = ["analyze", "-", "--signal", "velocity", *stream, "-o", "{out}/t.csv"]
    outcome, found = run_case(hostile, tmp_path, "nul", args, stdin=data)
    assert found == [] and outcome.returncode == 2
    line = error_line(outcome)
    assert "is not text: line" in line and "NUL" in line


@pytest.mark.parametrize("stream", [[], ["--stream"]])
def test_ros2_csv_stamps_out_of_their_types_are_errors(hostile, tmp_path, stream):
    rng = random.Random(fuzz_seed(3))
    good = wrench_log(rng)
    data = good.replace(good.split(",", 1)[0], "9" * 5000, 1).encode()
    args = ["analyze", "-", "--ros2-csv", WRENCH, "--signal", "wrench.force.x", *stream]
    outcome, found = run_case(hostile, tmp_path, "ros2", [*args, "-o", "{out}/t.csv"], stdin=data)
    assert found == [] and outcome.returncode == 2
    line = error_line(outcome)
    assert "row 1: header.stamp is sec '9999" in line and "int32" in line


def test_tune_from_a_log_sampled_slower_than_half_a_hertz(hostile, tmp_path):
    """Found by fuzzing (a Parquet log of dates, a sample a day): the FFT length took a
    negative shift, a ValueError traceback. Now the shortest Welch segment, and the survey."""
    data = ("time,velocity\n" + lines_of(200, step=4.0)).encode()
    args = ["tune", "--from", "-", "--signal", "velocity"]
    outcome, found = run_case(hostile, tmp_path, "slow", args, stdin=data)
    assert found == [] and outcome.returncode == 0, outcome.stderr
    said = (outcome.stdout + outcome.stderr).decode()  # the survey of the log's spectrum
    assert "spectrum peaks:" in said and "suggested band: none" in said, said
