"""The hostile-case harness itself: it sees a clean error, a traceback and a hang."""

from __future__ import annotations

from cli_helpers import STIFF_CSV
from hostile import problems


def test_a_clean_error_passes(hostile, tmp_path):
    outcome = hostile.run(["analyze", tmp_path / "missing.csv", "--signal", "velocity"])
    assert outcome.returncode == 2
    assert problems(outcome, tmp_path) == []


def test_a_good_run_passes(hostile, tmp_path):
    outcome = hostile.run(["analyze", STIFF_CSV, "--signal", "velocity", "-o", tmp_path / "t.csv"])
    assert outcome.returncode == 0, outcome.stderr
    assert problems(outcome) == []


def test_a_usage_error_leaves_nothing(hostile, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    outcome = hostile.run(["analyze", STIFF_CSV, "--signal", "nope", "-o", out / "t.csv"])
    assert problems(outcome, out) == []
