"""Speed of the observer's C kernel against its floors and targets (issues 2 and 19), as ratios.

Run: ``python benchmarks/bench_observer.py`` (``--quick`` for a smaller, faster run).

* offline observer over 10 million samples in memory vs ``scipy.ndimage.maximum_filter1d``
  plus ``minimum_filter1d`` over the same array and narrow window (the least
  work the method needs), and vs the same loop compiled by numba when numba is
  installed (it is no longer a dependency): target <= 1 x numba;
* ``StreamingObserver.update``, one sample per call: target >= 2.5 M calls/s;
* ``StreamingObserver.process`` in chunks: target >= 20 x 250,000 samples/s;
* ``vibtool analyze - --stream`` on stdin, end to end, as a real process:
  target >= 200,000 rows/s, with peak memory that does not grow with the input;
* ``examples/c/bench_step`` (built with ``make``): nanoseconds one ``vib_step``
  costs in C, against the 1 ms period of a 1 kHz control loop.

Each timing is the best of several repeats in this same run, so machine load
affects all figures alike. Not a test: it prints, it does not assert.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from unittest import mock

import numpy as np
from _timing import best_of
from scipy.ndimage import maximum_filter1d, minimum_filter1d

import vibtool
from vibtool.observer.streaming import StreamingObserver
from vibtool.observer.windows import window_sizes

ROOT = Path(__file__).resolve().parents[1]
RATE = 500.0
CONFIG = vibtool.preset("slider")


def make_signal(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    t = np.arange(n) / RATE
    burst = (np.sin(2 * np.pi * 0.05 * t) > 0.5) * 0.05 * np.sin(2 * np.pi * 12 * t)
    y = 0.2 * np.sin(2 * np.pi * 0.4 * t) + burst + 0.002 * rng.standard_normal(n)
    return t, y


def numba_observe():
    """``vibtool.observe`` with the reference loop compiled by numba in place of the C kernel
    (None without numba): the same checks, windows and result, only the loop differs."""
    try:
        from numba import njit
    except ImportError:
        return None
    sys.path.insert(0, str(ROOT / "tests"))
    from kernel_reference import KernelState, observe_loop

    from vibtool.observer import offline

    compiled = njit(nogil=True)(observe_loop)

    def new_state(h, w, params):
        return KernelState(h, w), h, w, [float(p) for p in params]

    def run(state, t, y):
        ks, h, w, params = state
        out = [np.empty(t.size), np.empty(t.size), np.empty(t.size), np.empty(t.size, np.int8)]
        arrays = (getattr(ks, name) for name in KernelState.__slots__)
        compiled(t, y, h, w, *params, *arrays, *out)
        return tuple(out)

    def observe(t, y):
        with (
            mock.patch.object(offline, "new_state", new_state),
            mock.patch.object(offline, "run", run),
        ):
            return vibtool.observe(t, y, CONFIG)

    return observe


def bench_offline(n: int, repeats: int) -> dict[str, float]:
    """Seconds for the filters, ``observe`` and (with numba) numba's loop in ``observe``,
    each the best of ``repeats``, the three alternated so that load falls on all alike."""
    t, y = make_signal(n)
    h = window_sizes(CONFIG.wide_window, CONFIG.narrow_window, 1 / RATE).half_narrow
    size = 2 * h + 1
    runs = {
        "filters_s": lambda: (maximum_filter1d(y, size), minimum_filter1d(y, size)),
        "observe_s": lambda: vibtool.observe(t, y, CONFIG),
    }
    numba = numba_observe()
    if numba is not None:
        numba(t[:1000], y[:1000])  # compile first
        runs["numba_s"] = lambda: numba(t, y)
    out = {name: float("inf") for name in runs}
    for _ in range(repeats):
        for name, func in runs.items():
            out[name] = min(out[name], best_of(1, func))
    return {"samples": n, **out, "ratio": out["observe_s"] / out["filters_s"]}


def bench_c_step(samples: int) -> float | None:
    """ns per vib_step of examples/c/bench_step (None without make and a C compiler)."""
    if shutil.which("make") is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        build = ["make", "-s", "-C", str(ROOT / "examples" / "c"), f"BUILD={tmp}", "bench_step"]
        if subprocess.run(build, capture_output=True, check=False).returncode != 0:
            return None
        done = subprocess.run(
            [str(Path(tmp) / "bench_step"), f"samples={samples}"],
            capture_output=True,
            text=True,
            check=True,
        )
    return float(done.stdout.split()[0])


def bench_streaming(n: int, chunk: int, repeats: int) -> dict[str, float]:
    t, y = make_signal(n)
    tl, yl = t.tolist(), y.tolist()

    def per_sample():
        update = StreamingObserver(CONFIG, 1 / RATE).update
        for a, b in zip(tl, yl):
            update(a, b)

    def chunked():
        obs = StreamingObserver(CONFIG, 1 / RATE)
        for i in range(0, n, chunk):
            obs.process(t[i : i + chunk], y[i : i + chunk])

    one = n / best_of(repeats, per_sample)
    many = n / best_of(repeats, chunked)
    return {"per_sample_per_s": one, "chunked_per_s": many, "chunk": chunk}


def write_csv(path: Path, n: int) -> None:
    t, y = make_signal(n)
    with open(path, "w") as f:
        f.write("time,velocity\n")
        step = 200_000
        for i in range(0, n, step):
            f.write(
                "".join(
                    f"{a!r},{b!r}\n"
                    for a, b in zip(t[i : i + step].tolist(), y[i : i + step].tolist())
                )
            )


def peak_rss_mib(path: Path) -> tuple[float, float]:
    """Run the stream in a child and return (wall s, child peak RSS MiB)."""
    code = (
        "import resource, subprocess, sys, time, shutil;"
        "cmd=[shutil.which('vibtool') or sys.executable, *([] if shutil.which('vibtool') else "
        "['-m','vibtool']), 'analyze','-','--stream','--signal','velocity'];"
        "f=open(sys.argv[1],'rb'); s=time.perf_counter();"
        "p=subprocess.run(cmd, stdin=f, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE);"
        "w=time.perf_counter()-s;"
        "assert p.returncode==0, p.stderr.decode();"
        "print(w, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss/1024)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(path)], capture_output=True, text=True, check=True
    )
    wall, rss = out.stdout.split()
    return float(wall), float(rss)


def bench_stream_cli(n: int, repeats: int) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as tmp:
        small, big = Path(tmp, "small.csv"), Path(tmp, "big.csv")
        write_csv(small, n // 4)
        write_csv(big, n)
        peak_rss_mib(small)  # byte-compile, warm the file cache
        best = min(peak_rss_mib(big)[0] for _ in range(repeats))
        rss_small = peak_rss_mib(small)[1]
        rss_big = peak_rss_mib(big)[1]
    return {
        "rows": n,
        "wall_s": best,
        "rows_per_s": n / best,
        "rss_small_mib": rss_small,
        "rss_big_mib": rss_big,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes, fewer repeats")
    args = parser.parse_args()
    repeats = 2 if args.quick else 3
    n_off = 1_000_000 if args.quick else 10_000_000
    n_stream = 200_000 if args.quick else 1_000_000
    n_cli = 400_000 if args.quick else 2_000_000

    print(f"vibtool {vibtool.__version__}, numpy {np.__version__}, {os.cpu_count()} cores")
    off = bench_offline(n_off, repeats)
    print(
        f"offline observe, {off['samples']:,} samples: {off['observe_s']:.3f} s "
        f"({off['samples'] / off['observe_s']:,.0f} samples/s); max+min filters "
        f"{off['filters_s']:.3f} s; ratio {off['ratio']:.2f} (target <= 2) "
        f"{'PASS' if off['ratio'] <= 2 else 'FAIL'}"
    )
    if "numba_s" in off:
        to_numba = off["observe_s"] / off["numba_s"]
        print(
            f"  the same loop compiled by numba beside it: {off['numba_s']:.3f} s; C / numba "
            f"{to_numba:.2f} (target <= 1) {'PASS' if to_numba <= 1 else 'FAIL'}"
        )
    else:
        print("  (numba is not installed: no numba figure beside it)")
    st = bench_streaming(n_stream, 4096, repeats)
    one, many = st["per_sample_per_s"], st["chunked_per_s"]
    print(
        f"streaming update(): {one:,.0f} calls/s; ratio to 2,500,000: {one / 2_500_000:.2f} "
        f"(target >= 1) {'PASS' if one >= 2_500_000 else 'FAIL'}"
    )
    print(
        f"streaming process() in chunks of {st['chunk']}: {many:,.0f} samples/s; ratio to "
        f"250,000: {many / 250_000:.1f} (target >= 20) "
        f"{'PASS' if many >= 20 * 250_000 else 'FAIL'}; {many / one:.1f} x update()"
    )
    cli = bench_stream_cli(n_cli, repeats)
    print(
        f"vibtool analyze - --stream, {cli['rows']:,} rows: {cli['wall_s']:.2f} s, "
        f"{cli['rows_per_s']:,.0f} rows/s; ratio to 200,000: {cli['rows_per_s'] / 200_000:.2f} "
        f"(target >= 1) {'PASS' if cli['rows_per_s'] >= 200_000 else 'FAIL'}; peak RSS "
        f"{cli['rss_small_mib']:.0f} MiB for {cli['rows'] // 4:,} rows, "
        f"{cli['rss_big_mib']:.0f} MiB for {cli['rows']:,} rows (flat memory: ratio "
        f"{cli['rss_big_mib'] / cli['rss_small_mib']:.2f})"
    )
    ns = bench_c_step(2_000_000 if args.quick else 10_000_000)
    if ns is None:
        print("examples/c/bench_step: not built (needs make and a C compiler)")
    else:
        print(
            f"C step (examples/c/bench_step): {ns:.1f} ns a sample, {ns / 1e6:.2e} of a 1 kHz "
            f"loop's 1 ms budget ({1e6 / ns:,.0f} steps fit in it)"
        )


if __name__ == "__main__":
    main()
