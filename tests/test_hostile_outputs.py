"""Issue 13's output examples: a suffix vibtool does not know is an error, never CSV under its name.

``-o result.xyz`` once wrote CSV silently; now every command refuses an
unknown suffix in one ``Error:`` line listing the suffixes it writes, and
leaves nothing behind. ``-o result.mcap`` is a real format of ``analyze``
now (an MCAP file the mcap library reads back), and still unknown to the
commands that do not write MCAP. ``--format`` decides where it is given.
"""

from __future__ import annotations

import json
import os
import stat

import pytest
from cli_helpers import STIFF_CSV, assert_clean_error, run, run_process

ANALYZE = ["analyze", STIFF_CSV, "--signal", "velocity"]


def test_example_output_with_an_unknown_suffix(tmp_path):
    proc = run_process(*ANALYZE, "-o", "result.xyz", cwd=tmp_path)
    line = assert_clean_error(proc)
    assert "'result.xyz': the suffix '.xyz' is not a timeline format" in line, line
    assert "use .csv, .json, .parquet, .pq, .mcap, or a folder" in line, line
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("args", "kind"),
    [
        (["tune", "--fl", "2", "--fh", "15"], "tuning format; use .toml, .json"),
        (["simulate", "--duration", "0.5"], "timeline format; use .csv, .parquet, .pq"),
        (
            ["compare", STIFF_CSV, "--signal", "velocity"]
            + ["--calm", "0:2.5", "--vibrating", "3:8"],
            "report format; use .json, .txt",
        ),
        (["survey", STIFF_CSV, "--signal", "velocity", "--jobs", "1"], "survey table format"),
    ],
)
@pytest.mark.parametrize("suffix", [".xyz", ".mcap"])
def test_example_unknown_suffix_in_every_command(tmp_path, args, kind, suffix):
    """``.mcap`` is only ``analyze``'s: the other commands refuse it like any unknown suffix."""
    proc = run(*args, "-o", f"result{suffix}", cwd=tmp_path)
    line = assert_clean_error(proc)
    assert f"the suffix '{suffix}' is not a {kind}" in line, line
    assert list(tmp_path.iterdir()) == []


def test_example_unknown_plot_suffix(tmp_path):
    line = assert_clean_error(run(*ANALYZE, "-o", "t.csv", "--plot", "p.xyz", cwd=tmp_path))
    assert "the suffix '.xyz' is not a figure format; use .png, .pdf, .svg" in line, line
    assert list(tmp_path.iterdir()) == []


def test_example_output_mcap_is_a_real_mcap_file(tmp_path):
    from mcap.reader import make_reader

    proc = run_process(*ANALYZE, "-o", "result.mcap", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "result.mcap"
    with out.open("rb") as handle:
        assert handle.read(8) == b"\x89MCAP0\r\n"
        handle.seek(0)
        summary = make_reader(handle).get_summary()
    assert summary is not None
    topics = sorted(c.topic for c in summary.channels.values())
    assert topics == ["/vibtool/velocity", "/vibtool/velocity/spans"]
    assert summary.statistics is not None and summary.statistics.message_count == 5002


def test_example_format_decides_where_it_is_given(tmp_path):
    """``--format csv -o result.xyz``: asked for, so CSV under that name (as with a pipe)."""
    proc = run(*ANALYZE, "--format", "csv", "-o", "result.xyz", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    head = (tmp_path / "result.xyz").read_text().splitlines()[0]
    assert head.startswith("time,") and "index" in head


# -- found by fuzzing: names the file system refuses, and the survey's summary line -------

LONG = "a" * 300  # more than the 255 bytes of a file name


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        ([*ANALYZE, "-o", f"{LONG}/"], "output folder 'aaa"),
        ([*ANALYZE, "-o", f"{LONG}/x/"], "output folder 'aaa"),
        (["survey", STIFF_CSV, "--signal", "velocity", "-o", f"{LONG}.csv"], "output file 'aaa"),
        (["survey", STIFF_CSV, "--signal", "velocity", "-o", f"{LONG}/s.csv"], "output file"),
        (["survey", STIFF_CSV, "--signal", "velocity", "--timelines", LONG], "timelines folder"),
        (["survey", STIFF_CSV, "--signal", "velocity", "--timelines", f"{LONG}/t"], "timelines"),
    ],
)
def test_an_output_name_too_long_for_the_file_system_is_one_error_line(tmp_path, args, needle):
    line = assert_clean_error(run(*args, cwd=tmp_path))
    assert needle in line and "File name too long" in line and len(line) < 200, line
    assert list(tmp_path.iterdir()) == []


def test_a_survey_path_too_long_for_the_file_system_is_a_row_with_its_error(tmp_path):
    proc = run("survey", LONG, f"{LONG}/x.csv", "--jobs", "1", "--format", "json", cwd=tmp_path)
    assert proc.returncode == 2 and b"Traceback" not in proc.stderr, proc.stderr
    rows = json.loads(proc.stdout)
    assert len(rows) == 2 and all("File name too long" in row["error"] for row in rows), rows


def test_the_survey_summary_line_fits_a_terminal(tmp_path):
    """The first failed row's log and error are cut in the summary (the rows hold them whole)."""
    folder = tmp_path / ("d" * 200) / ("e" * 200)
    folder.mkdir(parents=True)
    (folder / "slow.csv").write_text(
        "time,v\n" + "".join(f"{k * 0.05},{k % 2}\n" for k in range(99))
    )
    proc = run("survey", folder, "--jobs", "1", "-o", tmp_path / "s.json", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    (summary,) = [x for x in proc.stderr.decode().splitlines() if x.startswith("Error: ")]
    assert summary.startswith("Error: 1 of 1 rows have an error (exit status 2); the first: …")
    assert "/slow.csv: the log is sampled at 20 Hz" in summary and summary.endswith("…")
    assert len(summary) < 320, summary
    (row,) = json.loads((tmp_path / "s.json").read_text())
    assert row["error"].startswith("the log is sampled at 20 Hz") and len(row["error"]) > 180


@pytest.mark.parametrize(
    ("args", "name"),
    [
        ([*ANALYZE, "--format", "csv"], "p.csv"),
        (["survey", STIFF_CSV, "--signal", "velocity", "--jobs", "1"], "p.csv"),
        (["tune", "--fl", "2", "--fh", "15"], "p.toml"),
        (["simulate", "--duration", "0.5"], "p.csv"),
    ],
)
def test_a_special_file_is_never_replaced(tmp_path, args, name):
    """Found while fuzzing: ``-o /dev/null --force`` moved the new file over the device (as
    root, /dev/null became a regular file). A FIFO stands for it here."""
    fifo = tmp_path / name
    os.mkfifo(fifo)
    line = assert_clean_error(run(*args, "-o", name, "--force", cwd=tmp_path))
    assert f"output path '{name}' is not a regular file but a named pipe (FIFO)" in line, line
    assert "leave the option out and redirect standard output" in line
    assert stat.S_ISFIFO(fifo.lstat().st_mode) and [p.name for p in tmp_path.iterdir()] == [name]
