"""End-to-end tests of the installed ``vibtool`` command: real processes, real bytes."""

from __future__ import annotations

import io
import json
import os
import select
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest
from cli_helpers import SAMPLE, SMOOTH_CSV, STIFF_CSV, assert_clean_error, run, vibtool_command

import vibtool

COLUMNS = ["time", "value", "index_raw", "index", "eta"]


def library_result(path=STIFF_CSV, signal="velocity", config=None):
    df = pd.read_csv(path)
    return vibtool.observe(
        df["time"].to_numpy(), df[signal].to_numpy(), config or vibtool.preset("slider")
    )


def test_analyze_csv_to_pipe_is_the_library_timeline():
    proc = run("analyze", STIFF_CSV, "--signal", "velocity")
    assert proc.returncode == 0, proc.stderr.decode()
    assert proc.stdout.splitlines()[0] == b"time,value,index_raw,index,eta"
    out = pd.read_csv(io.BytesIO(proc.stdout))
    expected = library_result().to_frame()
    assert list(out.columns) == COLUMNS
    # floats are printed so they round-trip: exact equality
    pd.testing.assert_frame_equal(out, expected, check_exact=True)


def test_parquet_input_gives_the_same_timeline_as_csv():
    a = run("analyze", STIFF_CSV, "--signal", "velocity")
    b = run("analyze", SAMPLE / "stiff_interaction.parquet", "--signal", "velocity")
    assert a.returncode == b.returncode == 0
    assert a.stdout == b.stdout


def test_stdin_dash_reads_csv():
    proc = run("analyze", "-", "--signal", "velocity", input=STIFF_CSV.read_bytes())
    assert proc.returncode == 0, proc.stderr.decode()
    assert proc.stdout == run("analyze", STIFF_CSV, "--signal", "velocity").stdout


def test_stream_output_equals_offline_output():
    data = STIFF_CSV.read_bytes()
    offline = run("analyze", "-", "--signal", "velocity", input=data)
    streamed = run("analyze", "-", "--signal", "velocity", "--stream", input=data)
    assert streamed.returncode == 0, streamed.stderr.decode()
    assert streamed.stdout == offline.stdout


@pytest.mark.parametrize("fmt", ["json", "parquet"])
def test_output_formats_hold_the_same_numbers(tmp_path, fmt):
    out = tmp_path / f"timeline.{fmt}"
    proc = run("analyze", STIFF_CSV, "--signal", "velocity", "--output", out)
    assert proc.returncode == 0, proc.stderr.decode()
    frame = pd.read_parquet(out) if fmt == "parquet" else pd.DataFrame(json.loads(out.read_text()))
    pd.testing.assert_frame_equal(frame[COLUMNS], library_result().to_frame(), check_exact=True)


def test_json_to_stdout_is_valid_json():
    proc = run("analyze", SMOOTH_CSV, "--signal", "velocity", "--format", "json")
    rows = json.loads(proc.stdout)
    assert len(rows) == len(pd.read_csv(SMOOTH_CSV))
    assert set(rows[0]) == set(COLUMNS)


def test_stream_json_equals_offline_json():
    data = SMOOTH_CSV.read_bytes()
    a = run("analyze", "-", "--signal", "velocity", "--format", "json", input=data)
    b = run("analyze", "-", "--signal", "velocity", "--format", "json", "--stream", input=data)
    assert a.returncode == b.returncode == 0
    assert a.stdout == b.stdout


def test_extrema_file_lists_max_and_min(tmp_path):
    path = tmp_path / "extrema.csv"
    proc = run("analyze", STIFF_CSV, "--signal", "velocity", "--extrema", path)
    assert proc.returncode == 0, proc.stderr.decode()
    ext = pd.read_csv(path)
    assert list(ext.columns) == ["time", "value", "kind"]
    lib = library_result()
    k = lib.extrema_indices()
    np.testing.assert_array_equal(ext["time"].to_numpy(), lib.time[k])
    assert set(ext["kind"]) == {"max", "min"}


def test_stream_extrema_equal_offline_extrema(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    data = STIFF_CSV.read_bytes()
    run("analyze", "-", "--signal", "velocity", "--extrema", a, input=data)
    run("analyze", "-", "--signal", "velocity", "--extrema", b, "--stream", input=data)
    assert a.read_bytes() == b.read_bytes()
    assert len(a.read_bytes().splitlines()) > 10


def test_plot_writes_a_png(tmp_path):
    path = tmp_path / "fig.png"
    proc = run(
        "analyze", STIFF_CSV, "--signal", "velocity", "--plot", path, "--output", tmp_path / "t.csv"
    )
    assert proc.returncode == 0, proc.stderr.decode()
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_fail_above_gates_a_script():
    stiff = run("analyze", STIFF_CSV, "--signal", "velocity", "--fail-above", "34")
    smooth = run("analyze", SMOOTH_CSV, "--signal", "velocity", "--fail-above", "34")
    assert stiff.returncode == 1
    assert "exceeds" in stiff.stderr.decode()
    assert smooth.returncode == 0


def test_preset_and_override_flags_change_the_result():
    base = run("analyze", STIFF_CSV, "--signal", "velocity", "--format", "csv")
    iad = run("analyze", STIFF_CSV, "--signal", "velocity", "--preset", "iad")
    scaled = run(
        "analyze",
        STIFF_CSV,
        "--signal",
        "velocity",
        "--scale",
        "40",
        "--rise-limit",
        "1e9",
        "--fall-limit",
        "1e9",
    )
    assert base.stdout != iad.stdout
    out = pd.read_csv(io.BytesIO(scaled.stdout))
    ref = pd.read_csv(io.BytesIO(base.stdout))
    np.testing.assert_allclose(out["index_raw"], 2 * ref["index_raw"], rtol=1e-12)
    np.testing.assert_allclose(out["index"], out["index_raw"], rtol=1e-12)


def test_tune_writes_a_config_that_analyze_reads(tmp_path):
    cfg = tmp_path / "tuning.toml"
    proc = run("tune", "--fl", "2", "--fh", "15", "--rate", "500", "--output", cfg)
    assert proc.returncode == 0, proc.stderr.decode()
    text = cfg.read_text()
    for key in [
        "wide_window",
        "narrow_window",
        "scale",
        "rise_limit",
        "fall_limit",
        "v_min",
        "v_max",
        "eta_min",
    ]:
        assert f"{key} = " in text
    loaded = vibtool.load_config(cfg)
    assert loaded.wide_window == 1.5 and loaded.narrow_window == 1 / 30
    assert loaded.rise_limit == 30.0 and loaded.fall_limit == 1.5
    assert (loaded.v_min, loaded.v_max, loaded.eta_min) == (10.0, 30.0, 0.02)
    proc = run("analyze", STIFF_CSV, "--signal", "velocity", "--config", cfg)
    assert proc.returncode == 0, proc.stderr.decode()
    expected = library_result(config=loaded).to_frame()
    got = pd.read_csv(io.BytesIO(proc.stdout))
    pd.testing.assert_frame_equal(got, expected, check_exact=True)


def test_tune_json_has_the_same_keys():
    proc = run("tune", "--fl", "2", "--fh", "15", "--format", "json")
    data = json.loads(proc.stdout)
    assert data["wide_window"] == 1.5 and data["v_max"] == 30.0


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--fl", "2", "--fh", "300", "--rate", "500"], "Nyquist"),
        (["--fl", "20", "--fh", "15"], "f_low"),
        (["--fl", "2", "--fh", "200", "--rate", "500", "--scale", "-1"], "scale"),
    ],
)
def test_tune_rejects_bad_bands(args, needle):
    assert needle in assert_clean_error(run("tune", *args))


def test_tune_warns_when_rounding_moves_a_window():
    proc = run("tune", "--fl", "2", "--fh", "100", "--rate", "500")
    assert proc.returncode == 0
    assert "Warning: rounding the narrow window" in proc.stderr.decode()


@pytest.mark.parametrize("command", [[], ["analyze"], ["tune"]])
def test_help_shows_an_example(command):
    proc = run(*command, "--help")
    assert proc.returncode == 0
    assert b"Example" in proc.stdout


def test_python_dash_m_works():
    proc = subprocess.run(
        [sys.executable, "-m", "vibtool", "--version"], capture_output=True, check=False
    )
    assert proc.returncode == 0 and b"vibtool" in proc.stdout


def test_output_is_never_overwritten_unasked(tmp_path):
    out = tmp_path / "timeline.csv"
    out.write_text("precious\n")
    proc = run("analyze", STIFF_CSV, "--signal", "velocity", "--output", out)
    assert "--force" in assert_clean_error(proc)
    assert out.read_text() == "precious\n"
    proc = run("analyze", STIFF_CSV, "--signal", "velocity", "--output", out, "--force")
    assert proc.returncode == 0
    assert out.read_text().startswith("time,value,index_raw,index,eta\n")


def test_stream_flushes_when_input_pauses():
    """Rows come out while the writer is still connected (tail -f style), not at EOF."""
    proc = subprocess.Popen(
        [*vibtool_command(), "analyze", "-", "--stream", "--signal", "velocity", "--rate", "500"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        proc.stdin.write(b"velocity\n0.1\n0.2\n0.3\n")
        proc.stdin.flush()
        got = b""
        deadline = time.monotonic() + 60
        while got.count(b"\n") < 4 and time.monotonic() < deadline:
            ready, _, _ = select.select([proc.stdout], [], [], 1.0)
            if ready:
                got += os.read(proc.stdout.fileno(), 65536)
        assert got.splitlines()[0] == b"time,value,index_raw,index,eta"
        assert got.count(b"\n") == 4, got  # header + 3 rows while stdin is still open
        assert proc.poll() is None
    finally:
        proc.stdin.close()
        proc.wait(timeout=60)
    assert proc.returncode == 0


def test_summary_on_a_terminal_is_human(tmp_path):
    """`script` gives the process a real terminal; the summary names the key figures."""
    import shutil

    if shutil.which("script") is None:
        pytest.skip("util-linux 'script' not available")
    cmd = " ".join([*vibtool_command(), "analyze", str(STIFF_CSV), "--signal", "velocity"])
    proc = subprocess.run(
        ["script", "-qec", cmd, "/dev/null"], capture_output=True, check=False, timeout=120
    )
    text = proc.stdout.decode()
    assert "peak index" in text and "eta < 1" in text and "extrema" in text, text


def test_rate_gives_the_exact_period_in_both_modes():
    values = (0.05 * np.sin(np.arange(3000) * 0.37)).tolist()
    data = ("velocity\n" + "".join(f"{v!r}\n" for v in values)).encode()
    a = run("analyze", "-", "--rate", "500", input=data)
    b = run("analyze", "-", "--rate", "500", "--stream", input=data)
    assert a.returncode == b.returncode == 0
    assert a.stdout == b.stdout
    t = pd.read_csv(io.BytesIO(a.stdout))["time"].to_numpy()
    np.testing.assert_array_equal(t, np.arange(3000) / 500)


def test_long_decimal_times_stream_like_offline(tmp_path):
    """Time stamps printed as decimals of 0.002*k: the float noise of their steps must
    not make the streamed and the offline runs differ (both snap T_s to 1/500 s)."""
    k = np.arange(30_000)
    y = 0.05 * np.sin(2 * np.pi * 9 * k / 500) * (np.sin(k / 3000) > 0)
    text = "time,velocity\n" + "".join(
        f"{a!r},{b!r}\n" for a, b in zip((k * 0.002).tolist(), y.tolist())
    )
    path = tmp_path / "long.csv"
    path.write_text(text)
    a = run("analyze", path)
    b = run("analyze", path, "--stream")
    assert a.returncode == b.returncode == 0
    assert a.stdout == b.stdout


def test_tune_format_follows_the_suffix(tmp_path):
    out = tmp_path / "t.json"
    assert run("tune", "--fl", "2", "--fh", "15", "-o", out).returncode == 0
    assert json.loads(out.read_text())["v_min"] == 10.0
    line = assert_clean_error(
        run("tune", "--fl", "2", "--fh", "15", "--format", "json", "-o", tmp_path / "t.toml")
    )
    assert "suffix" in line
    assert not (tmp_path / "t.toml").exists()


@pytest.mark.parametrize(("suffix", "magic"), [(".pdf", b"%PDF"), (".svg", b"<?xml")])
def test_plot_format_follows_the_suffix(tmp_path, suffix, magic):
    path = tmp_path / f"fig{suffix}"
    proc = run(
        "analyze", SMOOTH_CSV, "--signal", "velocity", "--plot", path, "-o", tmp_path / "t.csv"
    )
    assert proc.returncode == 0, proc.stderr.decode()
    assert path.read_bytes().startswith(magic)


def test_output_dash_is_stdout():
    proc = run("analyze", SMOOTH_CSV, "--signal", "velocity", "-o", "-")
    assert proc.returncode == 0
    assert proc.stdout == run("analyze", SMOOTH_CSV, "--signal", "velocity").stdout


def test_json_never_holds_inf(tmp_path):
    path = tmp_path / "huge.csv"
    path.write_text(
        "time,velocity\n"
        + "".join(f"{k / 500!r},{(1e308 if k % 2 else -1e308)!r}\n" for k in range(300))
    )
    proc = run("analyze", path, "--format", "json")
    assert proc.returncode == 0, proc.stderr.decode()
    rows = json.loads(proc.stdout)
    assert any(r["index_raw"] is None for r in rows)


def test_stream_table_on_a_terminal_ends_with_the_summary():
    import shutil

    if shutil.which("script") is None:
        pytest.skip("util-linux 'script' not available")
    cmd = " ".join(
        [*vibtool_command(), "analyze", str(SMOOTH_CSV), "--signal", "velocity", "--stream"]
    )
    proc = subprocess.run(
        ["script", "-qec", cmd, "/dev/null"], capture_output=True, check=False, timeout=120
    )
    text = proc.stdout.decode()
    assert "index_raw" in text.splitlines()[0]
    assert "peak index" in text and "never" in text, text[-500:]


@pytest.mark.parametrize("stream", [[], ["--stream"]])
def test_a_closed_pipe_is_not_an_error(tmp_path, stream):
    """`vibtool analyze big.csv | head -1`: no traceback, and not exit 1 (--fail-above's)."""
    path = tmp_path / "big.csv"
    path.write_text(
        "time,velocity\n" + "".join(f"{k / 500!r},{(k % 9) * 0.01!r}\n" for k in range(200_000))
    )
    proc = subprocess.Popen(
        [*vibtool_command(), "analyze", str(path), *stream],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141
    assert err == ""
