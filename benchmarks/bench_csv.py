"""Cost of the CSV text of a timeline: 1 M rows of five float columns, in this process.

Run: ``python benchmarks/bench_csv.py``. CPU time (best of 5) of the CSV writer
(``write_columns``, whose float rows ``csv_rows`` formats in C) against Python's own
``repr`` of the same numbers and Arrow's formatter (``pyarrow.compute.cast`` to
string), and a check that the writer's text is ``repr``'s. Not a test: it prints.
"""

from __future__ import annotations

import io
import time

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
from _timing import best_of

from vibtool.outputs.writers import write_columns

N = 1_000_000


def columns() -> dict[str, np.ndarray]:
    """A timeline's shape: regular times, a noisy signal, an index, a rate-limited index, eta."""
    rng = np.random.default_rng(2)
    t = np.arange(N) / 500.0
    return {
        "time": t,
        "value": 8 * np.sin(2 * np.pi * 0.2 * t) + 0.05 * rng.standard_normal(N),
        "index_raw": np.abs(rng.standard_normal(N)) * 30,
        "index": np.abs(rng.standard_normal(N)) * 30,
        "eta": np.minimum(1, np.abs(rng.standard_normal(N))),
    }


def main() -> None:
    cols = columns()
    out = io.BytesIO()
    write_columns(out, "csv", cols)
    head = [",".join(map(repr, row)) for row in zip(*(c[:1000].tolist() for c in cols.values()))]
    assert out.getvalue().splitlines()[1:1001] == [line.encode() for line in head]
    numbers = 5 * N
    ways = {
        "write_columns (csv_rows, C)": lambda: write_columns(io.BytesIO(), "csv", cols),
        "repr of each float": lambda: [list(map(repr, c.tolist())) for c in cols.values()],
        "Arrow cast to string": lambda: [pc.cast(pa.array(c), pa.string()) for c in cols.values()],
    }
    print(f"{N:,} rows x 5 float columns, CPU time, best of 5:")
    for name, func in ways.items():
        seconds = best_of(5, func, time.process_time)
        print(f"  {name:<30} {seconds:6.3f} s  {seconds / numbers * 1e9:5.0f} ns a number")


if __name__ == "__main__":
    main()
