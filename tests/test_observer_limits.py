"""``limit_unit``: the readings of the paper's rate limits as a config field, file key and flag.

The semantics of each reading are in ``test_observer_contract.py`` and the C step's
bit identity with ``kernel_reference.py`` in ``test_kernel.py``; here the field is validated, round-trips
through TOML and JSON (omitted at the default, so older files and outputs are unchanged),
and ``--limit-unit`` means on the command line what the file key means.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_helpers import assert_clean_error, run

from vibtool import ConfigError, ObserverConfig, preset
from vibtool.observer.config import (
    LIMIT_UNITS,
    config_from_mapping,
    config_to_json,
    config_to_toml,
    load_config,
)


@pytest.mark.parametrize("bad", ["per-minute", "", 1.0, None])
def test_an_unknown_unit_is_refused_naming_the_valid_ones(bad):
    with pytest.raises(ConfigError, match="limit_unit must be one of per-second, per-sample"):
        ObserverConfig(0.25, 0.03, limit_unit=bad)


def test_the_default_is_the_papers_units_and_is_left_out_of_files():
    cfg = preset("slider")
    assert cfg.limit_unit == "per-second" == LIMIT_UNITS[0]
    assert "limit_unit" not in config_to_toml(cfg) and "limit_unit" not in config_to_json(cfg)
    assert "limit_unit" not in cfg.to_dict()


@pytest.mark.parametrize("unit", LIMIT_UNITS[1:])
@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_a_unit_round_trips_through_a_config_file(tmp_path, unit, suffix):
    cfg = preset("iad").replace(limit_unit=unit)
    path = tmp_path / f"tuning{suffix}"
    path.write_text(config_to_toml(cfg) if suffix == ".toml" else config_to_json(cfg))
    assert load_config(path) == cfg
    assert cfg.to_dict()["limit_unit"] == unit


def test_a_bad_unit_in_a_file_names_the_file_and_the_key():
    with pytest.raises(ConfigError, match=r"tuning\.toml: limit_unit must be one of"):
        config_from_mapping(
            {"wide_window": 0.25, "narrow_window": 0.03, "limit_unit": "fast"},
            source="tuning.toml",
        )


@pytest.fixture(scope="module")
def burst_log(tmp_path_factory):
    path = tmp_path_factory.mktemp("limits") / "burst.csv"
    t = np.arange(4000) / 500.0
    y = 0.1 * np.sin(2 * np.pi * 20 * t) * ((t > 2) & (t < 4))
    path.write_text(
        "time,value\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(t.tolist(), y.tolist()))
    )
    return path


@pytest.mark.parametrize("unit", LIMIT_UNITS[1:])
def test_the_flag_is_the_file_key_and_changes_the_index(tmp_path, burst_log, unit):
    tuning = tmp_path / "tuning.toml"
    tuning.write_text(config_to_toml(preset("slider").replace(limit_unit=unit)))
    common = ["analyze", burst_log, "--signal", "value", "--format", "json"]
    by_file = run(*common, "--config", tuning, "-o", tmp_path / "file.csv")
    by_flag = run(*common, "--limit-unit", unit, "-o", tmp_path / "flag.csv")
    default = run(*common, "-o", tmp_path / "default.csv")
    for done in (by_file, by_flag, default):
        assert done.returncode == 0, done.stderr.decode()
    assert (tmp_path / "file.csv").read_bytes() == (tmp_path / "flag.csv").read_bytes()
    assert (tmp_path / "file.csv").read_bytes() != (tmp_path / "default.csv").read_bytes()


def test_simulate_reports_the_unit_it_ran_with():
    done = run("simulate", "--limit-unit", "relative", "--duration", "2", "--format", "json")
    assert done.returncode == 0, done.stderr.decode()
    report = json.loads(done.stdout)
    assert report["config"]["limit_unit"] == "relative"
    # the controller acts within about two oscillations at 21.7 Hz (docs/rate-limits.md)
    assert report["scenarios"][0]["with_controller"]["min_eta"] == 0.02
    default = json.loads(run("simulate", "--duration", "2", "--format", "json").stdout)
    assert "limit_unit" not in default["config"]


@pytest.mark.parametrize("command", ["analyze", "simulate", "compare", "survey", "node"])
def test_every_observer_command_takes_the_flag(command):
    done = run(command, "--limit-unit", "per-minute")
    line = assert_clean_error(done)
    assert "'per-minute' is not one of" in line and "relative" in line
