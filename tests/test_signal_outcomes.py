"""``read_signal_outcomes``: each signal of one log read, as reading it alone gives it, from one read.

For every real log in ``../shared/realdata`` (up to six signals, as
``tests/test_read_signals.py`` chooses them, with a field and a topic that do
not exist), and for logs written here by the formats' own writers with a
field that does not exist, a topic that does not exist, a topic whose times
are irregular (a warning of that topic's signals only) and a warning of the
whole file (a ROS 2 folder whose metadata.yaml lists a file it lacks), each
outcome is what :func:`vibtool.readers.read_signal` gives for its request
alone: the same signal bit for bit, or an error of the same type and message,
and the same warnings. ``read_signal_outcomes`` issues no warning itself (it
records them), and ``SignalOutcome.result`` issues its own and gives the
signal or raises its error.
"""

from __future__ import annotations

import math
import shutil
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from bag_helpers import (
    EPOCH_NS,
    humble,
    noetic,
    stiff_messages,
    wrench_message,
    write_json_mcap,
    write_ros1_bag,
    write_ros2_bag,
)
from test_read_signals import REAL_IDS, REAL_LOGS, assert_same_signal, signals_of

from vibtool.errors import VibtoolError
from vibtool.readers import SignalOutcome, read_signal, read_signal_outcomes
from vibtool.series.request import Signal, SignalRequest

Alone = tuple[Signal | tuple[type, str], set[str]]


def _alone(source: Path, request: SignalRequest) -> Alone:
    """What ``read_signal`` gives for one request alone: the signal or the error, and the warnings."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        try:
            got: Signal | tuple[type, str] = read_signal(source, request)
        except VibtoolError as exc:
            got = (type(exc), str(exc))
    return got, {str(w.message) for w in seen}


def assert_outcomes(source: Path, requests: list[SignalRequest]) -> list[SignalOutcome]:
    """Each outcome is its request's ``read_signal`` alone: signal or error, and warnings."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        outcomes = read_signal_outcomes(source, requests)
    assert not seen, [str(w.message) for w in seen]  # recorded in the outcomes, not issued
    assert len(outcomes) == len(requests)
    for request, outcome in zip(requests, outcomes, strict=True):
        got, said = _alone(source, request)
        if isinstance(got, tuple):
            assert outcome.signal is None and outcome.error is not None, request.signal
            assert (type(outcome.error), str(outcome.error)) == got
        else:
            assert outcome.error is None and outcome.signal is not None, outcome.error
            assert_same_signal(outcome.signal, got)
        assert {str(w.message) for w in outcome.warnings} == said, request.signal
    return outcomes


def _requests(signals: list[str], **options: object) -> list[SignalRequest]:
    return [SignalRequest(signal=s, **options) for s in signals]  # type: ignore[arg-type]


# --------------------------------------------------------------------------- real logs


@pytest.mark.parametrize("log", REAL_LOGS, ids=REAL_IDS)
def test_real_logs(log: Path) -> None:
    try:
        signals = signals_of(log)
    except VibtoolError:
        pytest.skip("vibtool cannot list this log")
    if not signals:
        pytest.skip("no numeric signals")
    table = log.suffix in (".csv", ".parquet")
    if table:
        bad = ["no_such_column"]
    else:
        bad = [f"{signals[0].split('.')[0]}.no_such_field", "/no/such/topic.x"]
    assert_outcomes(log, _requests([*signals, *bad]))
    options = {"nan": "drop", "dedupe": True} if table else {"time_source": "log"}
    assert_outcomes(log, _requests([bad[-1], *signals[::-1]], **options))


# --------------------------------------------------------------------------- generated logs


def _jitter_messages(store, *, ros1: bool):
    """The stiff log's topics and ``/jit``, a wrench topic at 1 kHz with one irregular step."""
    yield from stiff_messages(store, ros1=ros1, log_offset_ns=150_000)
    for k in range(1500):
        ns = EPOCH_NS + k * 1_000_000 + (400_000 if k >= 700 else 0) + 7000
        yield (
            "/jit",
            "geometry_msgs/msg/WrenchStamped",
            ns,
            wrench_message(store, ns, math.sin(k / 10), ros1=ros1),
        )


def _json_mcap(path: Path) -> Path:
    records = []
    for k in range(2000):
        ns = EPOCH_NS + k * 1_000_000
        records.append(("/a", ns, {"x": math.sin(k / 20), "y": math.cos(k / 30)}))
        step = 400_000 if k == 1000 else 0
        records.append(("/j", ns + 2000 + step, {"v": math.sin(k / 7)}))
    return write_json_mcap(path, records)


def _csv(path: Path) -> Path:
    n = 600
    time = np.arange(n) / 200.0
    time[300:] += 0.002  # one irregular step: every column's warning
    rng = np.random.default_rng(5)
    frame = pd.DataFrame(
        {
            "time": time,
            "a": rng.standard_normal(n),
            "b": rng.standard_normal(n),
            "gappy": np.where(np.arange(n) % 40 == 3, np.nan, 1.0),
            "text": ["x"] * n,
        }
    )
    frame.to_csv(path, index=False)
    return path


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("outcomes")
    return {
        "csv": _csv(folder / "log.csv"),
        "json_mcap": _json_mcap(folder / "json.mcap"),
        "ros1": write_ros1_bag(folder / "jit.bag", _jitter_messages(noetic(), ros1=True)),
        "ros2_sqlite3": write_ros2_bag(folder / "jit", _jitter_messages(humble(), ros1=False)),
        "ros2_mcap": write_ros2_bag(
            folder / "jit_mcap", _jitter_messages(humble(), ros1=False), storage="mcap"
        ),
    }


BAG = [
    "/wrench.wrench.force.x",
    "/jit.wrench.force.x",
    "/wrench.no_such_field",
    "/twist.twist.linear.x",
    "/no/such/topic.x",
    "/jit.wrench.torque.z",
    "/wrench.wrench.torque.y",
]
SIGNALS = {
    "csv": ["a", "no_such_column", "gappy", "b", "text"],
    "json_mcap": ["/a.x", "/j.v", "/a.no_such_field", "/no/such/topic.x", "/a.y"],
    "ros1": BAG,
    "ros2_sqlite3": BAG,
    "ros2_mcap": BAG,
}


@pytest.mark.parametrize("kind", list(SIGNALS))
def test_generated_logs(logs: dict[str, Path], kind: str) -> None:
    signals = SIGNALS[kind]
    outcomes = assert_outcomes(logs[kind], _requests(signals))
    assert any(o.error for o in outcomes) and any(o.signal for o in outcomes)
    said = [{str(w.message) for w in o.warnings} for o in outcomes]
    if kind != "csv":  # the irregular topic's warning, its signals' only
        for signal, messages in zip(signals, said, strict=True):
            irregular = any("irregular" in m for m in messages)
            assert irregular == signal.startswith(("/jit.wrench", "/j.v")), signal
    assert_outcomes(logs[kind], _requests(signals[::-1]))


def test_ros2_csv_output(tmp_path: Path) -> None:
    """``ros2 topic echo --csv`` output, read once, with a field that does not exist."""
    rng = np.random.default_rng(1)
    lines = []
    for k in range(300):
        ns = EPOCH_NS + k * 2_000_000 + (300_000 if k >= 150 else 0)
        f = ",".join(repr(float(v)) for v in rng.standard_normal(6))
        lines.append(f"{ns // 10**9},{ns % 10**9},tool,{f}")
    log = tmp_path / "echo.csv"
    log.write_text("\n".join(lines) + "\n")
    fields = ["wrench.force.x", "wrench.no_such_field", "wrench.torque.z"]
    requests = _requests(fields, ros2_csv="geometry_msgs/msg/WrenchStamped")
    outcomes = assert_outcomes(log, requests)
    assert [o.error is None for o in outcomes] == [True, False, True]


def test_result_holds_its_warnings_and_raises_its_error(logs: dict[str, Path]) -> None:
    outcomes = read_signal_outcomes(logs["json_mcap"], _requests(["/j.v", "/a.no_such_field"]))
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        signal = outcomes[0].result()
    assert not seen  # warnings are data: the signal holds them, the caller says them
    assert np.array_equal(signal.value, outcomes[0].signal.value)
    assert list(signal.warnings) == [w.message.args[0] for w in outcomes[0].warnings]
    assert any("irregular" in w for w in signal.warnings)
    with pytest.raises(VibtoolError) as caught:
        outcomes[1].result()
    assert caught.value is outcomes[1].error


def test_errors_of_the_whole_log_are_raised(tmp_path: Path, logs: dict[str, Path]) -> None:
    missing = tmp_path / "missing.bag"
    with pytest.raises(VibtoolError, match="does not exist"):
        read_signal_outcomes(missing, _requests(["/a.x", "/b.y"]))
    damaged = tmp_path / "damaged.bag"
    damaged.write_bytes(logs["ros1"].read_bytes()[:40])
    with pytest.raises(VibtoolError) as caught:
        read_signal_outcomes(damaged, _requests(["/wrench.wrench.force.x", "/b.y"]))
    alone, _said = _alone(damaged, SignalRequest(signal="/b.y"))
    assert isinstance(alone, tuple) and str(caught.value) == alone[1]
    assert read_signal_outcomes(logs["csv"], []) == []


def test_copies_read_alike(tmp_path: Path, logs: dict[str, Path]) -> None:
    """A fresh copy of a log (nothing read before is cached for it) gives the same outcomes."""
    copy = tmp_path / "copy"
    shutil.copytree(logs["ros2_sqlite3"], copy)
    assert_outcomes(copy, _requests(BAG))
