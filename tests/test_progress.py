"""The progress bar: drawn on a terminal (a real pseudo-terminal here), silent elsewhere."""

from __future__ import annotations

import io
import os

import pytest
from cli_helpers import read_terminal

from vibtool.outputs.progress import Progress

pty = pytest.importorskip("pty")


def test_nothing_is_written_when_stderr_is_not_a_terminal():
    out = io.StringIO()
    with Progress("reading /wrench", 10, stream=out) as bar:
        for _ in range(10):
            bar.update()
    assert not bar.active
    assert out.getvalue() == ""
    assert bar.done == 10


def test_a_terminal_gets_a_bar_and_a_clean_line_after_it():
    master, slave = pty.openpty()
    try:
        with open(slave, "w") as term:  # closed here, so reading below ends at all it drew
            with Progress("reading /wrench", 4, stream=term) as bar:
                bar.update(3)
            assert bar.active
        drawn = read_terminal(master)
    finally:
        os.close(master)
    text = drawn.decode()
    assert "reading /wrench [" in text
    assert "3/4" in text
    assert text.endswith("\r\x1b[2K")  # the line is cleared for what follows
