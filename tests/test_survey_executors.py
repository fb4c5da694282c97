"""How a survey's executors hand out logs: largest first, no more in flight than workers, warm.

Held to what really happens in the worker processes: a ``before_read`` hook
(run in the process that surveys each log, before it is read) appends one line
per log to a file (which process, and whether that process had the readers'
libraries before its first log). The rows themselves are held to ``analyze``
and to each other in ``test_survey.py``.
"""

from __future__ import annotations

import functools
import os
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from vibtool.series.request import SignalRequest
from vibtool.survey import survey
from vibtool.survey.configs import SignalConfigs
from vibtool.survey.executors import largest_first
from vibtool.survey.run import LogTask


def note(journal: str, path: str) -> None:
    """``before_read``: one line per log: its name, this process, and what it had loaded."""
    loaded = all(m in sys.modules for m in ("pandas", "pyarrow.parquet", "_vibtool_observer"))
    with open(journal, "a") as out:
        out.write(f"{Path(path).name} {os.getpid()} {int(loaded)} {time.time()}\n")


def _logs(root: Path, rows: list[int]) -> list[Path]:
    """CSV logs of the given lengths (a 20 Hz burst in each), named so sorting by name is not size."""
    root.mkdir()
    out = []
    for k, n in enumerate(rows):
        t = np.arange(n) / 500.0
        v = 0.05 * np.sin(2 * np.pi * 0.2 * t) + 0.02 * np.sin(2 * np.pi * 20 * t) * (t > 1)
        path = root / f"log{k}.csv"
        pd.DataFrame({"time": t, "velocity": v}).to_csv(path, index=False)
        out.append(path)
    return out


def _task(path: Path | str) -> LogTask:
    return LogTask(str(path), str(path), ("velocity",), SignalRequest(), SignalConfigs.of(None))


def test_largest_first_by_bytes_ties_in_order(tmp_path):
    sizes = [10, 300, 10, 0, 200]
    for k, size in enumerate(sizes):
        (tmp_path / f"f{k}").write_bytes(b"x" * size)
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "a.db3").write_bytes(b"x" * 150)
    (bag / "metadata.yaml").write_bytes(b"x" * 100)  # a folder counts its files: 250
    paths = [*(tmp_path / f"f{k}" for k in range(len(sizes))), bag, tmp_path / "gone"]
    order = largest_first([_task(p) for p in paths])
    assert order == [1, 5, 4, 0, 2, 3, 6]  # missing: 0 bytes, last with the empty one


def test_local_workers_take_largest_first_and_all_start_warm(tmp_path):
    rows = [3000, 12000, 2000, 9000]  # log1 and log3 are the largest
    logs = _logs(tmp_path / "logs", rows)
    journal = tmp_path / "journal.txt"
    hook = functools.partial(note, str(journal))
    finished: list[float] = []
    pooled = survey(
        logs,
        ["velocity"],
        jobs=2,
        before_read=hook,
        progress=lambda *_: finished.append(time.time()),
    )
    assert pooled == survey(logs, ["velocity"], jobs=1)
    lines = [line.split() for line in journal.read_text().splitlines()]
    began = {name: float(at) for name, _, _, at in lines}
    assert sorted(began) == [p.name for p in logs] and len(finished) == len(logs)
    # two workers, never more logs handed out than free workers, the largest first: the
    # two smaller logs are handed out only once a log has finished (a worker reaches
    # before_read some time after it takes a log, so the largest two may begin in any order)
    assert min(began["log0.csv"], began["log2.csv"]) > finished[0]
    pids = {pid for _, pid, _, _ in lines}
    assert 1 <= len(pids) <= 2 and str(os.getpid()) not in pids  # in at most two workers
    # the forkserver loaded the readers' libraries and the kernel: no worker imports them
    assert all(loaded == "1" for _, _, loaded, _ in lines)


def test_inline_surveys_in_the_given_order_in_this_process(tmp_path):
    logs = _logs(tmp_path / "logs", [2000, 6000, 3000])
    journal = tmp_path / "journal.txt"
    survey(logs, ["velocity"], jobs=1, before_read=functools.partial(note, str(journal)))
    lines = [line.split() for line in journal.read_text().splitlines()]
    assert [name for name, *_ in lines] == ["log0.csv", "log1.csv", "log2.csv"]
    assert {pid for _, pid, *_ in lines} == {str(os.getpid())}


@pytest.mark.parametrize("jobs", [2, 3])
def test_more_workers_than_logs_and_one_log(tmp_path, jobs):
    logs = _logs(tmp_path / "logs", [2500, 4000])
    assert survey(logs, ["velocity"], jobs=jobs) == survey(logs, ["velocity"], jobs=1)
    assert survey(logs[:1], ["velocity"], jobs=jobs) == survey(logs[:1], ["velocity"], jobs=1)
