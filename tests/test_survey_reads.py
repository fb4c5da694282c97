"""A survey reads each log once for all its chosen signals, and its rows are those of one at a time.

A log's signals are read in one :func:`vibtool.readers.read_signal_outcomes`
call (:func:`vibtool.survey.run.survey_log`), also when some of them cannot be
read or their reading warns; that the log is read once is shown by
what the process does, the ``open`` and ``sqlite3.connect`` audit events
(:func:`sys.addaudithook`) on the log's files, as ``tests/test_read_signals.py``
shows it for ``read_signals``. The rows are held to those of surveying each
signal alone (which reads it alone): figures, warnings, notes and errors, on
logs written by the formats' own writers with good signals, signals that
cannot be read, and a signal whose reading warns.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from audit_helpers import fresh_copy, opens
from bag_helpers import EPOCH_NS, stiff_ros1_bag, stiff_ros2_bag, write_json_mcap
from cli_helpers import run_on_a_terminal

from vibtool.series.request import SignalRequest
from vibtool.survey import survey


def _json_mcap(path: Path, *, jitter: bool = False) -> Path:
    """Two topics of 1 kHz samples (``/a`` with two fields), ``/j`` with an irregular step if ``jitter``."""
    records = []
    for k in range(2000):
        t = k / 1000
        ns = EPOCH_NS + k * 1_000_000
        records.append(("/a", ns, {"x": math.sin(2 * math.pi * 7 * t), "y": math.cos(3 * t)}))
        records.append(("/b", ns + 1000, {"z": 0.5 * math.sin(2 * math.pi * 11 * t) + 0.1 * t}))
        step = 400_000 if jitter and k == 1000 else 0
        records.append(("/j", ns + 2000 + step, {"v": math.sin(2 * math.pi * 5 * t)}))
    return write_json_mcap(path, records)


def _logs(tmp_path: Path) -> dict[str, tuple[Path, list[str]]]:
    """Logs and good signals of each, on more than one topic."""
    return {
        "json_mcap": (_json_mcap(tmp_path / "plain.mcap"), ["/a.x", "/a.y", "/b.z"]),
        "ros1": (
            stiff_ros1_bag(tmp_path / "stiff.bag"),
            ["/wrench.wrench.force.x", "/wrench.wrench.force.y", "/twist.twist.linear.x"],
        ),
        "ros2_sqlite3": (
            stiff_ros2_bag(tmp_path / "stiff_ros2"),
            ["/wrench.wrench.force.x", "/wrench.wrench.force.z", "/twist.twist.linear.x"],
        ),
    }


def _key(row: object) -> tuple:
    """A row as comparable values (NaN figures compare equal to each other)."""
    return tuple(
        ("nan",) if isinstance(v, float) and math.isnan(v) else v for v in vars(row).values()
    )


def _rows(log: Path, signals: list[str], **options: object) -> list[tuple]:
    request = SignalRequest(**options)  # type: ignore[arg-type]
    return [_key(r) for r in survey([log], signals, request=request, jobs=1)]


def _alone(log: Path, signals: list[str], **options: object) -> list[tuple]:
    """The rows of surveying each signal alone, in the survey's order."""
    rows = [row for s in signals for row in _rows(log, [s], **options)]
    together = survey([log], signals, request=SignalRequest(**options), jobs=1)  # type: ignore[arg-type]
    order = {r.signal: k for k, r in enumerate(together)}
    return sorted(rows, key=lambda r: order[r[1]])


@pytest.mark.parametrize("kind", ["json_mcap", "ros1", "ros2_sqlite3"])
def test_a_log_is_opened_as_for_one_signal(tmp_path: Path, kind: str) -> None:
    """Three signals on two topics: the file opens of one signal, not three times one."""
    log, signals = _logs(tmp_path)[kind]

    def opened(picked: list[str], where: str) -> list[str]:
        return _survey_opens(log, picked, tmp_path / where)

    one = opened(signals[:1], "one")
    assert one  # the observable works: surveying the log opens it
    every = opened(signals, "every")
    per_topic = list({s.split(".")[0]: s for s in signals}.values())
    assert sorted(every) == sorted(opened(per_topic, "topics"))
    if kind in ("json_mcap", "ros1"):  # one pass over the file for every topic
        assert sorted(every) == sorted(one)
    # reading each signal alone, as the survey did, opens the log once per signal
    alone = [e for k, s in enumerate(signals) for e in opened([s], f"alone{k}")]
    assert len(alone) > len(every)


@pytest.mark.parametrize("kind", ["json_mcap", "ros1", "ros2_sqlite3"])
def test_a_pattern_lists_and_reads_the_log_in_one_opening(tmp_path: Path, kind: str) -> None:
    """A pattern makes the survey list the log, then read it: each file is opened once."""
    log, signals = _logs(tmp_path)[kind]
    topic = signals[0].rsplit(".", 1)[0]
    named = [s for s in signals if s.startswith(topic + ".")]
    pattern = _survey_opens(log, [topic + ".*"], tmp_path / "pattern", rows=None)
    assert pattern and sorted(pattern) == sorted(set(pattern))  # nothing opened twice
    assert sorted(pattern) == sorted(_survey_opens(log, named, tmp_path / "named"))


def _survey_opens(
    log: Path, picked: list[str], where: Path, failed: int = 0, rows: int | None = -1
) -> list[str]:
    """The files a survey of ``picked`` in a fresh copy of ``log`` opens; ``failed`` rows fail."""
    copy = fresh_copy(log, where)
    with opens(copy) as seen:
        got = survey([copy], picked, jobs=1)
    assert rows is None or len(got) == len(picked)
    assert len(got.failed) == failed
    return seen


@pytest.mark.parametrize("kind", ["json_mcap", "ros1", "ros2_sqlite3"])
def test_bad_signals_do_not_read_the_log_again(tmp_path: Path, kind: str) -> None:
    """Good signals with a bad field and an unknown topic: the log is opened as for the good ones."""
    log, good = _logs(tmp_path)[kind]
    topic = good[0].split(".")[0]
    mixed = [good[0], f"{topic}.no_such_field", good[1], "/no/such/topic.x", good[2]]
    assert sorted(_survey_opens(log, mixed, tmp_path / "mixed", failed=2)) == sorted(
        _survey_opens(log, good, tmp_path / "good")
    )


def test_a_warning_does_not_read_the_log_again(tmp_path: Path) -> None:
    """A signal whose reading warns, and a bad one: one pass over the file, as for one signal."""
    log = _json_mcap(tmp_path / "jitter.mcap", jitter=True)
    signals = ["/a.x", "/j.v", "/b.z", "/a.no_such_field"]
    every = _survey_opens(log, signals, tmp_path / "every", failed=1)
    one = _survey_opens(log, ["/j.v"], tmp_path / "one")
    assert one and sorted(every) == sorted(one)


@pytest.mark.parametrize("kind", ["json_mcap", "ros1", "ros2_sqlite3"])
def test_rows_are_those_of_each_signal_alone(tmp_path: Path, kind: str) -> None:
    """Good signals, and good ones with signals that cannot be read: the rows of one at a time."""
    log, good = _logs(tmp_path)[kind]
    topic = good[0].split(".")[0]
    together = _rows(log, good)
    assert together == _alone(log, good)
    assert not survey([log], good, jobs=1).failed
    mixed = [good[0], f"{topic}.no_such_field", good[1], "/no/such/topic.x", good[2]]
    rows = survey([log], mixed, jobs=1)
    assert len(rows.failed) == 2  # each bad signal has its own error row, the good ones figures
    assert {r.signal for r in rows.failed} == {f"{topic}.no_such_field", "/no/such/topic.x"}
    assert len({r.error for r in rows.failed}) == 2
    assert [_key(r) for r in rows] == _alone(log, mixed)


def test_a_warning_of_one_signal_stays_in_its_row(tmp_path: Path) -> None:
    """A signal whose reading warns: its row holds the warning, the other rows do not."""
    log = _json_mcap(tmp_path / "jitter.mcap", jitter=True)
    signals = ["/a.x", "/j.v", "/b.z", "/a.no_such_field"]
    rows = survey([log], signals, jobs=1)
    by_signal = {r.signal: r for r in rows}
    assert any("irregular" in w for w in by_signal["/j.v"].warnings)
    assert not any(
        "irregular" in w for w in by_signal["/a.x"].warnings + by_signal["/b.z"].warnings
    )
    assert by_signal["/a.no_such_field"].error
    assert [_key(r) for r in rows] == _alone(log, signals)


@pytest.mark.parametrize("jobs", [1, 2])
def test_on_a_terminal_only_the_survey_draws_a_bar(tmp_path, jobs):
    # a log's own reading bar ("reading /wrench [...]") would overwrite the bar over logs
    stiff_ros2_bag(tmp_path / "one")
    stiff_ros1_bag(tmp_path / "two.bag")
    status, drawn = run_on_a_terminal(
        "survey", tmp_path, "--signal", "/wrench.wrench.force.*", "--jobs", jobs
    )
    assert status == 0, drawn
    assert "surveying [" in drawn and "force.x" in drawn
    assert "reading /" not in drawn, drawn
    # analyze alone still shows its reading bar on a terminal
    status, drawn = run_on_a_terminal(
        "analyze",
        tmp_path / "two.bag",
        "--signal",
        "/wrench.wrench.force.x",
        "-o",
        tmp_path / "t.csv",
    )
    assert status == 0 and "reading /wrench [" in drawn, drawn
