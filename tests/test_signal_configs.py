"""Config files with a table per signal pattern: the layout, the rule, and ``survey --config``.

A file's top-level keys are the default config (a file ``vibtool tune`` writes
is one); ``[signal."PATTERN"]`` tables change fields for the signals they name,
the first in file order winning. Expected configs are built here with
:class:`ObserverConfig` from the values written; expected survey figures are
``analyze``'s on the same log with that config alone.
"""

from __future__ import annotations

import json
import shutil
import warnings

import pytest
from cli_helpers import STIFF_CSV, assert_clean_error, run

from vibtool.analysis.offline import analyze_signals
from vibtool.analysis.plan import plan_outputs
from vibtool.errors import ConfigError, VibtoolWarning
from vibtool.observer.config import ObserverConfig, load_config, preset
from vibtool.series.request import SignalRequest
from vibtool.survey import SignalConfigs, survey
from vibtool.survey.configs import load_signal_configs

DEFAULT = {"wide_window": 0.5, "narrow_window": 0.02, "scale": 20.0, "v_min": 10.0, "v_max": 30.0}

PER_AXIS = """\
# default: every signal no table names
wide_window = 0.5
narrow_window = 0.02
scale = 20.0
v_min = 10.0
v_max = 30.0

[signal."/wrench.wrench.force.z"]
scale = 2.0

[signal."/wrench.wrench.force.*"]
scale = 5.0
rise_limit = 100.0

[signal."/joint_states.velocity[*]"]
wide_window = 0.3
narrow_window = 0.01
"""


def _file(tmp_path, text, name="configs.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_tables_change_the_fields_they_give_and_the_first_match_wins(tmp_path):
    configs = load_signal_configs(_file(tmp_path, PER_AXIS))
    default = ObserverConfig(**DEFAULT)
    assert configs.default == default
    assert [p for p, _ in configs.patterns] == [
        "/wrench.wrench.force.z",
        "/wrench.wrench.force.*",
        "/joint_states.velocity[*]",
    ]
    # force.z: the first table (written first), not the wider one after it
    assert configs.for_signal("/wrench.wrench.force.z") == ObserverConfig(**DEFAULT | {"scale": 2})
    assert configs.for_signal("/wrench.wrench.force.x") == ObserverConfig(
        **DEFAULT | {"scale": 5.0, "rise_limit": 100.0}
    )
    assert configs.for_signal("/joint_states.velocity[2]") == ObserverConfig(
        **DEFAULT | {"wide_window": 0.3, "narrow_window": 0.01}
    )
    assert configs.for_signal("/wrench.wrench.torque.x") == default
    assert configs.for_signal("velocity") == default


def test_overrides_change_every_config(tmp_path):
    configs = load_signal_configs(_file(tmp_path, PER_AXIS), None, v_max=40.0, scale=None)
    for name in ("/wrench.wrench.force.z", "/joint_states.velocity[0]", "other"):
        assert configs.for_signal(name).v_max == 40.0
    assert configs.for_signal("/wrench.wrench.force.z").scale == 2.0  # None changes nothing
    with pytest.raises(ConfigError, match="unknown parameter"):
        load_signal_configs(_file(tmp_path, PER_AXIS), None, wide=1.0)


def test_json_holds_the_same_layout(tmp_path):
    data = DEFAULT | {"signal": {"F?": {"scale": 3.0}}}
    configs = load_signal_configs(_file(tmp_path, json.dumps(data), "c.json"))
    assert configs.for_signal("Fx") == ObserverConfig(**DEFAULT | {"scale": 3.0})
    assert configs.for_signal("Fxy") == ObserverConfig(**DEFAULT)


def test_a_tuning_file_reads_as_one_config_for_every_signal(tmp_path):
    out = tmp_path / "tuning.toml"
    proc = run("tune", "--fl", "2", "--fh", "15", "--rate", "500", "--output", out)
    assert proc.returncode == 0, proc.stderr.decode()
    configs = load_signal_configs(out)
    assert configs == SignalConfigs(load_config(out))
    assert SignalConfigs.of(out) == configs


def test_no_file_is_a_preset(tmp_path):
    assert load_signal_configs() == SignalConfigs(preset("slider"))
    assert load_signal_configs(None, "iad", v_min=5.0).default == preset("iad").replace(v_min=5.0)
    with pytest.raises(ConfigError, match="not both"):
        load_signal_configs(_file(tmp_path, PER_AXIS), "iad")


@pytest.mark.parametrize(
    ("table", "words"),
    [
        ('[signal."F*"]\nwide = 1.0\n', ['[signal."F*"]', "unknown key(s) 'wide'", "valid keys"]),
        ('[signal."F*"]\nnarrow_window = 0.9\n', ['[signal."F*"]', "must be longer than"]),
        ('[signal."F*"]\nscale = "big"\n', ['[signal."F*"]', "scale"]),
        ("signal = 3\n", ["signal must be tables", "3"]),
        ('[signal]\n"F*" = 2\n', ['[signal."F*"] must be a table', "2"]),
        ('[signal.""]\nscale = 2\n', ["empty pattern"]),
    ],
)
def test_a_bad_table_is_an_error_naming_it(tmp_path, table, words):
    path = _file(tmp_path, "wide_window = 0.5\nnarrow_window = 0.02\n" + table)
    with pytest.raises(ConfigError) as caught:
        load_signal_configs(path)
    for word in words:
        assert word in str(caught.value)
    assert "configs.toml" in str(caught.value)


def test_the_default_must_be_whole(tmp_path):
    path = _file(tmp_path, '[signal."F*"]\nwide_window = 0.5\nnarrow_window = 0.02\n')
    with pytest.raises(ConfigError, match="missing key"):
        load_signal_configs(path)


def test_a_command_that_runs_one_config_refuses_tables_per_signal(tmp_path):
    path = _file(tmp_path, PER_AXIS)
    # analyze and survey read them (tests/test_analyze_configs.py); simulate and compare do not
    for args in (("simulate",), ("compare", STIFF_CSV, "--vibrating", "0:1")):
        line = assert_clean_error(run(*args, "--config", path))
        assert "per signal" in line and "analyze and survey" in line
    with pytest.raises(ConfigError, match="per signal"):
        load_config(path)


def _summary(log, signal, config):
    """What ``analyze LOG --signal S`` with ``config`` alone computes."""
    plan = plan_outputs(str(log), format="table")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", VibtoolWarning)  # the survey's rows hold them
        return (
            analyze_signals(log, SignalRequest(signal=signal), (), config, plan).reports[0].summary
        )


def test_survey_config_uses_each_signals_table(tmp_path):
    logs = tmp_path / "logs"
    logs.mkdir()
    shutil.copy(STIFF_CSV, logs / "stiff.csv")
    path = _file(
        tmp_path,
        "wide_window = 0.5\nnarrow_window = 0.02\n\n"
        '[signal."vel*"]\nwide_window = 0.3\nnarrow_window = 0.01\nv_max = 25.0\n',
    )
    plain = run("survey", logs, "--signal", "force", "--signal", "velocity", "--format", "json")
    assert plain.returncode == 0, plain.stderr.decode()
    proc = run(
        "survey",
        logs,
        "--signal",
        "force",
        "--signal",
        "velocity",
        "--config",
        path,
        "--format",
        "json",
    )
    assert proc.returncode == 0, proc.stderr.decode()
    assert "Warning" not in proc.stderr.decode()
    rows = {r["signal"]: r for r in json.loads(proc.stdout)}
    expected = {
        "force": ObserverConfig(0.5, 0.02),
        "velocity": ObserverConfig(0.3, 0.01, v_max=25.0),
    }
    for signal, config in expected.items():
        assert rows[signal]["config"] == config.to_dict()
        summary = _summary(logs / "stiff.csv", signal, config)
        assert rows[signal]["peak_index"] == summary.peak_index
    before = {r["signal"]: r for r in json.loads(plain.stdout)}
    assert before["velocity"]["peak_index"] != rows["velocity"]["peak_index"]  # the table told


def test_a_pattern_that_names_no_surveyed_signal_is_a_warning(tmp_path):
    logs = tmp_path / "logs"
    logs.mkdir()
    shutil.copy(STIFF_CSV, logs / "stiff.csv")
    path = _file(tmp_path, PER_AXIS)
    proc = run("survey", logs, "--signal", "velocity", "--config", path, "--format", "json")
    assert proc.returncode == 0, proc.stderr.decode()
    err = proc.stderr.decode()
    assert 'Warning: the config\'s table(s) [signal."/wrench.wrench.force.z"]' in err
    assert "named none of the 1 signal(s)" in err
    configs = load_signal_configs(path)
    assert configs.unmatched(["/wrench.wrench.force.y"]) == (
        "/wrench.wrench.force.z",
        "/joint_states.velocity[*]",
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error", VibtoolWarning)
        survey(logs, ["velocity"], SignalConfigs(configs.default, (("vel*", configs.default),)))
