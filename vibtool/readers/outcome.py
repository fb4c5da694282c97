"""What reading one signal of several gave: the signal or its error, and its own warnings.

A reader that reads several signals of one log in one go
(:meth:`~vibtool.readers.base.Reader.read_signal_outcomes`) gives each a
:class:`SignalOutcome`: what reading that signal alone would give, its
warnings included. The warnings of a step several signals share (opening the
log, parsing a table, collecting a topic's fields) are recorded once
(:func:`recorded`) and belong to every signal of that step; the warnings of
one signal's own step (:func:`attempt`) to it alone. :func:`signals_of` turns
the outcomes back into what :func:`vibtool.readers.read_signals` gives: the
warnings issued again (a shared one once), the first error raised.
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass

from ..errors import VibtoolError
from ..series.request import Signal

__all__ = ["SignalOutcome", "attempt", "recorded", "reissue", "shared", "signals_of"]


@dataclass(frozen=True)
class SignalOutcome:
    """What reading one signal gave, as reading it alone would give it.

    Attributes
    ----------
    signal : Signal or None
        The signal, None when it could not be read.
    error : VibtoolError or None
        Why it could not be read (None: it was).
    warnings : tuple of warnings.WarningMessage
        The warnings reading it alone issues, in order: those of the whole log
        first (shared with the other signals), then its own.
    """

    signal: Signal | None = None
    error: VibtoolError | None = None
    warnings: tuple[warnings.WarningMessage, ...] = ()

    def result(self) -> Signal:
        """Issue the warnings again, then give the signal or raise the error.

        Returns
        -------
        Signal

        Raises
        ------
        VibtoolError
            The error, when the signal could not be read.
        """
        reissue(self.warnings)
        if self.error is not None:
            raise self.error
        assert self.signal is not None
        return self.signal


@contextmanager
def recorded(said: list[warnings.WarningMessage]) -> Iterator[None]:
    """Record every warning of the block into ``said`` instead of issuing it.

    Parameters
    ----------
    said : list of warnings.WarningMessage
        Extended with the block's warnings (also when it raises).

    Yields
    ------
    None
    """
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        try:
            yield
        finally:
            said.extend(seen)


@contextmanager
def shared(said: list[warnings.WarningMessage]) -> Iterator[None]:
    """Record the warnings of a step several signals share; issue them again if it raises.

    A step that raises fails every signal of the call, as it fails each alone,
    after its warnings; recorded, they belong to every signal that went through it.

    Parameters
    ----------
    said : list of warnings.WarningMessage
        Extended with the block's warnings.

    Yields
    ------
    None
    """
    try:
        with recorded(said):
            yield
    except BaseException:
        reissue(said)
        raise


def attempt(
    read: Callable[[], Signal], before: Iterable[warnings.WarningMessage] = ()
) -> SignalOutcome:
    """The outcome of ``read()``: its signal or its :class:`VibtoolError`, and its warnings.

    Parameters
    ----------
    read : callable
        Builds one signal.
    before : iterable of warnings.WarningMessage
        The warnings of the shared steps the signal came through, put first.

    Returns
    -------
    SignalOutcome
    """
    said = list(before)
    try:
        with recorded(said):
            signal = read()
    except VibtoolError as exc:
        return SignalOutcome(error=exc, warnings=tuple(said))
    return SignalOutcome(signal=signal, warnings=tuple(said))


def reissue(said: Iterable[warnings.WarningMessage]) -> None:
    """Issue recorded warnings again, from where they were issued, through the filters in force.

    Parameters
    ----------
    said : iterable of warnings.WarningMessage
        As :func:`recorded` recorded them.
    """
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
    """The signals of ``outcomes``, their warnings issued again, a shared warning once.

    Parameters
    ----------
    outcomes : sequence of SignalOutcome
        In the order of the requests.

    Returns
    -------
    list of Signal

    Raises
    ------
    VibtoolError
        The error of the first outcome that has one (after the warnings of
        the outcomes up to it).
    """
    issued: set[int] = set()
    signals = []
    for outcome in outcomes:
        reissue(w for w in outcome.warnings if id(w) not in issued)
        issued.update(id(w) for w in outcome.warnings)
        if outcome.error is not None:
            raise outcome.error
        assert outcome.signal is not None
        signals.append(outcome.signal)
    return signals
