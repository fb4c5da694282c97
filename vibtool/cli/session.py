"""One run of the ``vibtool`` command (a new :class:`Session` each, no module state): the
notes and warnings it holds until it succeeds."""

from __future__ import annotations

import json
import sys
import warnings
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, TextIO

import click

from ..errors import VibtoolWarning, exact, number, number_over
from .flags import spelled

if TYPE_CHECKING:
    from ..outputs.plan import Plan

#: Exit status of a run that worked but failed its gate (``--fail-above``, ``--check``).
EXIT_FAILED = 1
#: Exit status of bad input or bad options: one ``Error:`` line on stderr.
EXIT_ERROR = 2
#: Exit status when the reader of stdout went away (``| head``), as if killed by SIGPIPE.
EXIT_BROKEN_PIPE = 128 + 13
#: Exit status on Ctrl-C, as a shell reports SIGINT.
EXIT_INTERRUPTED = 130


class Session:
    """What one invocation says on stderr besides an error: ``held`` until it has succeeded
    (bad input gives one line), or after :meth:`go_live` (a stream) said as they come."""

    def __init__(self) -> None:
        self.held: list[str] = []
        self.live = False
        self._warned: set[str] = set()

    def tell(self, text: str) -> None:
        """Say ``text`` on stderr: now when live, else once the command has succeeded."""
        if self.live:
            click.echo(text, err=True)
        else:
            self.held.append(text)

    def go_live(self) -> None:
        """From now on say things as they happen (what is held still waits)."""
        self.live = True

    def say_held(self) -> None:
        """Say what was held, in order: the command succeeded."""
        for text in self.held:
            click.echo(text, err=True)
        self.held.clear()

    def shown(self, warnings_shown: Iterable[str]) -> None:
        """Hold back no ``Warning:`` line for these texts: stdout has shown them on this terminal."""
        lines = {f"Warning: {text}" for text in warnings_shown}
        self.held = [text for text in self.held if text not in lines]

    def put(self, text: str, plan: Plan, role: str) -> None:
        """Print ``text`` on stdout, or write it to the plan's file of ``role`` and say so."""
        out = plan[role]
        if out.path is None:
            click.echo(text, nl=False)
            return
        plan.write({role: lambda tmp: tmp.write_text(text, encoding="utf-8")})
        self.tell(f"wrote {out.name}")

    def show_warning(
        self,
        message: Warning | str,
        category: type[Warning],
        filename: str,
        lineno: int,
        file: TextIO | None = None,
        line: str | None = None,
    ) -> None:
        """:func:`warnings.showwarning` for this run: a ``Warning:`` line, held or said."""
        if issubclass(category, VibtoolWarning):
            text = str(message.args[0]) if isinstance(message, Warning) else str(message)
            said = f"Warning: {spelled(text)}"
        else:
            said = warnings.formatwarning(message, category, filename, lineno, line).rstrip()
        if said not in self._warned:  # several signals of one log share what is said of the log
            self._warned.add(said)
            self.tell(said)

    @contextmanager
    def catching_warnings(self) -> Iterator[None]:
        """Route warnings to :meth:`show_warning` while the run lasts; restore them after."""
        with warnings.catch_warnings():
            # The command's warnings are lines of its output, never exceptions, whatever
            # filters the caller set (pytest turns VibtoolWarning into errors).
            warnings.filterwarnings("default", category=VibtoolWarning)
            warnings.showwarning = self.show_warning
            yield


#: Decorator passing the invocation's :class:`Session` as a command's first argument.
pass_session = click.make_pass_decorator(Session)


def as_json(document: object) -> str:
    """A result's ``to_dict()`` as the JSON every command prints (strict: no NaN)."""
    return json.dumps(document, indent=2, allow_nan=False) + "\n"


def stdout_is_terminal() -> bool:
    """Whether standard output is a terminal (tables), not a pipe or a file (CSV, JSON)."""
    return sys.stdout.isatty()


def exceeded(
    what: str, index: float, limit: float, time: float | None = None, more: str = ""
) -> str:
    """The line that says ``what`` (an index) went over ``--fail-above`` (at ``time``, s)."""
    at = "" if time is None else f" at t = {number(time, 12)} s"
    return (
        f"vibtool: {what} {number_over(index, limit)}{at} exceeds --fail-above {exact(limit)}{more}"
    )
