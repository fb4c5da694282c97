"""The small-log path: a whole analysis without pandas, pyarrow, matplotlib or scipy.

A process that analyses a small log must never import them (checked in real
processes, whose ``sys.modules`` is looked at when the command is done).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from cli_helpers import REPO, STIFF_CSV

HEAVY = ("pandas", "pyarrow", "matplotlib", "scipy")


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
def test_a_small_log_is_analysed_without_pandas(tmp_path, extra):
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
    # The same command with the plain path turned off (so the table is used): the same bytes.
    small = _python(_CLI, "analyze", str(STIFF_CSV), "--signal", "force", "--format", "json")
    preload = "import vibtool.readers.tabular.csv as c; c.plain_signal = lambda *a, **k: None\n"
    preload += _CLI
    big = _python(preload, "analyze", str(STIFF_CSV), "--signal", "force", "--format", "json")
    assert small.stdout == big.stdout and small.stdout
    assert "pandas" in big.stderr.rsplit("LOADED ", 1)[-1]


def test_a_parquet_log_is_read_without_pyarrows_dataset_layer():
    # ParquetFile reads the same table as read_table without importing pyarrow.dataset (0.3 s)
    code = _CLI.replace(repr(HEAVY), repr(("pyarrow.dataset",)))
    done = _python(code, "analyze", str(REPO / "sample_data" / "stiff_interaction.parquet"),
                   "--signal", "force", "--format", "json")  # fmt: skip
    loaded, status = done.stderr.rsplit("\nLOADED ", 1)[-1].split(" EXIT ")
    assert status == "0", done.stderr
    assert json.loads(loaded) == []
