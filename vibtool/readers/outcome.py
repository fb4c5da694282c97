"""What reading one signal of several gave: the signal or its error, and its own warnings."""

from __future__ import annotations

import dataclasses
import sys
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass

from ..errors import VibtoolError, VibtoolWarning
from ..series.request import Signal

__all__ = [
    "SignalOutcome",
    "attempt",
    "recorded",
    "reissue",
    "say",
    "shared",
    "signals_of",
    "texts",
]


@dataclass(frozen=True)
class SignalOutcome:
    """What reading one signal gave, as reading it alone would give it.

    Attributes
    ----------
    signal : Signal or None
        The signal, None when it could not be read.
    error : VibtoolError or None
        Why it could not be read (None: it was).
    warnings : tuple of warnings.WarningMessage or str
        The warnings reading it alone issues, in order: those of the whole log
        first (shared with the other signals), then its own.
    """

    signal: Signal | None = None
    error: VibtoolError | None = None
    warnings: tuple[warnings.WarningMessage | str, ...] = ()

    def result(self) -> Signal:
        """The signal, vibtool's warnings in its ``warnings`` (others issued again); or raise the error."""
        said = texts(self.warnings)
        if self.error is not None:
            for text in said:
                warnings.warn(text, VibtoolWarning, stacklevel=2)
            raise self.error
        assert self.signal is not None
        signal = self.signal
        return dataclasses.replace(signal, warnings=tuple(dict.fromkeys((*signal.warnings, *said))))


def texts(said: Iterable[warnings.WarningMessage | str]) -> tuple[str, ...]:
    """The texts of vibtool's warnings in ``said``; the others are issued again."""
    out = []
    for w in said:
        if isinstance(w, str):
            out.append(w)
        elif issubclass(w.category, VibtoolWarning):
            message = w.message
            out.append(str(message.args[0]) if isinstance(message, Warning) else str(message))
        else:
            reissue([w])
    return tuple(out)


@contextmanager
def recorded(said: list[warnings.WarningMessage]) -> Iterator[None]:
    """Record every warning of the block into ``said`` instead of issuing it."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        try:
            yield
        finally:
            said.extend(seen)


@contextmanager
def shared(said: list[warnings.WarningMessage]) -> Iterator[None]:
    """Record the warnings of a step several signals share; issue them again if it raises."""
    try:
        with recorded(said):
            yield
    except BaseException:
        reissue(said)
        raise


def attempt(
    read: Callable[[], Signal], before: Iterable[warnings.WarningMessage] = ()
) -> SignalOutcome:
    """The outcome of ``read()``: its signal or its :class:`VibtoolError`, and its warnings."""
    said = list(before)
    try:
        with recorded(said):
            signal = read()
    except VibtoolError as exc:
        return SignalOutcome(error=exc, warnings=tuple(said))
    return SignalOutcome(signal=signal, warnings=tuple(said))


def reissue(said: Iterable[warnings.WarningMessage]) -> None:
    """Issue recorded warnings again, from where they were issued, through the filters in force."""
    for w in said:
        module = next(
            (m for m in list(sys.modules.values()) if getattr(m, "__file__", None) == w.filename),
            None,
        )
        if module is None:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
            continue
        space = vars(module)
        warnings.warn_explicit(
            w.message,
            w.category,
            w.filename,
            w.lineno,
            module=space["__name__"],
            registry=space.setdefault("__warningregistry__", {}),
            module_globals=space,
        )


def signals_of(outcomes: Sequence[SignalOutcome]) -> list[Signal]:
    """The signals of ``outcomes``, each with its warnings (:meth:`SignalOutcome.result`)."""
    failed = next((k for k, o in enumerate(outcomes) if o.error is not None), None)
    if failed is None:
        return [o.result() for o in outcomes]
    before = [w for o in outcomes[: failed + 1] for w in texts(o.warnings)]
    for text in dict.fromkeys(before):
        warnings.warn(text, VibtoolWarning, stacklevel=2)
    raise outcomes[failed].error  # type: ignore[misc]


def say(signals: list[Signal]) -> list[Signal]:
    """``signals``, after issuing each of their warnings once (a :class:`VibtoolWarning`)."""
    for text in dict.fromkeys(w for s in signals for w in s.warnings):
        warnings.warn(text, VibtoolWarning, stacklevel=3)
    return signals
