"""Hostile option values and config files (issue 13): one ``Error:`` line, never a traceback.

The options fuzzed are read from the commands themselves (every option of
``analyze``, ``tune``, ``compare`` and ``simulate`` that takes a value), so an
option added later is fuzzed without a change here. Each case runs in the
harness's bounded worker (``tests/hostile.py``) with its outputs in an empty
folder that :func:`hostile.problems` checks; a fixed seed makes the CI budget
the same cases every run, and ``VIBTOOL_FUZZ=long`` runs 25 times as many.
The named tests are issue 13's examples, and the library's refusals behind them.
"""

from __future__ import annotations

import json
import math
import random
import shutil
from pathlib import Path

import click
import numpy as np
import pytest
from cli_helpers import run_process
from hostile import describe, fuzz_budget, fuzz_seed, problems

from vibtool import ConfigError, ObserverConfig, StreamingObserver, load_config, observe, preset
from vibtool.baselines.spectral import SpectralConfig, spectral_observer
from vibtool.cli.app import cli
from vibtool.cli.options import Number
from vibtool.observer.budget import MEMORY_BUDGET, size_text
from vibtool.observer.config import FIELD_NAMES, INFORMATIONAL_TABLES, config_to_toml
from vibtool.observer.windows import shown_at_least, window_sizes
from vibtool.simulation.request import SimulationRequest

SEED = fuzz_seed(13)
COMMANDS = ("analyze", "tune", "compare", "simulate")
#: Options left out of the fuzz: --foxglove with a valid port would open a listener.
NOT_FUZZED = {"--foxglove"}

#: What people type where a number goes.
NUMBERS = (
    "nan",
    "NaN",
    "-nan",
    "inf",
    "-inf",
    "+inf",
    "Infinity",
    "0",
    "-0",
    "-1",
    "-1e-300",
    "1e300",
    "-1e300",
    "1e-300",
    "5e-324",
    "1e309",
    "9" * 30,
    "1" + "0" * 400,
    "1" + "0" * 5000,  # beyond Python's 4300-digit conversion limit
    "1000000000000",
    "0x10",
    "1_0",  # float() reads 10; "1_000" is a valid 1000 s, whose simulation takes its time
    "1e",
    "١٢",  # Arabic-Indic digits, which float() reads
)
#: What people (or scripts gone wrong) type where a name or a path goes.
STRINGS = (
    "",
    " ",
    "abc",
    "é",
    "∞",
    "\u202e",
    "💥",
    "\x1b[31m",
    "x" * 300,
    "y" * 100_000,
    "-",
    "--",
    "a:b",
    "0:1e300",
    "nan:inf",
    "/",
    "..",
    "a/b/c.csv",
    "out.mcap",
)
HOSTILE = NUMBERS + STRINGS

#: Values a TOML config may hold where a number goes.
TOML_VALUES = (
    "nan",
    "-nan",
    "inf",
    "-inf",
    "0",
    "-1",
    "1e300",
    "1e-300",
    "1e12",
    "1e400",
    "1" + "0" * 400,
    "1" + "0" * 5000,
    '"0.25"',
    '""',
    '"' + "x" * 10_000 + '"',
    "{ a = 1 }",
    "[1, 2]",
    "[]",
    "true",
    "1979-05-27",
    "07:32:00",
    "[" * 400 + "]" * 400,
    '"é∞💥"',
    "0x10",
    "1_000",
    "'lit'",
)
TOML_KEYS = (*FIELD_NAMES, *INFORMATIONAL_TABLES, "v_mn", "ünï", "k" * 300, '"quoted key"', "a.b")
VALID_CONFIG = {"wide_window": "0.25", "narrow_window": "0.03"}


@pytest.fixture(scope="module")
def log(tmp_path_factory) -> Path:
    """A short log (1.2 s at 500 Hz) that every command runs on quickly."""
    t = np.arange(600) / 500.0
    v = 0.01 * np.sin(2 * np.pi * t) + np.where(t > 0.6, 0.02 * np.sin(2 * np.pi * 20 * t), 0.0)
    path = tmp_path_factory.mktemp("log") / "small.csv"
    rows = "".join(f"{a:.3f},{5 * b:.6g},{b:.6g}\n" for a, b in zip(t, v))
    path.write_text("time,force,velocity\n" + rows, encoding="utf-8")
    return path


def bases(log: Path, out: Path) -> dict[str, list[list[object]]]:
    """Command lines that succeed, for the hostile values to be added to."""
    o = out / "result.csv"
    segments = ["--calm", "0:0.55", "--vibrating", "0.6:1.19"]
    return {
        "analyze": [
            ["analyze", log, "--signal", "velocity", "-o", o],
            ["analyze", log, "--signal", "velocity", "--observer", "spectral", "-o", o],
            ["analyze", log, "--observer", "passivity", "--force-column", "force"]
            + ["--velocity-column", "velocity", "-o", o],
            ["analyze", log, "--signal", "velocity", "--stream", "-o", o],
        ],
        "tune": [
            ["tune", "--fl", "2", "--fh", "15", "-o", out / "t.toml"],
            ["tune", "--from", log, "--signal", "velocity", "-o", out / "t.toml"],
            ["tune", "--from", log, "--signal", "velocity", *segments, "-o", out / "t.toml"],
        ],
        "compare": [
            ["compare", log, "--signal", "velocity", *segments, "-o", o],
            ["compare", "--scenario", "stiff-hold", "--duration", "1", "-o", o],
        ],
        "simulate": [["simulate", "--duration", "1", "--format", "json", "-o", o]],
    }


def value_options(command: str) -> list[click.Option]:
    """The options of ``command`` that take a value (flags take none)."""
    found = cli.commands[command].params
    return [
        p
        for p in found
        if isinstance(p, click.Option)
        and not p.is_flag
        and not p.count
        and p.opts[0] not in NOT_FUZZED
    ]


def number_options(command: str) -> list[click.Option]:
    """The options of ``command`` that take a :class:`~vibtool.cli.options.Number`."""
    return [p for p in value_options(command) if isinstance(p.type, Number)]


def judge(hostile, args: list[object], case: Path) -> list[str]:
    """Run one case with its outputs in the empty folder ``case/out``: what went wrong."""
    out = case / "out"
    out.mkdir(parents=True, exist_ok=True)
    outcome = hostile.run(args, cwd=out)
    found = problems(outcome, out)
    return [describe(outcome, found)] if found else []


# -- the fuzz --------------------------------------------------------------------------


def option_cases(count: int, log: Path, root: Path):
    rng = random.Random(SEED)
    for i in range(count):
        command = COMMANDS[i % len(COMMANDS)]
        case = root / f"o{i}"
        args = list(rng.choice(bases(log, case / "out")[command]))
        for option in rng.sample(value_options(command), rng.choice((1, 1, 1, 2, 3))):
            args += [rng.choice(option.opts), rng.choice(HOSTILE)]
        yield case, args


def test_hostile_option_values(hostile, log, tmp_path):
    failures = []
    for case, args in option_cases(fuzz_budget(90, 2500), log, tmp_path):
        failures += judge(hostile, args, case)
    assert not failures, "\n\n".join(failures[:10])


def hostile_config(rng: random.Random, folder: Path) -> Path:
    """A config file with one hostile thing in it (or hostile as a whole)."""
    folder.mkdir(parents=True, exist_ok=True)
    whole = rng.random()
    if whole < 0.15:
        path = folder / "c.toml"
        path.write_bytes(
            rng.choice(
                (
                    b"wide_window = 0.25\nnarrow_window = 0.03\nv_min = \xff\xfe\n",
                    "wide_window = 0.25  # é\n".encode("latin-1"),
                    bytes(rng.randrange(256) for _ in range(200)),
                    b"\xef\xbb\xbfwide_window = 0.25\nnarrow_window = 0.03\n",
                    b"",
                    b"\x00" * 64,
                    b"# " + b"x" * (2**20 + 10),
                    b"[a]\n" * 5000,
                )
            )
        )
        return path
    if whole < 0.3:
        path = folder / "c.json"
        path.write_text(
            rng.choice(
                (
                    '{"wide_window": NaN, "narrow_window": 0.03}',
                    '{"wide_window": 1e999, "narrow_window": 0.03}',
                    '{"wide_window": 1e12, "narrow_window": 0.03}',
                    '{"wide_window": "0.25", "narrow_window": 0.03}',
                    '{"wide_window": 1' + "0" * 5000 + ', "narrow_window": 0.03}',
                    "[" * 100_000 + "]" * 100_000,
                    "[0.25, 0.03]",
                    '"text"',
                    "{",
                    '{"samples": 3, "wide_window": 0.25, "narrow_window": 0.03}',
                )
            ),
            encoding="utf-8",
        )
        return path
    items = dict(VALID_CONFIG)
    items[rng.choice(TOML_KEYS)] = rng.choice(TOML_VALUES)
    path = folder / "c.toml"
    path.write_text("".join(f"{k} = {v}\n" for k, v in items.items()), encoding="utf-8")
    return path


def test_hostile_config_files(hostile, log, tmp_path):
    rng = random.Random(SEED + 1)
    failures = []
    for i in range(fuzz_budget(40, 1000)):
        case = tmp_path / f"c{i}"
        config = hostile_config(rng, case / "in")
        command = rng.choice(("analyze", "analyze", "analyze", "simulate", "compare"))
        args = {
            "analyze": ["analyze", log, "--signal", "velocity", "-o", case / "out" / "t.csv"],
            "simulate": ["simulate", "--duration", "1", "--format", "json"],
            "compare": ["compare", log, "--calm", "0:0.55", "--vibrating", "0.6:1.19"]
            + ["--signal", "velocity"],
        }[command]
        failures += judge(hostile, [*args, "--config", config], case)
    assert not failures, "\n\n".join(failures[:10])


# -- every numeric option refuses NaN and the infinities --------------------------------


@pytest.mark.parametrize("command", COMMANDS)
def test_every_number_option_refuses_nan_and_infinity(hostile, log, tmp_path, command):
    options = number_options(command)
    assert options, f"{command} has no Number options: are they typed with cli.options.Number?"
    failures = []
    for option in options:
        for value in ("nan", "inf", "-inf"):
            if value == "inf" and option.type.infinity:
                continue  # --force-limit inf: no force limit, as its help says
            case = tmp_path / f"{option.name}{value}"
            out = case / "out"
            out.mkdir(parents=True)
            args = [*bases(log, out)[command][0], option.opts[0], value]
            outcome = hostile.run(args, cwd=out)
            line = outcome.stderr.decode().strip()
            if outcome.returncode != 2 or option.opts[0] not in line or value not in line:
                failures.append(f"{' '.join(map(str, args))}: {outcome.returncode} {line}")
            failures += problems(outcome, out)
    assert not failures, "\n".join(failures)


def test_every_float_option_is_typed(log):
    """No numeric option is left with click's float or int, which take nan and inf."""
    loose = [
        f"{command} {p.opts[0]}"
        for command in COMMANDS
        for p in value_options(command)
        if isinstance(p.type, click.types.FloatParamType | click.types.IntParamType)
    ]
    assert not loose, loose


# -- issue 13's examples ------------------------------------------------------------------


def timeline(hostile, args: list[object], out: Path) -> bytes:
    outcome = hostile.run(args, cwd=out)
    assert outcome.returncode == 0, outcome.stderr
    assert problems(outcome, out) == []
    return (out / "t.csv").read_bytes()


def test_wide_window_1e12(hostile, log, tmp_path):
    """A wide window longer than the log runs, as a window as long as the log would:
    the kernel is sized to the log, not to 5e14 samples."""
    base = ["analyze", log, "--signal", "velocity", "-o", "t.csv", "--narrow-window", "0.01"]
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    huge = timeline(hostile, [*base, "--wide-window", "1e12"], tmp_path / "a")
    whole = timeline(hostile, [*base, "--wide-window", "2.4"], tmp_path / "b")  # 1200 samples
    assert huge == whole
    assert huge.count(b"\n") == 601
    # and says so: a window longer than the log is a warning, not silence
    said = hostile.run([*base, "--wide-window", "1e12", "--force"], cwd=tmp_path / "a").stderr
    assert b"shorter than the wide window T_w = 1e+12 s (--wide-window)" in said, said


def test_wide_window_1e12_streaming_is_refused_with_the_figures(hostile, log, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    args = ["analyze", log, "--signal", "velocity", "--stream", "--wide-window", "1e12"]
    outcome = hostile.run([*args, "-o", out / "t.csv"], cwd=out)
    assert outcome.returncode == 2 and problems(outcome, out) == []
    line = outcome.stderr.decode()
    assert "--wide-window 1e+12 s" in line and "5e+14 samples" in line, line
    assert f"memory budget of {size_text(MEMORY_BUDGET)}" in line, line


def test_fft_window_1000000000000(hostile, log, tmp_path):
    """Longer than the log: a note and an index of 0, nothing of 1e12 samples made, in
    analyze as in compare (where the spectral observer then detects nothing)."""
    out = tmp_path / "out"
    out.mkdir()
    n = "1000000000000"
    args = ["analyze", log, "--signal", "velocity", "--observer", "spectral", "--fft-window", n]
    outcome = hostile.run([*args, "-o", "t.csv"], cwd=out)
    assert outcome.returncode == 0 and problems(outcome, out) == []
    assert f"fewer than the FFT window of {n}" in outcome.stderr.decode()
    rows = np.genfromtxt(out / "t.csv", delimiter=",", names=True)
    assert rows.size == 600 and not rows["index"].any() and not rows["index_raw"].any()
    outcome = hostile.run(
        ["compare", log, "--signal", "velocity", "--calm", "0:0.5", "--vibrating", "0.6:1.1"]
        + ["--fft-window", n, "--format", "json"],
        cwd=out,
    )
    assert outcome.returncode == 0 and problems(outcome) == []
    spectral = json.loads(outcome.stdout)["cases"][0]["observers"][2]
    assert spectral["observer"] == "spectral" and spectral["detected"] is False


def test_the_same_values_in_a_config_file(hostile, log, tmp_path):
    config = tmp_path / "c.toml"
    tuned = preset("slider").replace(wide_window=1e12, narrow_window=0.01)
    config.write_text(config_to_toml(tuned), encoding="utf-8")
    assert "wide_window = 1000000000000.0\n" in config.read_text()
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    base = ["analyze", log, "--signal", "velocity", "-o", "t.csv"]
    from_file = timeline(hostile, [*base, "--config", config], tmp_path / "a")
    from_flags = timeline(
        hostile, [*base, "--wide-window", "1e12", "--narrow-window", "0.01"], tmp_path / "b"
    )
    assert from_file == from_flags
    out = tmp_path / "s"
    out.mkdir()
    outcome = hostile.run([*base, "--config", config, "--stream"], cwd=out)
    assert outcome.returncode == 2 and problems(outcome, out) == []
    assert "1e+12 s" in outcome.stderr.decode()


def test_fail_above_nan(hostile, log, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    outcome = hostile.run(
        ["analyze", log, "--signal", "velocity", "--fail-above", "nan", "-o", "t.csv"], cwd=out
    )
    assert outcome.returncode == 2 and problems(outcome, out) == []
    assert "'--fail-above': 'nan' is not a finite number" in outcome.stderr.decode()


def test_non_utf8_config_through_the_installed_vibtool(log, tmp_path):
    config = tmp_path / "c.toml"
    config.write_bytes("wide_window = 0.25 # réglé\nnarrow_window = 0.03\n".encode("latin-1"))
    proc = run_process("analyze", log, "--signal", "velocity", "--config", config, cwd=tmp_path)
    err = proc.stderr.decode()
    assert proc.returncode == 2 and proc.stdout == b"", err
    assert err.count("\n") == 1 and err.startswith("Error: config file ")
    assert "c.toml" in err and "not UTF-8 text (byte 22 is b'\\xe9')" in err, err


# -- the library's refusals behind them ----------------------------------------------------


@pytest.mark.parametrize(
    ("changes", "needle"),
    [
        ({"wide_window": math.nan}, "wide_window must be finite, was nan"),
        ({"scale": "20"}, "scale must be a number, was the string '20'"),
        ({"v_min": {"a": 1}}, "v_min must be a number, was a table (1 key(s))"),
        ({"v_max": 10**400}, "v_max must be a finite number, was an integer of more than 308"),
        ({"eta_min": True}, "eta_min must be a number, was the boolean true"),
    ],
)
def test_observer_config_names_the_field(changes, needle):
    with pytest.raises(ConfigError) as info:
        ObserverConfig(**{"wide_window": 0.25, "narrow_window": 0.03, **changes})
    assert needle in str(info.value)
    name = next(iter(changes))
    flag = "--" + name.replace("_", "-")
    assert info.value.spelled(lambda n: "--" + n.replace("_", "-")).startswith(flag)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"window_samples": 10**12 * 10**5},
        {"window_samples": math.nan},
        {"window_samples": True},
        {"cutoff": math.inf},
        {"smoothing": math.nan},
        {"threshold": -math.inf},
        {"threshold": "0.1"},
    ],
)
def test_spectral_config_refuses_what_has_no_meaning(kwargs):
    with pytest.raises(ConfigError, match=next(iter(kwargs))):
        SpectralConfig(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"seed": -1}, "seed must be a whole number >= 0"),
        ({"seed": 1.5}, "seed must be a whole number"),
        ({"duration": math.inf}, "duration must be finite"),
        ({"admittance_ratio": math.nan}, "admittance_ratio must be finite"),
        ({"admittance_ratio": 0.0}, "admittance_ratio must be > 0"),
    ],
)
def test_simulation_request_refuses_on_construction(kwargs, needle):
    with pytest.raises(ConfigError, match=needle):
        SimulationRequest("slider", None, "gain", preset("slider"), **kwargs)


def test_windows_longer_than_the_log_change_nothing_and_allocate_nothing():
    """The kernel is sized to the log: any wide window of at least the log's length
    gives the same timeline, and a narrow one longer than the log finds no extremum."""
    rng = np.random.default_rng(SEED)
    for n in (1, 2, 7, 64, 301):
        t = np.arange(n) / 500.0
        y = rng.standard_normal(n)
        base = ObserverConfig(wide_window=1.0, narrow_window=0.01)  # 500 samples >= n
        whole = observe(t, y, base, sample_period=0.002)
        assert n < 64 or whole.kind.any()  # there are extrema to count (any seed)
        for wide in (2.0, 1e12, 1e300):
            r = observe(t, y, base.replace(wide_window=wide), sample_period=0.002)
            assert np.array_equal(r.index, whole.index) and np.array_equal(r.kind, whole.kind)
        none = ObserverConfig(wide_window=1e301, narrow_window=1e300)
        r = observe(t, y, none, sample_period=0.002)
        assert not r.kind.any() and not r.index.any()


def test_held_windows_are_held_to_the_budget():
    with pytest.raises(ConfigError, match=r"wide_window 1e\+12 s \(5e\+14 samples"):
        StreamingObserver(preset("slider").replace(wide_window=1e12), 0.002)
    # within the budget, a long window is fine, and nothing of its length is used yet
    StreamingObserver(preset("slider").replace(wide_window=1000.0), 0.002).update(0.0, 1.0)
    t = np.arange(100) / 500.0
    assert not spectral_observer(t, np.sin(t), SpectralConfig(window_samples=2**40)).index.any()


def test_counts_no_float_can_hold_are_refused():
    with pytest.raises(ConfigError, match="than can be counted"):
        window_sizes(1e300, 1e299, 1e-300)


@pytest.mark.parametrize("ts", [0.036000000000001364, 0.0123454321, 1 / 3, 0.002, 7e-5])
def test_the_smallest_valid_narrow_window_named_is_valid(ts):
    shown = shown_at_least(ts)
    assert float(shown) >= ts * (1 - 1e-10) and len(shown) <= 9, shown
    assert window_sizes(1.0, float(shown), ts).half_narrow == 1


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        (b"wide_window = 0.25\nnarrow_window = \xff\n", "not UTF-8 text (byte 35"),
        (b"wide_window = 0.25\nnarrow_window = 0.03\nv_mn = 3\n", "unknown key(s) 'v_mn'"),
        (b"wide_window = [0.25]\nnarrow_window = 0.03\n", "wide_window must be a number"),
        (b"wide_window = 0.25\nnarrow_window = 0.03\nsamples = 3\n", "samples must be a table"),
        (b"wide_window = 1" + b"0" * 5000 + b"\n", "is not valid TOML: Exceeds the limit"),
        (b"x = " + b"[" * 2000 + b"]" * 2000 + b"\n", "c.toml"),
        (b"# " + b"x" * 2**20, "larger than 1024 KiB"),
    ],
)
def test_load_config_names_the_file_and_the_problem(tmp_path, content, needle):
    path = tmp_path / "c.toml"
    path.write_bytes(content)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    message = str(info.value)
    assert needle in message and "c.toml" in message, message
    assert len(message) < 400


def test_a_json_config_that_nests_too_deeply(tmp_path):
    path = tmp_path / "c.json"
    path.write_text("[" * 100_000 + "]" * 100_000, encoding="utf-8")
    with pytest.raises(ConfigError, match="nests too deeply"):
        load_config(path)
    path.write_text(json.dumps({"wide_window": 1e12, "narrow_window": 0.01}), encoding="utf-8")
    assert load_config(path).wide_window == 1e12


@pytest.mark.parametrize("pattern", ["F[!]", "v[z-a]*", "velocit[!]"])
def test_bracket_patterns_fnmatch_reads_as_text_are_one_error_line(hostile, log, tmp_path, pattern):
    """Found by fuzzing: ``F[!]`` (fnmatch: the text ``F[!]``, no class) once compiled to an
    invalid regex, a traceback; a reversed range (``z-a``) matches nothing, as in fnmatch."""
    out = tmp_path / "out"
    out.mkdir()
    for args in (
        ["analyze", log, "--signal", pattern, "-o", out / "t.csv"],
        ["survey", log, "--jobs", "1", "--signal", pattern, "-o", out / "s.csv"],
    ):
        outcome = hostile.run(args)
        assert outcome.returncode == 2 and b"Traceback" not in outcome.stderr, outcome.stderr
        said = outcome.stderr.decode()
        assert f"no signal column '{pattern}'" in said or "no signal matches" in said, said
        if args[0] == "analyze":
            assert problems(outcome, out) == []


def test_a_pattern_that_matches_nothing_is_refused_in_a_line(hostile, log, tmp_path):
    """Found by fuzzing: the signals of a message log were listed twelve whole (600 characters
    and more), and a pattern of 5000 characters was shown whole."""
    from bag_helpers import realdata

    real = realdata("plotjuggler/fake_joint_state.bag")
    bag, csv = tmp_path / "j.bag", tmp_path / "small.csv"  # named short: the message is judged
    shutil.copyfile(real, bag)
    shutil.copyfile(log, csv)
    long = "*" + "x" * 5000
    for source, pattern in ((bag, "/fake_joints_state.position[0]*b"), (csv, long), (bag, long)):
        outcome = hostile.run(["analyze", source.name, "--signal", pattern], cwd=tmp_path)
        assert problems(outcome) == [] and outcome.returncode == 2, outcome.stderr
        (line,) = outcome.stderr.decode().splitlines()
        assert line.startswith("Error: no signal matches --signal ") and len(line) < 400, line
        if pattern is long:
            assert "xxx… (5001 characters) in " in line, line
        if source is bag:
            assert " more (see 'vibtool topics " in line, line
