"""Every kind of bad input: one ``Error:`` line, exit 2, no traceback, no output file."""

from __future__ import annotations

import pytest
from cli_helpers import STIFF_CSV, assert_clean_error, run

GOOD = "time,velocity\n" + "".join(f"{k / 500!r},{(k % 7) * 0.01!r}\n" for k in range(400))


def write(tmp_path, text, name="log.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def analyze_error(tmp_path, log, *args, stream=False, input=None):
    out = tmp_path / "out.csv"
    extra = ["--stream"] if stream else []
    proc = run("analyze", log, *args, *extra, "--output", out, input=input)
    line = assert_clean_error(proc)
    assert not out.exists(), "an output file was left behind"
    assert not list(tmp_path.glob(".out.csv.*")), "a temporary file was left behind"
    return line


@pytest.mark.parametrize("stream", [False, True])
def test_missing_file(tmp_path, stream):
    line = analyze_error(tmp_path, tmp_path / "nope.csv", stream=stream)
    assert "nope.csv" in line


@pytest.mark.parametrize("stream", [False, True])
def test_empty_file(tmp_path, stream):
    assert "empty" in analyze_error(tmp_path, write(tmp_path, ""), stream=stream)


@pytest.mark.parametrize("stream", [False, True])
def test_header_only(tmp_path, stream):
    line = analyze_error(tmp_path, write(tmp_path, "time,velocity\n"), stream=stream)
    assert "no data" in line


@pytest.mark.parametrize("stream", [False, True])
def test_unknown_column_lists_the_columns(tmp_path, stream):
    line = analyze_error(tmp_path, STIFF_CSV, "--signal", "speed", stream=stream)
    for name in ("force", "velocity", "desired_velocity"):
        assert name in line


def test_several_numeric_columns_need_signal(tmp_path):
    line = analyze_error(tmp_path, STIFF_CSV)
    assert "--signal" in line and "velocity" in line


@pytest.mark.parametrize("way", [[], ["--format", "json"], ["--foxglove", "0"]])
def test_a_stream_refused_at_its_header_writes_nothing_to_stdout(way):
    # the timeline's header waits for the first rows: no header line, then an error
    proc = run("analyze", "-", "--stream", *way, input=STIFF_CSV.read_bytes())
    assert proc.returncode == 2 and proc.stdout == b""
    errors = [line for line in proc.stderr.decode().splitlines() if line.startswith("Error: ")]
    assert len(errors) == 1 and "--signal" in errors[0]


@pytest.mark.parametrize("stream", [False, True])
def test_non_numeric_value_names_the_row(tmp_path, stream):
    text = GOOD.replace("\n0.02,", "\n0.02,abc\n0.0201,", 1).replace(",abc\n0.0201,", ",abc\n", 1)
    lines = GOOD.splitlines()
    lines[11] = lines[11].split(",")[0] + ",abc"
    text = "\n".join(lines) + "\n"
    line = analyze_error(tmp_path, write(tmp_path, text), stream=stream)
    assert "row 11" in line and "abc" in line


@pytest.mark.parametrize("stream", [False, True])
@pytest.mark.parametrize("bad", ["nan", "inf", ""])
def test_nan_or_inf_names_the_row_and_the_option(tmp_path, bad, stream):
    lines = GOOD.splitlines()
    lines[21] = lines[21].split(",")[0] + "," + bad
    line = analyze_error(tmp_path, write(tmp_path, "\n".join(lines) + "\n"), stream=stream)
    assert "row 21" in line and "--nan" in line


@pytest.mark.parametrize("policy", ["drop", "interpolate"])
def test_nan_policies_opt_in(tmp_path, policy):
    lines = GOOD.splitlines()
    lines[21] = lines[21].split(",")[0] + ",nan"
    proc = run("analyze", write(tmp_path, "\n".join(lines) + "\n"), "--nan", policy)
    assert proc.returncode == 0, proc.stderr.decode()
    rows = proc.stdout.decode().splitlines()
    assert len(rows) == 1 + (399 if policy == "drop" else 400)


@pytest.mark.parametrize("stream", [False, True])
@pytest.mark.parametrize("kind", ["duplicate", "decreasing"])
def test_non_increasing_times_name_the_row(tmp_path, kind, stream):
    lines = GOOD.splitlines()
    prev = lines[30].split(",")[0]
    t = prev if kind == "duplicate" else repr(float(prev) - 0.001)
    lines[31] = t + "," + lines[31].split(",")[1]
    line = analyze_error(tmp_path, write(tmp_path, "\n".join(lines) + "\n"), stream=stream)
    assert "row 31" in line or "sample 30" in line


def test_jitter_warns_and_resample_fixes(tmp_path):
    lines = ["time,velocity"] + [
        f"{k / 500 + (0.0004 if k % 10 == 5 else 0.0)!r},{(k % 7) * 0.01!r}" for k in range(400)
    ]
    path = write(tmp_path, "\n".join(lines) + "\n")
    proc = run("analyze", path)
    assert proc.returncode == 0
    err = proc.stderr.decode()
    assert "Warning:" in err and "irregular" in err and "--resample" in err
    proc = run("analyze", path, "--resample")
    assert proc.returncode == 0
    # the jitter is gone (a sawtooth under the slider preset still warns of its scale)
    assert "irregular" not in proc.stderr.decode()


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (
            ["--narrow-window", "0.001"],
            "T_n = 0.001 s (--narrow-window) looks for 12-500 Hz (it must be longer than T_s)",
        ),
        (["--wide-window", "0.01"], "--wide-window (0.01 s) must be longer than --narrow-window"),
        (["--v-min", "40", "--v-max", "30"], "--v-min (40.0) must be smaller than --v-max"),
        (["--rise-limit", "-1"], "rise_limit"),
        (["--fall-limit", "-0.5"], "fall_limit"),
        (["--eta-min", "2"], "eta_min"),
        (["--preset", "iad", "--config", "x.toml"], "not both"),
    ],
)
def test_bad_parameters(tmp_path, args, needle):
    assert needle in analyze_error(tmp_path, STIFF_CSV, "--signal", "velocity", *args)


def test_config_with_unknown_keys_lists_the_valid_ones(tmp_path):
    cfg = write(tmp_path, "wide_window = 0.25\nnarrow_window = 0.03\nv_mn = 3\n", "c.toml")
    line = analyze_error(tmp_path, STIFF_CSV, "--signal", "velocity", "--config", cfg)
    assert "v_mn" in line and "v_min" in line


def test_missing_config_file(tmp_path):
    line = analyze_error(
        tmp_path, STIFF_CSV, "--signal", "velocity", "--config", tmp_path / "none.toml"
    )
    assert "none.toml" in line


def test_no_time_column_and_no_rate(tmp_path):
    line = analyze_error(tmp_path, write(tmp_path, "velocity\n1\n2\n3\n"))
    assert "--rate" in line


def test_unknown_option_is_one_error_line(tmp_path):
    line = assert_clean_error(run("analyze", STIFF_CSV, "--bogus"))
    assert "--bogus" in line


def test_failing_run_leaves_no_plot_or_extrema(tmp_path):
    plot, ext = tmp_path / "p.png", tmp_path / "e.csv"
    proc = run("analyze", STIFF_CSV, "--signal", "nope", "--plot", plot, "--extrema", ext)
    assert_clean_error(proc)
    assert not plot.exists() and not ext.exists()


def test_a_failing_output_leaves_none_of_the_others(tmp_path):
    out, ext = tmp_path / "t.csv", tmp_path / "e.csv"
    proc = run(
        "analyze",
        STIFF_CSV,
        "--signal",
        "velocity",
        "-o",
        out,
        "--extrema",
        ext,
        "--plot",
        "/proc/cannot.png",
    )
    assert_clean_error(proc)
    assert not out.exists() and not ext.exists()
    assert not list(tmp_path.iterdir())


def test_plot_suffix_must_be_a_figure_format(tmp_path):
    line = analyze_error(
        tmp_path, STIFF_CSV, "--signal", "velocity", "--plot", tmp_path / "fig.jpg2"
    )
    assert ".png" in line


def test_notes_and_warnings_do_not_precede_the_error(tmp_path):
    """An integer time column makes a note; with a NaN the run fails: only Error: shows."""
    lines = ["time,velocity"] + [f"{k},{0.01 * (k % 3)!r}" for k in range(300)]
    lines[100] = "99,nan"
    line = analyze_error(tmp_path, write(tmp_path, "\n".join(lines) + "\n"))
    assert "--nan" in line


def test_stream_refuses_what_needs_the_whole_log(tmp_path):
    assert "--resample" in analyze_error(
        tmp_path, STIFF_CSV, "--signal", "velocity", "--resample", stream=True
    )
    assert "--plot" in assert_clean_error(
        run("analyze", STIFF_CSV, "--signal", "velocity", "--stream", "--plot", tmp_path / "p.png")
    )


def test_a_column_named_with_an_invisible_character_is_found_by_its_visible_name(tmp_path):
    # found by fuzzing with another seed: a BOM before a name in the header (files pasted
    # together) made the column unreachable: '\ufeffvelocity' is not what anyone types
    log = write(tmp_path, GOOD.replace("velocity", "\ufeffvelocity", 1))
    for stream in ([], ["--stream"]):
        proc = run("analyze", log, "--signal", "velocity", *stream)
        assert proc.returncode == 0, proc.stderr.decode()
        assert proc.stdout == run("analyze", write(tmp_path, GOOD, "good.csv"), *stream).stdout


@pytest.mark.parametrize("option", ["--extrema", "--plot"])
def test_extrema_and_plot_go_to_files_only(tmp_path, option):
    # found by fuzzing with another seed: --plot - was a ValueError traceback, and
    # --extrema - with -o FILE wrote the extrema nowhere (exit 0)
    out = tmp_path / "t.csv"
    line = assert_clean_error(
        run("analyze", STIFF_CSV, "--signal", "velocity", option, "-", "-o", out)
    )
    assert "file '-': the suffix '(none)'" in line and not out.exists()
