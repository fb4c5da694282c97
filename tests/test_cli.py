"""End-to-end tests of the ``vibtool`` command: real bytes, in this process or a real one.

Most run the command in-process (:func:`cli_helpers.run`); what only a real
process shows (the console script's exit status, a pipe held open or closed
early, terminals, ``python -m vibtool``, shell completion) uses
:func:`cli_helpers.run_process` or ``subprocess`` directly.
"""

from __future__ import annotations

import io
import json
import os
import select
import subprocess
import sys
import time
import warnings

import numpy as np
import pandas as pd
import pytest
from cli_helpers import (
    SAMPLE,
    SMOOTH_CSV,
    STIFF_CSV,
    assert_clean_error,
    run,
    run_process,
    vibtool_command,
)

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
    """Streamed from a real pipe, which hands over the input in pieces of its own size."""
    data = STIFF_CSV.read_bytes()
    offline = run("analyze", "-", "--signal", "velocity", input=data)
    streamed = run_process("analyze", "-", "--signal", "velocity", "--stream", input=data)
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
    """The exit status of the console script itself."""
    stiff = run_process("analyze", STIFF_CSV, "--signal", "velocity", "--fail-above", "34")
    smooth = run_process("analyze", SMOOTH_CSV, "--signal", "velocity", "--fail-above", "34")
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
    # six significant digits: what matters, and what the observer then uses
    assert loaded.wide_window == 1.5 and loaded.narrow_window == 0.0333333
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


@pytest.mark.parametrize("fmt", [[], ["--format", "json"]])
def test_tune_output_dash_is_stdout(tmp_path, fmt):
    band = ("tune", "--fl", "2", "--fh", "15", *fmt)
    proc = run(*band, "-o", "-", cwd=tmp_path)
    assert proc.returncode == 0 and proc.stdout == run(*band).stdout
    assert list(tmp_path.iterdir()) == []  # no file named "-"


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


def test_a_failed_run_leaves_nothing_for_the_next(tmp_path):
    """In one process, a run that warned and then failed, then a clean one: the warning
    goes with the failed run, and the warning hook is the caller's again."""
    out = tmp_path / "tuning.toml"
    out.write_text("precious\n")
    hook, filters = warnings.showwarning, list(warnings.filters)
    failed = run("tune", "--fl", "2", "--fh", "100", "--rate", "500", "-o", out)
    assert "already exists" in assert_clean_error(failed)
    assert "rounding" not in failed.stderr.decode()
    clean = run("tune", "--fl", "2", "--fh", "15")
    assert clean.returncode == 0
    assert clean.stderr == b""
    assert warnings.showwarning is hook and warnings.filters == filters
    assert out.read_text() == "precious\n"


def test_warnings_of_one_run_are_said_once_by_each():
    """Two runs in one process that warn alike both say it (no warning registry left over)."""
    first = run("tune", "--fl", "2", "--fh", "100", "--rate", "500")
    second = run("tune", "--fl", "2", "--fh", "100", "--rate", "500")
    assert first.stderr == second.stderr
    assert first.stderr.decode().count("Warning: rounding the narrow window") == 1


def _choices(command, name):
    param = next(p for p in command.params if p.name == name)
    return tuple(param.type.choices)


def test_choice_lists_are_the_librarys():
    """Where the CLI spells a library list out (to start fast), it is the same list."""
    from vibtool.baselines.spectral import WINDOWS
    from vibtool.cli.analyze import analyze
    from vibtool.cli.compare import compare
    from vibtool.cli.simulate import simulate
    from vibtool.cli.tune import tune
    from vibtool.observer.config import PRESETS
    from vibtool.outputs.writers import FORMATS
    from vibtool.series.request import NAN_POLICIES, TIME_SOURCES, TIME_UNITS
    from vibtool.simulation.names import CLOSED_LOOP_SCENARIOS, PLANTS, PROTOTYPES

    assert _choices(analyze, "time_unit") == TIME_UNITS
    assert _choices(analyze, "nan") == NAN_POLICIES
    assert _choices(analyze, "time_source") == TIME_SOURCES
    assert _choices(tune, "time_unit") == TIME_UNITS
    assert _choices(analyze, "window") == WINDOWS
    assert _choices(analyze, "fmt") == FORMATS
    assert _choices(analyze, "preset") == tuple(PRESETS)
    assert set(_choices(compare, "scenarios")) == set(CLOSED_LOOP_SCENARIOS)
    assert _choices(compare, "plant") == PROTOTYPES
    assert _choices(simulate, "plant") == PLANTS


def test_commands_take_typed_parameters():
    """No command gathers its options in ``**kwargs``: each has a typed parameter."""
    import inspect

    from vibtool.cli.app import cli

    for name, command in cli.commands.items():
        func = inspect.unwrap(command.callback)
        signature = inspect.signature(func)
        kinds = {p.kind for p in signature.parameters.values()}
        assert inspect.Parameter.VAR_KEYWORD not in kinds, name
        untyped = [p.name for p in signature.parameters.values() if p.annotation is p.empty]
        assert not untyped, (name, untyped)


def test_bash_completion_script():
    """What the README tells a user to put in ~/.bashrc completes in a real bash."""
    import shutil

    script = vibtool_command()
    if shutil.which("bash") is None or len(script) != 1:
        pytest.skip("needs bash and the installed console script")
    proc = run_process(env={"_VIBTOOL_COMPLETE": "bash_source"})
    assert proc.returncode == 0, proc.stderr.decode()
    assert b"complete -o nosort -F _vibtool_completion vibtool" in proc.stdout
    session = (
        'eval "$(_VIBTOOL_COMPLETE=bash_source "$0")"\n'
        'COMP_WORDS=(vibtool simulate --plant ""); COMP_CWORD=3\n'
        '_vibtool_completion "$0"; echo "${COMPREPLY[@]}"\n'
    )
    shell = subprocess.run(
        ["bash", "-c", session, script[0]], capture_output=True, check=False, timeout=120
    )
    assert shell.stdout.split() == [b"slider", b"iad", b"section5"], shell.stderr.decode()


@pytest.mark.parametrize(
    ("words", "expected"),
    [
        ("vibtool ana", "plain,analyze"),
        ("vibtool analyze --time-u", "plain,--time-unit"),
        ("vibtool simulate --plant ", "plain,section5"),
    ],
)
def test_completion_offers_commands_options_and_choices(words, expected):
    cword = len(words.split()) - (0 if words.endswith(" ") else 1)
    env = {"_VIBTOOL_COMPLETE": "bash_complete", "COMP_WORDS": words, "COMP_CWORD": str(cword)}
    proc = run(env=env)
    assert proc.returncode == 0, proc.stderr.decode()
    assert expected in proc.stdout.decode().splitlines()


def test_the_command_line_loads_no_numpy_to_start():
    """`vibtool --help` stays fast: options and choice lists load no numerical library."""
    code = "import sys, vibtool.cli.app; sys.exit('numpy' in sys.modules)"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, check=False)
    assert proc.returncode == 0, proc.stderr.decode()


def test_flag_exceptions_are_flags_the_commands_have():
    from vibtool.cli.app import cli
    from vibtool.cli.flags import FLAG_EXCEPTIONS, flag_of

    flags = {
        opt
        for command in cli.commands.values()
        for param in command.params
        for opt in (*param.opts, *param.secondary_opts)
    }
    assert set(FLAG_EXCEPTIONS.values()) <= flags
    assert flag_of("time_unit") == "--time-unit" and flag_of("overwrite") == "--force"


def test_a_missing_port_column_is_named_by_its_flag():
    """compare_log's ``force`` argument is set by --force-column, not --force."""
    args = ["--force-column", "nope", "--velocity-column", "velocity", "--calm", "0:2"]
    line = assert_clean_error(run("compare", STIFF_CSV, *args, "--vibrating", "3:8"))
    assert line.startswith("Error: --force-column: ") and "'nope'" in line
