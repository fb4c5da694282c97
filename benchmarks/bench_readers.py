"""Speed of reading one field from a large ROS 2 log, against the target of issue 3.

Run: ``python benchmarks/bench_readers.py`` (``--quick`` for 200,000 messages,
``--keep DIR`` to write the logs into DIR and reuse them on the next run).

It writes a 1,000,000-message ``geometry_msgs/msg/WrenchStamped`` topic at
500 Hz (a 20 Hz vibration riding on a slow motion in ``wrench.force.x``) three
ways, each with a real writer: a plain MCAP file (``mcap``'s Writer, ros2msg
schema, zstd chunks), a ROS 2 bag with sqlite3 storage and a ROS 2 bag with
mcap storage (``rosbags.rosbag2.Writer``). For each file, in the same run:

* ``vibtool analyze FILE --signal /wrench.wrench.force.x -o out.parquet`` end to
  end as a subprocess of the installed ``vibtool``, and the same with CSV on
  stdout sent to /dev/null: target <= 3 s;
* a plain loop of rosbags ``AnyReader`` + ``deserialize_cdr`` extracting the same
  field (what reading costs without the fast path);
* the fast path alone;

and the ratio loop / analyze: target >= 5. Each timing is the best of several
repeats.

``--whole`` (issue 19) measures instead, alternated in one run, the whole process
on 1 M samples: ``vibtool analyze`` of a Parquet file and of the plain MCAP file
with ``-o out.parquet`` against the floor (a fresh ``python -c`` that reads the
same Parquet file with pyarrow and writes five float64 columns): target <= 1.3x;
and ``-o out.csv`` against ``-o out.parquet``: target <= 0.3 s more. Modules are
byte-compiled first, as an installed package has them. Not a test: it prints, it does not assert (except that the fast path
and the loop read the same numbers).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _timing import best_of, installed_env

RATE = 500.0
TOPIC = "/wrench"
MSGTYPE = "geometry_msgs/msg/WrenchStamped"
FIELD = ("wrench", "force", "x")
SIGNAL = TOPIC + "." + ".".join(FIELD)
START_NS = 1_700_000_000 * 10**9


def make_force(n: int, seed: int = 0) -> np.ndarray:
    """A stiff-interaction-like force: slow push, a 20 Hz vibration in bursts, sensor noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / RATE
    burst = (np.sin(2 * np.pi * 0.05 * t) > 0.5) * 1.5 * np.sin(2 * np.pi * 20 * t)
    return 8.0 * np.sin(2 * np.pi * 0.2 * t) + burst + 0.05 * rng.standard_normal(n)


def serialized_messages(n: int, typestore) -> tuple[np.ndarray, list[bytes]]:
    """Log times (ns) and CDR payloads of ``n`` WrenchStamped messages, each serialised by rosbags."""
    types = typestore.types
    stamp, header = types["builtin_interfaces/msg/Time"], types["std_msgs/msg/Header"]
    wrench, vector = types["geometry_msgs/msg/Wrench"], types["geometry_msgs/msg/Vector3"]
    msg = types[MSGTYPE]
    force = make_force(n).tolist()
    log_ns = START_NS + (np.arange(n) * (10**9 / RATE)).astype(np.int64)
    torque = vector(0.01, -0.02, 0.03)
    serialize = typestore.serialize_cdr
    payloads = []
    for fx, ns in zip(force, log_ns.tolist()):
        head = header(stamp(ns // 10**9, ns % 10**9), "ft_sensor")
        body = wrench(vector(fx, 0.5 * fx, -2.0), torque)
        payloads.append(bytes(serialize(msg(head, body), MSGTYPE)))
    return log_ns, payloads


def write_plain_mcap(path: Path, log_ns: np.ndarray, payloads: list[bytes], typestore) -> None:
    """An MCAP file (ros2 profile, cdr, zstd chunks) written with ``mcap``'s Writer."""
    from mcap.writer import Writer

    with open(path, "wb") as f:
        writer = Writer(f)
        writer.start(profile="ros2", library="vibtool benchmark")
        schema = writer.register_schema(
            MSGTYPE, "ros2msg", typestore.generate_msgdef(MSGTYPE, ros_version=2)[0].encode()
        )
        channel = writer.register_channel(TOPIC, "cdr", schema)
        for seq, (ns, data) in enumerate(zip(log_ns.tolist(), payloads)):
            writer.add_message(channel, log_time=ns, data=data, publish_time=ns, sequence=seq)
        writer.finish()


def write_rosbag2(
    path: Path, log_ns: np.ndarray, payloads: list[bytes], typestore, storage: str
) -> None:
    """A ROS 2 bag directory written with ``rosbags.rosbag2.Writer``."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    plugin = StoragePlugin.SQLITE3 if storage == "sqlite3" else StoragePlugin.MCAP
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        conn = writer.add_connection(TOPIC, MSGTYPE, typestore=typestore)
        for ns, data in zip(log_ns.tolist(), payloads):
            writer.write(conn, ns, data)


def make_logs(folder: Path, n: int) -> dict[str, Path]:
    """Write (or reuse, when already in ``folder``) the three logs of ``n`` messages."""
    from rosbags.typesys import Stores, get_typestore

    folder.mkdir(parents=True, exist_ok=True)
    stamp = folder / f"complete-{n}"
    logs = {
        "mcap": folder / "wrench.mcap",
        "bag-sqlite3": folder / "bag_sqlite3",
        "bag-mcap": folder / "bag_mcap",
    }
    if not stamp.exists():
        for old in folder.glob("complete-*"):  # logs of another size are about to go
            old.unlink()
        for path in logs.values():
            if path.is_dir():
                shutil.rmtree(path)
            else:
                path.unlink(missing_ok=True)
        typestore = get_typestore(Stores.ROS2_HUMBLE)
        start = time.perf_counter()
        log_ns, payloads = serialized_messages(n, typestore)
        write_plain_mcap(logs["mcap"], log_ns, payloads, typestore)
        write_rosbag2(logs["bag-sqlite3"], log_ns, payloads, typestore, "sqlite3")
        write_rosbag2(logs["bag-mcap"], log_ns, payloads, typestore, "mcap")
        stamp.touch()
        print(f"wrote {n:,} messages x 3 logs in {time.perf_counter() - start:.1f} s into {folder}")
    return logs


def storage_file(log: Path) -> Path:
    """The ``.db3``/``.mcap`` file of a bag directory, or the file itself."""
    if log.is_dir():
        return next(p for p in sorted(log.iterdir()) if p.suffix in (".db3", ".mcap"))
    return log


def rosbags_loop(log: Path) -> tuple[np.ndarray, np.ndarray]:
    """The plain way: every message deserialised by rosbags, the field picked out of it."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    times, values = [], []
    with AnyReader([log], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        conns = [c for c in reader.connections if c.topic == TOPIC]
        deserialize = reader.deserialize
        for conn, t, raw in reader.messages(connections=conns):
            times.append(t)
            values.append(deserialize(raw, conn.msgtype).wrench.force.x)
    return np.array(times, dtype=np.int64), np.array(values)


def fast_path(log: Path):
    """The fast path alone, through the reader's open log, with its typestore."""
    from vibtool.readers.messages._fastcdr import fast_fields
    from vibtool.readers.messages.files import keep_open
    from vibtool.readers.messages.rosbag import open_rosbags

    storage = storage_file(log)
    with keep_open(), open_rosbags(storage, str(storage), None) as reader:
        return fast_fields(reader, TOPIC, MSGTYPE, [FIELD], reader.typestore)[0]


def vibtool_command() -> list[str]:
    exe = shutil.which("vibtool") or str(Path(sys.executable).with_name("vibtool"))
    return [exe] if Path(exe).exists() else [sys.executable, "-m", "vibtool"]


def run_analyze(log: Path, out: Path | None, signal: str = SIGNAL) -> float | str:
    """Wall time of one ``vibtool analyze`` (to ``out``, or CSV to /dev/null), or why it failed."""
    cmd = [*vibtool_command(), "analyze", str(log), "--signal", signal]
    if out is not None:
        cmd += ["-o", str(out), "--force"]
    start = time.perf_counter()
    done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        return (done.stderr.strip().splitlines() or [f"exit status {done.returncode}"])[-1]
    return wall


def best_analyze(repeats: int, log: Path, out: Path | None, signal: str = SIGNAL) -> float | str:
    """The best of ``repeats`` runs, or the first failure's message."""
    best = float("inf")
    for _ in range(repeats):
        got = run_analyze(log, out, signal)
        if isinstance(got, str):
            return got
        best = min(best, got)
    return best


def figure(value: float | str, target: str = "") -> str:
    if isinstance(value, str):
        return f"not available ({value})"
    return f"{value:.2f} s{target}"


def bench_log(name: str, log: Path, tmp: Path, repeats: int) -> dict[str, float | str]:
    loop_ns, loop_values = rosbags_loop(log)  # also warms the page cache
    loop = best_of(max(1, repeats - 1), lambda: rosbags_loop(log))
    got = fast_path(log)
    fast: float | str = "the fast path did not apply"
    if got is not None:
        assert np.array_equal(got[2], loop_values) and np.array_equal(got[0], loop_ns)
        fast = best_of(repeats, lambda: fast_path(log))
    run_analyze(log, tmp / "warm.parquet")  # load the observer kernel's cache
    parquet = best_analyze(repeats, log, tmp / "out.parquet")
    csv = best_analyze(repeats, log, None)
    return {
        "log": name,
        "messages": len(loop_ns),
        "loop_s": loop,
        "fast_s": fast,
        "parquet_s": parquet,
        "csv_s": csv,
    }


def floor_from_parquet(log: Path, tmp: Path, repeats: int) -> float | str:
    """``vibtool analyze`` on the same samples already in a Parquet file: all but the reading."""
    import pandas as pd

    times, values = rosbags_loop(log)
    table = tmp / "samples.parquet"
    pd.DataFrame({"time": (times - times[0]) / 1e9, "force": values}).to_parquet(table)
    return best_analyze(repeats, table, tmp / "floor.parquet", "force")


#: The floor of a whole ``analyze`` to Parquet: read the file, write five float64 columns.
PARQUET_FLOOR = (
    "import sys, pyarrow as pa, pyarrow.parquet as pq; t = pq.read_table(sys.argv[1]); "
    "c = t.column(1); pq.write_table(pa.table({k: c for k in 'abcde'}), sys.argv[2])"
)


def whole_process(n: int, tmp: Path, repeats: int) -> None:
    """Parquet and MCAP in, Parquet and CSV out, beside the pyarrow floor, alternated."""
    import pandas as pd
    from rosbags.typesys import Stores, get_typestore

    log_ns, payloads = serialized_messages(n, get_typestore(Stores.ROS2_HUMBLE))
    mcap = tmp / "big.mcap"
    write_plain_mcap(mcap, log_ns, payloads, get_typestore(Stores.ROS2_HUMBLE))
    del payloads
    table = tmp / "big.parquet"
    pd.DataFrame({"time": (log_ns - log_ns[0]) / 1e9, "v": make_force(n)}).to_parquet(table)
    vib = vibtool_command()
    runs = {
        FLOOR: [
            sys.executable, "-c", PARQUET_FLOOR, str(table), str(tmp / "floor.parquet")
        ],
        "analyze big.parquet -o out.parquet": [
            *vib, "analyze", str(table), "--signal", "v", "-o", str(tmp / "a.parquet"), "--force"
        ],
        "analyze big.parquet -o out.csv": [
            *vib, "analyze", str(table), "--signal", "v", "-o", str(tmp / "a.csv"), "--force"
        ],
        "analyze big.mcap -o out.parquet": [
            *vib, "analyze", str(mcap), "--signal", SIGNAL, "-o", str(tmp / "m.parquet"), "--force"
        ],
        "analyze big.mcap -o out.csv": [
            *vib, "analyze", str(mcap), "--signal", SIGNAL, "-o", str(tmp / "m.csv"), "--force"
        ],
    }  # fmt: skip
    best = {name: float("inf") for name in runs}
    cpu = dict(best)  # CPU time (user + system) of the process: what load changes least
    env = installed_env(tmp / "pyc")
    for _ in range(repeats + 1):  # the first round byte-compiles, warms the caches; best of all
        for name, cmd in runs.items():
            start, before = time.perf_counter(), _children_cpu()
            subprocess.run(cmd, check=True, capture_output=True, env=env)
            best[name] = min(best[name], time.perf_counter() - start)
            cpu[name] = min(cpu[name], _children_cpu() - before)
    print(f"whole process, {n:,} samples, best of {repeats + 1}, alternated (wall; CPU):")
    for name in runs:
        print(
            f"  {name:<40} {best[name]:6.2f} s  {best[name] / best[FLOOR]:5.2f} x floor;"
            f"  CPU {cpu[name]:6.2f} s  {cpu[name] / cpu[FLOOR]:5.2f} x floor"
        )
    for source in ("big.parquet", "big.mcap"):
        for what, times in (("wall", best), ("CPU", cpu)):
            ratio = times[f"analyze {source} -o out.parquet"] / times[FLOOR]
            extra = (
                times[f"analyze {source} -o out.csv"] - times[f"analyze {source} -o out.parquet"]
            )
            print(
                f"  {source}, {what}: Parquet out {ratio:.2f} x floor (target <= 1.3 "
                f"{'PASS' if ratio <= 1.3 else 'FAIL'}); CSV out adds {extra:.2f} s "
                f"(target <= 0.3 {'PASS' if extra <= 0.3 else 'FAIL'})"
            )


FLOOR = "floor: pyarrow read + write 5 columns"


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def report(r: dict[str, float | str]) -> None:
    loop = float(r["loop_s"])
    print(f"{r['log']}, {r['messages']:,} messages:")
    print(f"  rosbags AnyReader + deserialize_cdr loop: {loop:.2f} s")
    fast = r["fast_s"]
    ratio = f"; {loop / fast:.1f} x faster than the loop" if not isinstance(fast, str) else ""
    print(f"  fast path alone: {figure(fast)}{ratio}")
    for key, label in (("parquet_s", "-o out.parquet"), ("csv_s", "CSV on stdout >/dev/null")):
        wall = r[key]
        if isinstance(wall, str):
            print(f"  vibtool analyze {label}: {figure(wall)}")
            continue
        ok = wall <= 3 and loop / wall >= 5
        print(
            f"  vibtool analyze {label}: {wall:.2f} s (target <= 3 s "
            f"{'PASS' if wall <= 3 else 'FAIL'}); loop / analyze = {loop / wall:.1f} "
            f"(target >= 5 {'PASS' if loop / wall >= 5 else 'FAIL'}) "
            f"{'PASS' if ok else 'FAIL'}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="200,000 messages, fewer repeats")
    parser.add_argument(
        "--keep",
        type=Path,
        default=None,
        help="write the logs into this folder and reuse them next time",
    )
    parser.add_argument(
        "--whole", action="store_true", help="whole processes beside the pyarrow floor (issue 19)"
    )
    args = parser.parse_args()
    n = 200_000 if args.quick else 1_000_000
    repeats = 2 if args.quick else 3
    if args.whole:
        with tempfile.TemporaryDirectory() as scratch:
            whole_process(n, Path(scratch), repeats)
        return

    import vibtool

    print(f"vibtool {vibtool.__version__}, numpy {np.__version__}, {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as scratch:
        tmp = Path(scratch)
        logs = make_logs(args.keep or tmp / "logs", n)
        for name, log in logs.items():
            report(bench_log(name, log, tmp, repeats))
        floor = floor_from_parquet(logs["bag-sqlite3"], tmp, repeats)
        print(
            f"for scale: vibtool analyze on the same samples in a Parquet file "
            f"-o out.parquet: {figure(floor)}"
        )


if __name__ == "__main__":
    main()
