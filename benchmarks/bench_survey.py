"""Speed of ``vibtool survey`` against the targets of issue 10, from one run.

Run: ``python benchmarks/bench_survey.py`` (``--loop N``: how many ``vibtool
analyze`` processes the shell loop runs, default 20, scaled to 200; ``--loop
200`` runs them all; ``--keep DIR`` writes the logs into DIR and reuses them).
About two minutes.

1. 200 CSV logs of 5000 rows (500 Hz, a 20 Hz burst in each, seeds differ):
   ``vibtool survey DIR --signal velocity -o survey.json`` as one process
   (default ``--jobs``: the cores), against a shell loop of ``vibtool analyze
   LOG --signal velocity`` processes, one per log. Target: >= 10x.
2. 4 Parquet logs of 2,000,000 samples: ``vibtool survey DIR --jobs 2`` against
   ``--jobs 1``, whole processes (target >= 1.6x on 2 cores), timed in turns so
   that both see the same machine. Beside it, what bounds it:

   * the machine's ceiling at that moment: a CPU-bound numpy task (sorting a
     cached array, no new memory) in one process, then in two side by side
     (2.00x on two free cores; less when the cores are shared), and the same
     for a task that touches new memory (a fresh process's first use of its
     memory, which a survey worker pays on its first log);
   * the start-up's bound (Amdahl): ``--jobs 1`` on one log is the fixed cost
     (interpreter, imports, the kernel, the first log's fresh memory) plus one
     log; on two ideal cores ``--jobs 2`` cannot take less than that plus one
     more log;
   * the work alone: :func:`vibtool.survey.survey` called again in a process
     that already has everything loaded (``jobs=2`` finds the workers the last
     survey of the process left, warm).
   * the same four logs as CSV, where each log is more work (parsing text)
     against the same start-up: how the speed-up grows with the work to share.

   And ``--scheduler`` on a two-worker ``dask.distributed.LocalCluster``
   (processes, one thread each, started as ``dask worker --preload
   vibtool.survey.warm`` starts them: loading the kernel and the readers once,
   as the forkserver of ``--jobs`` does; target: within 20 % of ``--jobs 2``,
   timed in turns with it). The cluster is started before the clock; its first
   survey (its workers' first logs, in fresh memory) and its best are shown.

Each figure is the best of a few repeats (the machine is shared: other work only
adds time). Not a test: it prints, and checks only that every way gives the
same rows.
"""

from __future__ import annotations

import argparse
import functools
import json
import multiprocessing
import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
from _timing import best_of

RATE = 500.0
SMALL_LOGS, SMALL_ROWS = 200, 5000
LARGE_LOGS, LARGE_ROWS = 4, 2_000_000


def signal(n: int, seed: int) -> pd.DataFrame:
    """Time and a velocity: slow motion, a 20 Hz vibration in bursts, noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / RATE
    burst = (np.sin(2 * np.pi * 0.05 * t + seed) > 0.5) * 0.05 * np.sin(2 * np.pi * 20 * t)
    v = 0.05 * np.sin(2 * np.pi * 0.2 * t) + burst + 0.0002 * rng.standard_normal(n)
    return pd.DataFrame({"time": t, "velocity": v})


def make_logs(root: Path) -> tuple[Path, Path]:
    """The small CSV logs and the large Parquet logs (reused when already there)."""
    small, large = root / "small", root / "large"
    if not (small / f"log{SMALL_LOGS - 1:03d}.csv").exists():
        small.mkdir(parents=True, exist_ok=True)
        for k in range(SMALL_LOGS):
            signal(SMALL_ROWS, k).to_csv(small / f"log{k:03d}.csv", index=False)
    if not (large / f"big{LARGE_LOGS - 1}.parquet").exists():
        large.mkdir(parents=True, exist_ok=True)
        for k in range(LARGE_LOGS):
            signal(LARGE_ROWS, 1000 + k).to_parquet(large / f"big{k}.parquet")
    text = root / "large_csv"
    if not (text / f"big{LARGE_LOGS - 1}.csv").exists():
        text.mkdir(parents=True, exist_ok=True)
        for k in range(LARGE_LOGS):
            signal(LARGE_ROWS, 1000 + k).to_csv(text / f"big{k}.csv", index=False)
    return small, large


def vibtool() -> list[str]:
    beside = Path(sys.executable).with_name("vibtool")
    return [str(beside)] if beside.exists() else [sys.executable, "-m", "vibtool"]


def small_logs(small: Path, loop: int, out: Path) -> None:
    logs = sorted(small.glob("*.csv"))
    survey_cmd = [*vibtool(), "survey", str(small), "--signal", "velocity", "-o", str(out)]

    def survey() -> None:
        out.unlink(missing_ok=True)
        subprocess.run(survey_cmd, check=True, stderr=subprocess.DEVNULL)

    one = [*vibtool(), "analyze", "{}", "--signal", "velocity", "--format", "json"]
    script = "for f in " + " ".join(map(str, logs[:loop])) + "; do "
    script += " ".join(one).replace("{}", '"$f"') + " > /dev/null; done"

    def shell_loop() -> None:
        subprocess.run(["bash", "-c", script], check=True, stderr=subprocess.DEVNULL)

    surveyed = best_of(3, survey)
    looped = best_of(1, shell_loop) * len(logs) / loop
    scaled = "" if loop == len(logs) else f" ({loop} timed, scaled to {len(logs)})"
    print(f"{len(logs)} logs of {SMALL_ROWS} rows, whole processes:")
    print(f"  vibtool survey (jobs = cores = {os.cpu_count()}): {surveyed:8.2f} s")
    print(f"  shell loop of vibtool analyze{scaled}: {looped:8.2f} s")
    print(f"  ratio {looped / surveyed:6.1f}x  (target >= 10x)")


def in_turns(repeats: int, funcs: dict[str, Callable[[], object]]) -> dict[str, float]:
    """The best wall time (s) of each function, called in turns so all see the same machine."""
    best = dict.fromkeys(funcs, float("inf"))
    for _ in range(repeats):
        for name, func in funcs.items():
            best[name] = min(best[name], best_of(1, func))
    return best


def _sorts() -> None:
    """CPU-bound, no new memory: sort a cached array again and again."""
    values = np.random.default_rng(0).standard_normal(20_000)
    for _ in range(1500):
        np.sort(values)


def _fresh_memory() -> None:
    """What a fresh worker's first log pays: first use of 256 MB of new memory."""
    for _ in range(16):
        np.ones(2_000_000)  # 16 MB, given back when freed (glibc's default)


def side_by_side(task: Callable[[], None]) -> float:
    """Throughput of two processes running ``task`` side by side against one: 2.0 at best."""
    ctx = multiprocessing.get_context("fork")  # before the cluster's threads exist

    def run(n: int) -> None:
        procs = [ctx.Process(target=task) for _ in range(n)]
        for proc in procs:
            proc.start()
        for proc in procs:
            proc.join()

    best = in_turns(3, {"one": lambda: run(1), "two": lambda: run(2)})
    return 2 * best["one"] / best["two"]


def _in_process(large: Path) -> dict[str, float]:
    """The library call in a process that has it all loaded: the survey's work alone."""
    from vibtool.survey import survey

    ways = {
        f"jobs={jobs}": functools.partial(survey, [large], ["velocity"], jobs=jobs)
        for jobs in (1, 2)
    }
    for func in ways.values():
        func()  # load everything: the readers, the kernel, the forkserver
    return in_turns(2, ways)


def whole(folder: Path, rows: dict, name: str, *how: str) -> Callable[[], None]:
    """A survey of ``folder`` as one process, its rows kept in ``rows[name]``."""
    out = folder.with_name(folder.name + ".json")
    base = [*vibtool(), "survey", str(folder), "--signal", "velocity", "-o", str(out), "--force"]

    def once() -> None:
        subprocess.run([*base, *how], check=True, stderr=subprocess.DEVNULL)
        rows[name] = json.loads(out.read_text())

    return once


def speed_up(folder: Path, glob: str, rows: dict) -> tuple[float, ...]:
    """``--jobs 1``, ``--jobs 2`` and one log, whole processes; per further log; the bound."""
    first = sorted(map(str, folder.glob(glob)))[0]
    one_log = [*vibtool(), "survey", first, "--signal", "velocity", "--jobs", "1"]
    times = in_turns(
        3,
        {
            "jobs=1": whole(folder, rows, "jobs=1", "--jobs", "1"),
            "jobs=2": whole(folder, rows, "jobs=2", "--jobs", "2"),
            "one log": lambda: subprocess.run(one_log, check=True, capture_output=True),
        },
    )
    one, two, single = times["jobs=1"], times["jobs=2"], times["one log"]
    per_log = (one - single) / (LARGE_LOGS - 1)  # a log once the process is warm
    bound = one / (single + per_log * (LARGE_LOGS / 2 - 1))
    return one, two, single, per_log, bound


def large_logs(large: Path, dask_too: bool = True) -> None:
    rows: dict = {}
    cpu, memory = side_by_side(_sorts), side_by_side(_fresh_memory)
    one, two, single, per_log, bound = speed_up(large, "*.parquet", rows)
    work = _in_process(large)
    ratio = work["jobs=1"] / work["jobs=2"]
    # issue 19: the target on the library call, where start-up does not count
    print(f"{LARGE_LOGS} logs of {LARGE_ROWS:,} samples, survey() in a warm process:")
    print(
        f"  jobs=1 {work['jobs=1']:5.2f} s, jobs=2 {work['jobs=2']:5.2f} s: {ratio:4.2f}x"
        f"  (target >= 1.6x {'PASS' if ratio >= 1.6 else 'FAIL'})"
    )
    print(
        f"  beside it, whole processes: --jobs 1 {one:5.2f} s, --jobs 2 {two:5.2f} s:"
        f" {one / two:4.2f}x; start-up bound on two ideal cores {bound:4.2f}x"
    )
    print(
        f"  this machine now, two processes against one: CPU-bound numpy {cpu:4.2f}x,"
        f" first use of new memory {memory:4.2f}x  (2.00x on two free cores)"
    )
    if not dask_too:
        return
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2,
            processes=True,
            threads_per_worker=1,
            dashboard_address=None,
            preload=["vibtool.survey.warm"],  # as `dask worker --preload vibtool.survey.warm`
        ) as cluster,
        Client(cluster),
    ):
        address = cluster.scheduler_address
        cold = best_of(
            1, whole(large, rows, "dask", "--scheduler", address)
        )  # the workers' first logs
        dask = in_turns(
            2,
            {
                "dask": whole(large, rows, "dask", "--scheduler", address),
                "jobs=2": whole(large, rows, "jobs=2", "--jobs", "2"),
            },
        )
    warm, two_now = min(cold, dask["dask"]), dask["jobs=2"]
    assert rows["jobs=1"] == rows["jobs=2"] == rows["dask"], "the executors disagree"
    print(f"{LARGE_LOGS} logs of {LARGE_ROWS:,} samples, whole processes:")
    print(f"  --jobs 1: {one:8.2f} s")
    print(f"  --jobs 2: {two:8.2f} s   speed-up {one / two:4.2f}x  (target >= 1.6x)")
    print("  what bounds it:")
    print(
        f"    this machine now, two processes against one: CPU-bound numpy {cpu:4.2f}x,"
        f" first use of new memory {memory:4.2f}x  (2.00x on two free cores)"
    )
    print(
        f"    start-up: --jobs 1 on one log {single:5.2f} s, each further log {per_log:5.2f} s;"
        f" on two ideal cores --jobs 2 gives at most {bound:4.2f}x"
    )
    print(
        f"    the work alone (survey() again in a warm process): jobs=1 {work['jobs=1']:5.2f} s,"
        f" jobs=2 {work['jobs=2']:5.2f} s: {work['jobs=1'] / work['jobs=2']:4.2f}x"
    )
    one, two, single, per_log, bound = speed_up(large.with_name("large_csv"), "*.csv", {})
    print("  the same logs as CSV (more work a log: parsing text):")
    print(
        f"    --jobs 1: {one:6.2f} s, --jobs 2: {two:6.2f} s, speed-up {one / two:4.2f}x;"
        f" start-up {single:5.2f} s, each further log {per_log:5.2f} s, bound {bound:4.2f}x"
    )
    print(
        f"  --scheduler (LocalCluster, 2 workers): first {cold:6.2f} s, best {warm:6.2f} s;"
        f" --jobs 2 beside it {two_now:6.2f} s: first {cold / two_now - 1:+.0%},"
        f" best {warm / two_now - 1:+.0%}  (target within 20 %)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--loop", type=int, default=20, help="analyze processes to time")
    parser.add_argument("--keep", type=Path, help="write the logs here and reuse them")
    parser.add_argument(
        "--large", action="store_true", help="only the 2 M-sample logs, without dask"
    )
    args = parser.parse_args()
    root = args.keep or Path(tempfile.mkdtemp(prefix="bench_survey."))
    try:
        small, large = make_logs(root)
        with open("/proc/loadavg") as load:
            print(f"load average before: {load.read().split()[0]} on {os.cpu_count()} cores")
        if not args.large:
            small_logs(small, min(args.loop, SMALL_LOGS), root / "survey.json")
        large_logs(large, dask_too=not args.large)
    finally:
        if args.keep is None:
            shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
