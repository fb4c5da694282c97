"""The small-log path: the observer loop interpreted, and a whole analysis without numba or pandas.

The interpreted loop (:func:`vibtool.observer.engine.run_observer` with
``compiled=False``) must give the compiled kernel's bits and leave its state,
for any chunking and any mix of the two; ``observe`` must give the same
result whichever the engine picks; and a process that analyses a small log
must never import numba or pandas, nor load the kernel (checked in real
processes, whose ``sys.modules`` is looked at when the command is done).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from unittest import mock

import numpy as np
import pytest
from cli_helpers import REPO, STIFF_CSV
from hypothesis import given, settings
from hypothesis import strategies as st
from test_agreement import assert_bits_equal, scenarios

import vibtool.observer.engine as engine
from vibtool import observe
from vibtool.observer.loop import KernelState
from vibtool.observer.offline import kernel_limits

HEAVY = ("numba", "pandas", "pyarrow", "matplotlib", "scipy", "vibtool.observer.kernel")


def _params(s):
    cfg = s.config
    return (cfg.scale, *kernel_limits(cfg, s.ts), cfg.v_min, cfg.v_max, cfg.eta_min)


def _state_bits(state: KernelState) -> list[bytes]:
    return [getattr(state, name).tobytes() for name in KernelState.__slots__]


@given(s=scenarios(), cuts=st.lists(st.integers(0, 250), max_size=6), modes=st.data())
@settings(deadline=None, max_examples=150)
def test_interpreted_loop_is_the_compiled_kernel_bit_for_bit(s, cuts, modes):
    # The same chunks through both, each chunk in a mode of its own on the mixed run:
    # outputs and the state carried between chunks agree bit for bit.
    edges = [0, *sorted(c for c in cuts if c <= s.t.size), s.t.size]
    compiled, interpreted, mixed = (KernelState(s.h, s.w) for _ in range(3))
    params = (*_params(s), s.config.min_amplitude)
    for a, b in zip(edges, edges[1:], strict=False):
        t, y = s.t[a:b], s.y[a:b]
        want = engine.run_observer(compiled, t, y, s.h, s.w, *params, compiled=True)
        got = engine.run_observer(interpreted, t, y, s.h, s.w, *params, compiled=False)
        pick = modes.draw(st.booleans())
        mix = engine.run_observer(mixed, t, y, s.h, s.w, *params, compiled=pick)
        for name, w, g, m in zip(("index_raw", "index", "eta"), want, got, mix, strict=False):
            assert_bits_equal(g, w, name)
            assert_bits_equal(m, w, f"{name} (mixed)")
        assert np.array_equal(got[3], want[3]) and got[3].dtype == np.int8
        assert np.array_equal(mix[3], want[3])
        assert _state_bits(interpreted) == _state_bits(compiled)
        assert _state_bits(mixed) == _state_bits(compiled)


@given(s=scenarios(max_n=400))
@settings(deadline=None, max_examples=60)
def test_observe_is_the_same_whichever_loop_the_engine_picks(s):
    results = []
    for choice in (True, False):
        with mock.patch.object(engine, "compiled_for", lambda n, c=choice: c):
            results.append(observe(s.t, s.y, s.config, sample_period=s.ts))
    fast, slow = results
    for name in ("index_raw", "index", "eta", "time", "value"):
        assert_bits_equal(getattr(slow, name), getattr(fast, name), name)
    assert np.array_equal(slow.kind, fast.kind)


def _python(code: str, *args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.run(
        [sys.executable, "-c", code, *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=120,
        check=False,
        env=env,
    )


# Runs the CLI's main in this process, then reports which heavy modules it loaded.
_CLI = """
import json, sys
from vibtool.cli import main
sys.argv = ["vibtool", *sys.argv[1:]]
try:
    main()
except SystemExit as exc:
    code = exc.code
else:
    code = 0
heavy = HEAVY_MODULES
sys.stderr.write("\\nLOADED " + json.dumps([m for m in heavy if m in sys.modules]) + " EXIT " + str(code))
""".replace("HEAVY_MODULES", repr(HEAVY))


@pytest.mark.parametrize(
    "extra",
    [
        [],
        ["-o", "{tmp}/timeline.csv"],
        ["--format", "json"],
        ["--format", "table"],
        ["-o", "{tmp}/timeline.json", "--extrema", "{tmp}/extrema.csv"],
        ["--stream"],
    ],
    ids=["csv-stdout", "csv-file", "json", "table", "json-file+extrema", "stream"],
)
def test_a_small_log_is_analysed_without_numba_or_pandas(tmp_path, extra):
    args = [a.format(tmp=tmp_path) for a in extra]
    done = _python(_CLI, "analyze", str(STIFF_CSV), "--signal", "force", *args)
    tail = done.stderr.rsplit("\nLOADED ", 1)[-1]
    loaded, code = tail.split(" EXIT ")
    assert code == "0", done.stderr
    assert json.loads(loaded) == [], f"a small log loaded {loaded}"
    if not args or args[0] == "--stream":
        assert done.stdout.startswith("time,value,index_raw,index,eta\n")
        assert done.stdout.count("\n") == 5002


def test_the_small_path_writes_what_the_kernel_and_the_table_write(tmp_path):
    # The same command with numba and pandas loaded first (so the compiled kernel
    # and, for a log past PLAIN_BYTES, the table would be used): the same bytes.
    small = _python(_CLI, "analyze", str(STIFF_CSV), "--signal", "force", "--format", "json")
    preload = (
        "import vibtool.observer.kernel, vibtool.readers.tabular.csv as c; c.PLAIN_BYTES = -1\n"
        + _CLI
    )
    big = _python(preload, "analyze", str(STIFF_CSV), "--signal", "force", "--format", "json")
    assert small.stdout == big.stdout and small.stdout
    assert "numba" in big.stderr.rsplit("LOADED ", 1)[-1]
    assert "pandas" in big.stderr.rsplit("LOADED ", 1)[-1]


def test_the_engine_loads_the_kernel_once_the_interpreted_runs_would_pay_for_it():
    # In a fresh process: runs below PYTHON_SAMPLES in all stay interpreted; the
    # run that would reach it loads the kernel, and every run after uses it. A run
    # of PYTHON_SAMPLES samples is compiled at once.
    code = """
import sys, numpy as np
from vibtool import observe, preset
from vibtool.observer.engine import PYTHON_SAMPLES as P
def run(n):
    t = np.arange(n) / 500.0
    observe(t, np.sin(2 * np.pi * 20 * t), preset("slider"))
    return "numba" in sys.modules
print(*(run(n) for n in [int(a) for a in sys.argv[1:]]))
"""
    half = engine.PYTHON_SAMPLES // 2 - 1
    done = _python(code, str(half), str(half), "10", "10")
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False", "False", "True", "True"]
    done = _python(code, str(engine.PYTHON_SAMPLES))
    assert done.stdout.split() == ["True"], done.stderr


def test_a_parquet_log_is_read_without_pyarrows_dataset_layer():
    # ParquetFile reads the same table as read_table without importing pyarrow.dataset (0.3 s)
    code = _CLI.replace(repr(HEAVY), repr(("pyarrow.dataset",)))
    done = _python(code, "analyze", str(REPO / "sample_data" / "stiff_interaction.parquet"),
                   "--signal", "force", "--format", "json")  # fmt: skip
    loaded, status = done.stderr.rsplit("\nLOADED ", 1)[-1].split(" EXIT ")
    assert status == "0", done.stderr
    assert json.loads(loaded) == []
