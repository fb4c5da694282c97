"""An option that cannot repeat, given twice, is a usage error, not "the last one wins" (as
click has it): the arguments are parsed once more beforehand, each option collecting every
value. A flag given twice the same way, ``multiple`` options and counters are accepted."""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

import click

_COUNT_WORDS = {2: "twice", 3: "three times"}


def _shown(option: click.Option, value: Any) -> str:
    """One value as typed: a flag by the spelling that gives it, a value as given."""
    if option.is_flag:
        if option.is_bool_flag and option.secondary_opts and value is False:
            return option.secondary_opts[0]
        return _spelling(option)
    text = " ".join(map(str, value)) if isinstance(value, tuple | list) else str(value)
    return text if text and not any(c.isspace() for c in text) else repr(text)


def _spelling(option: click.Option) -> str:
    """The option's long name if it has one (``--output`` for ``-o/--output``)."""
    return next((o for o in option.opts if o.startswith("--")), option.opts[0])


def check_repeats(command: click.Command, ctx: click.Context, args: Sequence[str]) -> None:
    """Raise a usage error (``--rate given twice (100 and 200); give it once``) for an option
    of ``command`` given more than once in ``args`` (see the module)."""
    collecting = [copy.copy(p) for p in command.params]
    once = [
        p
        for p in collecting
        if isinstance(p, click.Option) and not p.multiple and not p.count and p.name
    ]
    if not once or not args:
        return
    for param in once:
        param.multiple = True  # the parser then appends every value it is given
    parser = click.Command(command.name, params=collecting).make_parser(ctx)
    try:
        opts, _, _ = parser.parse_args(args=list(args))
    except click.UsageError:
        return  # the command's own parse says what is wrong, as it always has
    for param in once:
        given = opts.get(param.name) if param.name else None
        if not isinstance(given, list) or len(given) < 2:
            continue
        if param.is_flag and all(v == given[0] for v in given):
            continue  # --force --force: the same request twice
        times = _COUNT_WORDS.get(len(given), f"{len(given)} times")
        values = [_shown(param, v) for v in given]
        listed = f"{', '.join(values[:-1])} and {values[-1]}"
        raise click.UsageError(
            f"{_spelling(param)} given {times} ({listed}); give it once", ctx=ctx
        )
