"""The shortcuts taken for speed give what the plain ways give.

* Fields of one topic read together: each signal, its
  notes and its warnings (every one, counted) are those of reading it alone,
  on logs whose times are regular, jittered, batched (log times repeat), all
  header stamps zero, with values that are -0.0, NaN or repeated, with
  ``resample``, ``dedupe`` and every NaN policy.
* The CSV and JSON writers format a column at a time: the bytes are those of
  the row-by-row ``%r`` formatting they replaced (written out here as the
  reference), on hypothesis floats including subnormals, -0.0, huge values,
  NaN and infinities, runs of equal values, and text and integer columns.
"""

from __future__ import annotations

import io
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from bag_helpers import EPOCH_NS, humble, write_ros2_bag
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from test_read_signals import assert_agree

from vibtool.outputs.writers import write_columns
from vibtool.readers import read_signal, read_signals
from vibtool.series.request import Signal, SignalRequest

WRENCH = "geometry_msgs/msg/WrenchStamped"
FIELDS = [f"/wrench.wrench.{a}.{b}" for a in ("force", "torque") for b in "xyz"]

# --------------------------------------------------------------------------- shared time checks


def _wrench_bag(path: Path, log_ns: list[int], stamp_ns: list[int], values: np.ndarray) -> Path:
    """A ROS 2 bag (sqlite3, by rosbags) of WrenchStamped: ``values[k]`` the six fields of message k."""
    store = humble()
    t = store.types
    Time, Header = t["builtin_interfaces/msg/Time"], t["std_msgs/msg/Header"]
    Vector3, Wrench = t["geometry_msgs/msg/Vector3"], t["geometry_msgs/msg/Wrench"]

    def messages():
        for ns, stamp, row in zip(log_ns, stamp_ns, values.tolist()):
            header = Header(stamp=Time(sec=stamp // 10**9, nanosec=stamp % 10**9), frame_id="f")
            wrench = Wrench(force=Vector3(*row[:3]), torque=Vector3(*row[3:]))
            yield "/wrench", WRENCH, ns, t[WRENCH](header=header, wrench=wrench)

    return write_ros2_bag(path, messages())


def _agree(log: Path, **options: object) -> list[Signal]:
    requests = [SignalRequest(signal=f, **options) for f in FIELDS]  # type: ignore[arg-type]
    return assert_agree(log, requests, counted=True)


N = 240
STEP = 2_000_000  # 500 Hz


def _values(kind: str) -> np.ndarray:
    rng = np.random.default_rng(3)
    values = rng.standard_normal((N, 6))
    if kind == "odd values":
        values[:, 1] = -0.0  # made 0.0
        values[::7, 2] = 5.0
        values[10:12, 3] = np.nan  # this field goes the NaN policy's way
        values[:, 4] = np.repeat(values[::2, 4], 2)  # repeats of value (not of time)
    return values


TIMINGS = {
    "regular": (np.arange(N) * STEP, np.arange(N) * STEP),
    # one step 3 T_s long: the jitter warning, with a gap
    "gap": (np.r_[np.arange(100), np.arange(102, N + 2)] * STEP,) * 2,
    # log times in bursts of 3 (batched delivery), header stamps regular
    "bursts": (np.arange(N) // 3 * 3 * STEP, np.arange(N) * STEP),
    # every header stamp zero: auto uses log times
    "zero stamps": (np.arange(N) * STEP, np.zeros(N, dtype=np.int64) - EPOCH_NS),
    # header stamps repeat once: an error for header times, the same for each field
    "repeated stamp": (np.arange(N) * STEP, np.r_[np.arange(50), np.arange(49, N - 1)] * STEP),
}


@pytest.fixture(scope="module")
def bags(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, str], Path]:
    out = {}
    for timing, (log, stamp) in TIMINGS.items():
        for kind in ("plain values", "odd values"):
            path = tmp_path_factory.mktemp("bags") / f"{timing}-{kind}".replace(" ", "_")
            log_ns = [EPOCH_NS + int(v) + 150_000 for v in log]
            stamp_ns = [EPOCH_NS + int(v) for v in stamp]
            out[(timing, kind)] = _wrench_bag(path, log_ns, stamp_ns, _values(kind))
    return out


OPTIONS = [
    {},
    {"time_source": "log"},
    {"time_source": "header"},
    {"resample": True},
    {"dedupe": True},
    {"nan": "drop"},
    {"nan": "interpolate"},
]


@pytest.mark.parametrize("timing", list(TIMINGS))
@pytest.mark.parametrize("kind", ["plain values", "odd values"])
@pytest.mark.parametrize(
    "options", OPTIONS, ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items())
)
def test_shared_time_checks_give_what_one_signal_gives(
    bags: dict[tuple[str, str], Path], timing: str, kind: str, options: dict
) -> None:
    _agree(bags[(timing, kind)], **options)


def test_shared_warning_filters_apply(bags: dict[tuple[str, str], Path]) -> None:
    """A filter that makes vibtool's warnings errors raises the jitter warning, as for one signal."""
    from vibtool.errors import VibtoolWarning

    log = bags[("gap", "plain values")]
    requests = [SignalRequest(signal=f) for f in FIELDS]
    with warnings.catch_warnings():
        warnings.simplefilter("error", VibtoolWarning)
        with pytest.raises(VibtoolWarning) as alone:
            read_signal(log, requests[0])
        with pytest.raises(VibtoolWarning) as together:
            read_signals(log, requests)
    assert str(together.value) == str(alone.value) and "irregular" in str(alone.value)


# --------------------------------------------------------------------------- writers


def _old_csv(columns: dict[str, np.ndarray | list]) -> bytes:
    """The CSV writer as it was: one ``%r``/``%s`` format a row, a block of rows at a time."""
    out = io.StringIO()
    out.write(",".join(columns) + "\n")
    cols = [c.tolist() if isinstance(c, np.ndarray) else list(c) for c in columns.values()]
    if cols and cols[0]:

        def cell(text: str) -> str:
            if any(c in text for c in ',"\r\n'):
                return '"' + text.replace('"', '""') + '"'
            return text

        cols = [
            [cell(v) for v in c]
            if isinstance(c[0], str) and any(cell(v) is not v for v in set(c))
            else c
            for c in cols
        ]
        row = ",".join("%r" if isinstance(c[0], float) else "%s" for c in cols) + "\n"
        out.write("".join(map(row.__mod__, zip(*cols))))
    return out.getvalue().encode()


def _old_json(columns: dict[str, np.ndarray | list]) -> bytes:
    def cell(value: object) -> str:
        if isinstance(value, float):
            return repr(value) if math.isfinite(value) else "null"
        return json.dumps(str(value), ensure_ascii=False)

    keys = [f'"{n}": ' for n in columns]
    cols = [c.tolist() if isinstance(c, np.ndarray) else list(c) for c in columns.values()]
    rows = ["{" + ", ".join(k + cell(v) for k, v in zip(keys, r)) + "}" for r in zip(*cols)]
    return ("[" + ("\n" + ",\n".join(rows) if rows else "") + "\n]\n").encode()


def _written(fmt: str, columns: dict[str, np.ndarray | list]) -> bytes:
    out = io.BytesIO()
    write_columns(out, fmt, columns)
    return out.getvalue()


ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True)
SPECIAL = st.sampled_from(
    [0.0, -0.0, 5e-324, -2.2250738585072014e-308, 1e300, -1e-300, 1e16, 1e-5, 0.1, math.inf,
     -math.inf, math.nan, 123456789012345680.0, 2.0**53 + 2]
)  # fmt: skip
FLOATS = st.one_of(ANY_FLOAT, SPECIAL)


@st.composite
def float_columns(draw: st.DrawFn) -> np.ndarray:
    """float64 columns, some of runs of one value (formatted once a run), some of float32."""
    n = draw(st.integers(0, 60))
    if draw(st.booleans()):
        runs = draw(st.lists(st.tuples(FLOATS, st.integers(1, 20)), min_size=1, max_size=8))
        column = np.array([v for v, k in runs for _ in range(k)], dtype=np.float64)
    else:
        column = draw(hnp.arrays(np.float64, n, elements=FLOATS))
    if draw(st.integers(0, 5)) == 0:
        with np.errstate(over="ignore"):  # huge values become infinities
            column = column.astype(np.float32)
    return column


@settings(max_examples=300, deadline=None)
@given(columns=st.lists(float_columns(), min_size=1, max_size=4), data=st.data())
def test_writers_give_the_old_bytes_on_floats(
    columns: list[np.ndarray], data: st.DataObject
) -> None:
    n = min(len(c) for c in columns)
    table: dict[str, np.ndarray | list] = {f"c{k}": c[:n] for k, c in enumerate(columns)}
    if data.draw(st.booleans()):
        words = st.text(alphabet=st.sampled_from('ab,"\n %é'), max_size=4)
        table["name"] = np.array(data.draw(st.lists(words, min_size=n, max_size=n)), dtype=object)
    if data.draw(st.booleans()):
        table["count"] = np.arange(n, dtype=np.int64)
    assert _written("csv", table) == _old_csv(table)
    assert _written("json", table) == _old_json(table)


def test_writers_round_trip_and_keep_the_bits() -> None:
    """Every float64 read back from the CSV is the one written, bit for bit (-0.0 too)."""
    rng = np.random.default_rng(7)
    bits = rng.integers(0, 2**63, 4000, dtype=np.int64) * rng.choice([1, -1], 4000)
    values = bits.view(np.float64)
    values = values[np.isfinite(values)]
    values = np.r_[values, 0.0, -0.0, -0.0, 0.0, 5e-324, -5e-324, np.repeat(-0.0, 9)]
    text = _written("csv", {"v": values}).decode()
    back = np.array([float(line) for line in text.splitlines()[1:]])
    assert back.view(np.int64).tolist() == values.view(np.int64).tolist()
    assert _written("csv", {"v": values}) == _old_csv({"v": values})
    assert _written("json", {"v": values}) == _old_json({"v": values})


def test_writers_blocks_and_nonfinite_policy() -> None:
    """A column longer than one block, with NaN and infinities: CSV says them, JSON writes null."""
    from vibtool.outputs.writers import WRITE_ROWS

    n = WRITE_ROWS + 37
    values = np.repeat(np.array([1.5, np.nan, np.inf, -np.inf, -0.0]), n // 5 + 1)[:n]
    table = {"t": np.arange(n) * 0.002, "v": values}
    csv_text, json_text = _written("csv", table), _written("json", table)
    assert csv_text.count(b",nan\n") and csv_text.count(b",-inf\n") and b",-0.0\n" in csv_text
    rows = json.loads(json_text)
    assert len(rows) == n and rows[n // 5 + 1]["v"] is None and rows[-1]["v"] == 0.0


@settings(max_examples=300, deadline=None)
@given(
    bits=st.lists(
        st.lists(
            st.one_of(
                st.integers(-(2**63), 2**63 - 1),
                FLOATS.map(lambda v: int(np.array(v).view(np.int64))),
            ),
            min_size=1,
            max_size=40,
        ),
        min_size=1,
        max_size=5,
    )
)
def test_c_csv_rows_are_python_repr(bits: list[list[int]]) -> None:
    """The C rows are float.__repr__'s text for any bits: NaN payloads, -0.0, subnormals."""
    csv_rows = pytest.importorskip("_vibtool_observer").csv_rows
    n = min(map(len, bits))
    columns = [np.array(b[:n], dtype=np.int64).view(np.float64) for b in bits]
    want = "".join(",".join(map(repr, row)) + "\n" for row in zip(*(c.tolist() for c in columns)))
    assert csv_rows(columns) == want.encode()
