"""An option that cannot repeat, given twice, is one usage error, for every command.

The options are taken from the click group itself, so a command or option
added later is covered without editing this file.
"""

from __future__ import annotations

import click
import pytest
from cli_helpers import STIFF_CSV, assert_clean_error, run, run_process

from vibtool.cli.app import cli


def _once_options():
    """(command name, option) for every option of every command that keeps one value."""
    for name, command in sorted(cli.commands.items()):
        for param in command.params:
            if isinstance(param, click.Option) and not param.multiple and not param.count:
                yield pytest.param(name, param, id=f"{name}{param.opts[0]}")


def _long(param: click.Option) -> str:
    return next((o for o in param.opts if o.startswith("--")), param.opts[0])


def _two_values(param: click.Option) -> tuple[str, str]:
    """Two different valid values where the type says what is valid."""
    if isinstance(param.type, click.Choice):
        choices = [str(c) for c in param.type.choices]
        return choices[0], choices[-1]
    if isinstance(param.type, click.Path):
        return "a.out", "b.out"
    return "1", "2"


def test_every_command_has_options_to_check():
    names = {name for name, *_ in (p.values for p in _once_options())}
    assert names == set(cli.commands)


@pytest.mark.parametrize(("command", "param"), list(_once_options()))
def test_an_option_given_twice_is_refused_naming_both_values(command, param, tmp_path):
    spelled = _long(param)
    if param.is_flag and not param.secondary_opts:
        # the same flag twice asks for the same thing: it must not be refused as a repeat
        proc = run(command, spelled, spelled, cwd=tmp_path)
        assert "given twice" not in proc.stderr.decode()
        return
    if param.is_flag:
        first, second = spelled, param.secondary_opts[0]
        args = [first, second]
    else:
        first, second = _two_values(param)
        args = [spelled, first, spelled, second]
    line = assert_clean_error(run(command, *args, cwd=tmp_path))
    assert line.startswith(f"Error: {spelled} given twice ({first} and {second}); give it once")
    assert f"'vibtool {command} --help'" in line


def test_equal_values_are_refused_too_and_spellings_are_one_option(tmp_path):
    line = assert_clean_error(run("analyze", STIFF_CSV, "--rate", "100", "--rate", "100"))
    assert "--rate given twice (100 and 100)" in line
    line = assert_clean_error(run("analyze", STIFF_CSV, "-o", "a.csv", "--output=b.csv"))
    assert "--output given twice (a.csv and b.csv)" in line
    line = assert_clean_error(run("tune", "--fl", "2", "--fl", "3", "--fl=4"))
    assert "--fl given three times (2, 3 and 4)" in line
    assert not (tmp_path / "a.csv").exists()


def test_a_value_with_spaces_is_quoted(tmp_path):
    line = assert_clean_error(run("analyze", STIFF_CSV, "--rate", "1 0", "--rate", "2"))
    assert "--rate given twice ('1 0' and 2)" in line


def test_a_flag_given_twice_alike_runs_as_given_once(tmp_path):
    once = run("analyze", STIFF_CSV, "--signal", "velocity", "--format", "json", "--resample")
    twice = run(
        "analyze", STIFF_CSV, "--signal", "velocity", "--format", "json", "--resample", "--resample"
    )
    assert once.returncode == twice.returncode == 0, twice.stderr.decode()
    assert once.stdout == twice.stdout and once.stderr == twice.stderr


def test_options_meant_to_repeat_still_repeat():
    proc = run(
        "compare",
        STIFF_CSV,
        "--signal",
        "velocity",
        "--calm",
        "0:1",
        "--calm",
        "1:2",
        "--vibrating",
        "3:8",
        "--format",
        "json",
    )
    assert proc.returncode == 0, proc.stderr.decode()


def test_a_value_that_looks_like_the_option_is_a_value():
    # "--signal --rate" gives --signal the value '--rate': --rate is not given at all
    proc = run("analyze", STIFF_CSV, "--signal", "--rate", "--rate", "100")
    assert "given twice" not in proc.stderr.decode()


def test_the_installed_command_refuses_a_repeat_with_exit_status_2():
    proc = run_process("simulate", "--duration", "1", "--duration", "2")
    line = assert_clean_error(proc)
    assert line.startswith("Error: --duration given twice (1 and 2); give it once")
