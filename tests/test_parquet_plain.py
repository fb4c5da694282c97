"""A Parquet log's float columns read without pandas give the signal the whole table gives."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from hypothesis import given
from hypothesis import strategies as st

from vibtool.readers import read_signal_outcomes
from vibtool.readers.tabular.dialects import LOG_NAMING
from vibtool.readers.tabular.parquet import ParquetReader
from vibtool.series.request import SignalRequest
from vibtool.series.whole import signal_from_frame

_NAMES = st.sampled_from(["time", "t (ms)", "stamp_ns", "Fz (N)", "force", "x"])


@given(
    n=st.integers(1, 300),
    period=st.sampled_from([0.001, 0.002, 0.5, 2.0, 1e6]),
    names=st.lists(_NAMES, min_size=1, max_size=3, unique=True),
    float32=st.booleans(),
    signal=st.sampled_from([None, "force", "Fz", "x"]),
    seed=st.integers(0, 2**32 - 1),
)
def test_the_plain_path_gives_the_tables_signal_or_error(
    tmp_path_factory, n, period, names, float32, signal, seed
):
    rng = np.random.default_rng(seed)
    dtype = np.float32 if float32 else np.float64
    columns = {name: (rng.normal(size=n) * 10).astype(dtype) for name in names}
    columns[names[0]] = (np.arange(n) * period + 0.25).astype(dtype)
    path = tmp_path_factory.mktemp("p") / "log.parquet"
    pq.write_table(pa.table(columns), path, row_group_size=max(1, n // 3))
    request = SignalRequest(signal=signal)
    plain = read_signal_outcomes(path, [request])[0]
    try:
        table = signal_from_frame(
            ParquetReader().read_table(path), request, source=str(path), naming=LOG_NAMING
        )
    except Exception as exc:  # noqa: BLE001 - the plain path must fail alike
        assert plain.signal is None and type(plain.error) is type(exc)
        assert str(plain.error) == str(exc)
        return
    assert plain.error is None, plain.error
    got, want = dataclasses.asdict(plain.signal), dataclasses.asdict(table)
    for key in ("time", "value"):
        np.testing.assert_array_equal(got.pop(key), want.pop(key), strict=True)
    assert got == want


def test_a_parquet_analysis_of_float_columns_imports_no_pandas(tmp_path):
    path = tmp_path / "log.parquet"
    t = np.arange(2000) * 0.002
    pq.write_table(pa.table({"time": t, "Fz (N)": np.sin(2 * np.pi * 20 * t)}), path)
    code = (
        "import sys; from vibtool.cli import main; sys.argv = ['vibtool', *sys.argv[1:]]\n"
        "try:\n    main()\nexcept SystemExit:\n    pass\n"
        "sys.stderr.write('PANDAS ' + str('pandas' in sys.modules))"
    )
    out = tmp_path / "out.parquet"
    done = subprocess.run(
        [sys.executable, "-c", code, "analyze", str(path), "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.stderr.endswith("PANDAS False"), done.stderr
    assert pq.read_table(out).num_rows == 2000
