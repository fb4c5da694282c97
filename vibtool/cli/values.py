"""The number types of the options: finite (``nan`` and ``inf`` refused), optionally bounded.

Every numeric option of every command is one of these (``tests/test_hostile_options.py``).
"""

from __future__ import annotations

import math
from typing import Any

import click

from ..errors import number, quote


class Number(click.ParamType):
    """A number option (``float`` or ``int``) that refuses NaN and the infinities (unless
    ``infinity``: ``--force-limit inf``), and optionally bounds it (inclusive).

    ``click``'s ``float`` takes ``nan`` and ``inf`` (and ``FloatRange`` lets NaN
    through its comparisons): ``--fail-above nan`` could never trip. Ranges the
    library checks with its own message are left to it.
    """

    def __init__(
        self,
        kind: type[float] | type[int] = float,
        low: float | None = None,
        high: float | None = None,
        *,
        infinity: bool = False,
    ) -> None:
        self.kind = kind
        self.low, self.high = low, high
        self.infinity = infinity
        # the metavar click shows in --help, as for its own float and int
        self.name = "float" if kind is float else "integer"

    def _range(self) -> str:
        if self.low is not None and self.high is not None:
            return f"from {number(self.low)} to {number(self.high)}"
        if self.low is not None:
            return f">= {number(self.low)}"
        assert self.high is not None
        return f"<= {number(self.high)}"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        """The value as ``kind``; a usage error naming the option and the text otherwise."""
        if isinstance(value, int | float) and not isinstance(value, bool):
            result: float | int = value  # a default, or a value given in Python
            shown = repr(value)
        else:
            text = str(value).strip()
            shown = quote(text)
            try:
                result = self.kind(text)
            except (ValueError, OverflowError):  # not a number, or over 4300 digits
                if text.lstrip("+-").isdigit():
                    self.fail(f"{shown} has more digits than a number can be read with", param, ctx)
                noun = "number" if self.kind is float else "whole number"
                self.fail(f"{shown} is not a {noun}", param, ctx)
        if isinstance(result, float) and not math.isfinite(result):
            if not (self.infinity and result == math.inf):
                hint = " (or inf)" if self.infinity else ""
                self.fail(f"{shown} is not a finite number{hint}", param, ctx)
        elif (self.low is not None and result < self.low) or (
            self.high is not None and result > self.high
        ):
            self.fail(f"{shown} is not {self._range()}", param, ctx)
        return result


#: Any finite number: what every float option takes unless it says otherwise.
FINITE = Number()
#: Any whole number.
WHOLE = Number(int)
#: A noise seed: numpy takes whole numbers from 0.
SEED = Number(int, 0)
