"""Several signals of one log: the patterns expanded, the log read once, the observer run on each.

:func:`expand_signals` turns what ``--signal`` was given (names, and patterns
of :mod:`vibtool.readers.patterns`: ``F?``, ``/wrench.wrench.force.*``,
``/joint_states.velocity[*]``) into the signals of the log, in the order given
(a pattern's signals in natural order), each once; :func:`observe_signals`
reads them with one :func:`vibtool.readers.read_signals` call and runs the
observer on each with its own config (one for all, or a lookup by signal such
as :class:`vibtool.survey.SignalConfigs`), each exactly as a run on that
signal alone.
"""

from __future__ import annotations

import dataclasses
import shlex
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, runtime_checkable

from ..errors import InputError, VibtoolWarning, arg, quote
from ..observer.config import ObserverConfig
from ..observer.offline import observe
from ..observer.summary import Summary
from ..observer.timeline import ObserverResult
from ..readers.patterns import candidates, expand, is_pattern, listed
from ..series.clock import start_utc
from ..series.request import Signal, SignalRequest
from .inputs import given_period

__all__ = [
    "ConfigLookup",
    "SignalRun",
    "config_for",
    "expand_signals",
    "log_is_table",
    "observe_signals",
]


@runtime_checkable
class ConfigLookup(Protocol):
    """The observer's parameters by signal (:class:`vibtool.survey.SignalConfigs` is one)."""

    def for_signal(self, signal: str) -> ObserverConfig:
        """The config of ``signal`` (a column's name or ``/topic.field.path``)."""
        ...


def config_for(config: ObserverConfig | ConfigLookup, signal: str) -> ObserverConfig:
    """The config ``signal`` is observed with.

    Parameters
    ----------
    config : ObserverConfig or ConfigLookup
        One config for every signal, or a lookup by signal.
    signal : str
        The signal's name as the log gives it.

    Returns
    -------
    ObserverConfig
    """
    return config if isinstance(config, ObserverConfig) else config.for_signal(signal)


@dataclass(frozen=True)
class SignalRun:
    """One signal of an analysis: what was read, the observer's run, its figures.

    Attributes
    ----------
    signal : Signal
        As read.
    result : ObserverResult
        The observer's run over it.
    summary : Summary
        Its key figures, caveats included.
    warnings : tuple of str
        What was said while observing it (messages may hold parameter references).
    """

    signal: Signal
    result: ObserverResult
    summary: Summary
    warnings: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        """The signal's name (the ``signal`` column of a long-form output)."""
        return self.signal.name

    @property
    def config(self) -> ObserverConfig:
        """The parameters it was observed with."""
        return self.result.config


def _topics_hint(source: str | Path) -> str:
    return quote("vibtool topics " + shlex.quote(str(source)), 200)


def log_is_table(source: str | Path, request: SignalRequest, signals: Sequence[str]) -> bool:
    """Whether brackets in ``signals`` are character classes: the log is a table.

    Only asked (of the file's first bytes) when a bracket is all that could make
    an entry a pattern; standard input counts as a message log, brackets there
    being names (``velocity[elbow_joint]``).

    Parameters
    ----------
    source : str or Path
        The log (``"-"``: standard input).
    request : SignalRequest
        How to read it (``ros2_csv`` picks a reader).
    signals : sequence of str
        What ``--signal`` was given.

    Returns
    -------
    bool
        True for a table; for a file whose kind does not matter to ``signals``,
        True, since the answer changes nothing.

    Raises
    ------
    InputError
        If the log must be asked and cannot be opened.
    """
    if str(source) == "-" or not any("[" in s and not is_pattern(s, table=False) for s in signals):
        return str(source) != "-"
    from ..readers import open_source
    from ..readers.base import TableReader

    return isinstance(open_source(source, request)[1], TableReader)


def expand_signals(
    source: str | Path, request: SignalRequest, signals: Sequence[str]
) -> list[str | None]:
    """The signals of ``source`` that ``signals`` names, in the order given, each once.

    Parameters
    ----------
    source : str or Path
        The log (``"-"``: standard input, which takes names only).
    request : SignalRequest
        Its ``time`` (left out of a table's columns) and ``ros_distro``; its
        ``signal`` is the one signal when ``signals`` is empty.
    signals : sequence of str
        Names as ``--signal`` takes them, and patterns
        (:func:`~vibtool.readers.patterns.is_pattern`).

    Returns
    -------
    list of str or None
        The names to read; ``[request.signal]`` (None: the reader chooses) when
        ``signals`` is empty. A name that is no pattern is kept as given (the
        reader says if it does not exist); a pattern's signals come in natural
        order (:func:`~vibtool.readers.patterns.expand`: the elements of a
        JointState array by joint name, in the message's order).

    Raises
    ------
    InputError
        For a pattern that names no signal (the message lists the log's
        signals), a pattern with standard input, or an unreadable log.
    """
    if not signals:
        return [request.signal]
    table = log_is_table(source, request, signals)
    patterns = [s for s in signals if is_pattern(s, table=table)]
    if not patterns:
        return list(dict.fromkeys(signals))
    if str(source) == "-":
        raise InputError(
            f"{arg('signal', patterns[0])} is a pattern, matched against what a log holds; "
            "standard input cannot be listed first: name each signal, or pass the file"
        )
    from ..readers.inventory import inventory

    inv = inventory(source, ros_distro=request.ros_distro, timing=False)
    found, unmatched = expand(signals, inv, time=request.time)
    if unmatched:
        raise InputError(
            f"no signal matches {arg('signal', unmatched[0])} in {quote(str(source))}; it has "
            f"{listed(candidates(inv, time=request.time))} (see {_topics_hint(source)})"
        )
    return list(found)


def _shown(seen: Sequence[warnings.WarningMessage]) -> tuple[str, ...]:
    """Show the recorded warnings again, as they would have been; the texts of vibtool's."""
    for w in seen:
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return tuple(
        str(w.message.args[0])
        if isinstance(w.message, Warning) and w.message.args
        else str(w.message)
        for w in seen
        if issubclass(w.category, VibtoolWarning)
    )


def _observe_one(
    source: str | Path,
    request: SignalRequest,
    signal: Signal,
    config: ObserverConfig,
    measured: float | None = None,
) -> SignalRun:
    """One signal's run; ``measured``: the ``T_s`` a run on the same times found."""
    given = given_period(request, signal.time_name)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always", VibtoolWarning)
        result = observe(
            signal.time,
            signal.value,
            config,
            sample_period=measured if given is None else given,
            signal_name=signal.name,
            signal_unit=signal.unit,
        )
    summary = result.summary(source=request.command(str(source)))
    summary = summary.with_start(start_utc(signal.start_utc_ns))
    return SignalRun(signal, result, summary, _shown(seen))


def observe_signals(
    source: str | Path,
    request: SignalRequest,
    signals: Sequence[str | None],
    config: ObserverConfig | ConfigLookup,
    unit: str | None = None,
) -> tuple[list[SignalRun], tuple[str, ...]]:
    """Read ``signals`` of ``source`` at once and run the observer on each.

    Each run is the one a single-signal analysis of that signal makes: the
    same reading, the same given or measured ``T_s``, the same observer.

    Parameters
    ----------
    source : str or Path
        The log (``"-"``: standard input).
    request : SignalRequest
        How to read; its ``signal`` is replaced by each name.
    signals : sequence of str or None
        From :func:`expand_signals`.
    config : ObserverConfig or ConfigLookup
        One config for all, or a lookup by signal name.
    unit : str, optional
        The unit of a signal whose column names none.

    Returns
    -------
    (list of SignalRun, tuple of str)
        The runs in the order of ``signals`` (a signal read twice, by its name
        and its position, is kept once), and what was said while reading the
        log. Every warning is also shown, as a single run shows it.

    Raises
    ------
    InputError, DataError, ConfigError
        From reading the log, or the observer's input contract.
    """
    from ..readers import read_signals

    requests = [dataclasses.replace(request, signal=name) for name in signals]
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always", VibtoolWarning)
        read = read_signals(source, requests)
    read = [s if s.unit or not unit else dataclasses.replace(s, unit=unit) for s in read]
    said = _shown(seen)
    runs: dict[str, SignalRun] = {}
    # signals of one topic share their times: the median step is measured once
    periods: dict[int, float] = {}
    for req, signal in zip(requests, read):
        if signal.name not in runs:
            run = _observe_one(
                source, req, signal, config_for(config, signal.name), periods.get(id(signal.time))
            )
            if given_period(req, signal.time_name) is None:
                periods[id(signal.time)] = run.result.sample_period
            runs[signal.name] = run
    return list(runs.values()), said
