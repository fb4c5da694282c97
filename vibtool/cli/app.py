"""The ``vibtool`` command group: one session per run, and the error boundary (library and
usage errors become one ``Error:`` line and exit status 2; the run's notes are dropped)."""

from __future__ import annotations

import os
import sys
from typing import Any, NoReturn

import click

from .._version import __version__
from ..errors import VibtoolError
from .analyze import analyze
from .compare import compare
from .flags import flag_of
from .node import node
from .repeats import check_repeats
from .session import EXIT_BROKEN_PIPE, EXIT_ERROR, EXIT_INTERRUPTED, Session
from .simulate import simulate
from .survey import survey
from .topics import topics
from .tune import tune

# click 8.2 names it NoArgsIsHelpError; older releases have no such exception
_NO_ARGS_IS_HELP = getattr(click.exceptions, "NoArgsIsHelpError", ())


class _ReaderGone(Exception):
    """The reader of our stdout went away (``| head``)."""


class VibtoolGroup(click.Group):
    """A group that runs each invocation in its own :class:`Session`."""

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except BrokenPipeError:
            # click would turn EPIPE into exit status 1, which --fail-above uses
            raise _ReaderGone() from None

    def resolve_command(
        self, ctx: click.Context, args: list[str]
    ) -> tuple[str | None, click.Command | None, list[str]]:
        name, command, rest = super().resolve_command(ctx, args)
        if command is not None and name is not None and not ctx.resilient_parsing:
            # every command, however it was registered: no option silently keeps its last value
            sub = command.context_class(
                command, info_name=name, parent=ctx, **command.context_settings
            )
            check_repeats(command, sub, rest)
        return name, command, rest

    def main(self, *args: Any, **kwargs: Any) -> NoReturn:
        kwargs["standalone_mode"] = False
        session = Session()
        kwargs["obj"] = session
        with session.catching_warnings():
            rv = self._run(*args, **kwargs)
            session.say_held()
        sys.exit(rv if isinstance(rv, int) else 0)

    def _run(self, *args: Any, **kwargs: Any) -> Any:
        """``click.Group.main`` with every way out of it but success turned into an exit."""
        try:
            return super().main(*args, **kwargs)
        except _NO_ARGS_IS_HELP as exc:
            click.echo(exc.ctx.get_help() if exc.ctx else str(exc))
            sys.exit(0)
        except click.UsageError as exc:
            hint = f" (see '{exc.ctx.command_path} --help')" if exc.ctx else ""
            _fail(f"{_fit(exc.format_message())}{hint}")
        except click.exceptions.Abort:
            sys.exit(EXIT_INTERRUPTED)
        except click.ClickException as exc:
            _fail(_fit(exc.format_message()))
        except VibtoolError as exc:
            _fail(exc.spelled(flag_of))
        except _ReaderGone:
            # point stdout at /dev/null so the interpreter's final flush does not fail
            # too, and exit as a process killed by SIGPIPE would (not 1: --fail-above)
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            sys.exit(EXIT_BROKEN_PIPE)
        except KeyboardInterrupt:
            sys.exit(EXIT_INTERRUPTED)


def _fit(message: str) -> str:
    """Click's message with every word over 80 characters cut: click quotes what was typed."""
    return " ".join(
        w if len(w) <= 80 else f"{w[:60]}…({len(w)} characters)" for w in message.split()
    )


def _fail(message: str) -> NoReturn:
    message = " ".join(str(message).split())  # one line, whatever the library said
    click.echo(f"Error: {message}", err=True)
    sys.exit(EXIT_ERROR)


#: Every command's: help up to 100 columns wide, with the options' defaults.
CONTEXT = {"help_option_names": ["-h", "--help"], "max_content_width": 100, "show_default": True}


COMMANDS = [analyze, compare, node, simulate, survey, topics, tune]


@click.group(cls=VibtoolGroup, context_settings=CONTEXT, commands=COMMANDS)
@click.version_option(__version__, prog_name="vibtool")
def cli() -> None:
    """Find and suppress vibrations in physical human-robot interaction.

    The time-domain vibration observer and controller of Lecours, Otis, Belzile
    and Gosselin (Mechatronics, 2016). Units are SI: seconds, hertz, index units.

    \b
    Examples:
      vibtool analyze sample_data/stiff_interaction.csv --signal velocity
      vibtool topics run.bag
      vibtool tune --fl 2 --fh 15 --rate 500 --output tuning.toml
      vibtool simulate --plant slider --scenario stiff-hold --config tuning.toml --check
      vibtool compare --scenario stiff-hold --scenario free-move
    """


def main(*args: Any, **kwargs: Any) -> NoReturn:
    """Entry point of the ``vibtool`` console script.

    Parameters
    ----------
    *args, **kwargs
        As :meth:`click.Group.main` (``args`` defaults to ``sys.argv[1:]``).

    Returns
    -------
    NoReturn
        Exits with the command's status.
    """
    cli.main(*args, prog_name="vibtool", **kwargs)
