"""An analysis end to end: a log in; timeline, extrema, figure and summary out.

What ``vibtool analyze`` does, as library calls: :func:`plan_outputs` checks
every output before any work, then :func:`analyze_log` (whole log in memory) or
:func:`analyze_stream` (constant memory, rows out as soon as they are known)
does the work; :func:`analyze_passivity` and :func:`analyze_spectral` run the
baselines of ``--observer passivity|spectral`` instead. All output files of a
run are written atomically and together: they all appear, or (on any error)
none of them does.
"""

from __future__ import annotations

import contextlib
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np

from ..errors import DataError, InputError
from ..observer.config import ObserverConfig
from ..observer.offline import EXTREMA_COLUMNS, TIMELINE_COLUMNS, ObserverResult, observe
from ..outputs.files import atomic_outputs, check_output_path
from ..outputs.summary import Summary, SummaryBuilder, summarize
from ..outputs.writers import format_for_path, open_writer
from ..series.timeseries import SignalRequest

__all__ = [
    "OBSERVERS",
    "AnalysisReport",
    "BaselineReport",
    "OutputPlan",
    "analyze_log",
    "analyze_passivity",
    "analyze_spectral",
    "analyze_stream",
    "check_baseline_plan",
    "plan_outputs",
    "read_columns",
]


@dataclass(frozen=True)
class OutputPlan:
    """Where a run's results go.

    Attributes
    ----------
    timeline_format : str
        ``csv``, ``json``, ``parquet`` or ``table`` (on a terminal: the summary;
        with ``--stream``, the rows as they come, then the summary).
    timeline : Path or None
        File for the timeline; None writes it to stdout.
    extrema, plot : Path or None
        Files for the extrema (``time,value,kind``) and the figure.
    overwrite : bool
        Replace existing files.
    """

    timeline_format: str
    timeline: Path | None = None
    extrema: Path | None = None
    plot: Path | None = None
    overwrite: bool = False

    def files(self) -> dict[str, Path]:
        """The output files by role, for those that are set."""
        roles = {"timeline": self.timeline, "extrema": self.extrema, "plot": self.plot}
        return {role: path for role, path in roles.items() if path is not None}


@dataclass(frozen=True)
class AnalysisReport:
    """What a finished run reports."""

    summary: Summary
    notes: tuple[str, ...] = ()
    result: ObserverResult | None = None  # the whole timeline, offline runs only

    def exceeds(self, limit: float | None) -> bool:
        """Whether the index ever went above ``limit`` (None: never)."""
        return limit is not None and self.summary.peak_index > limit


def plan_outputs(
    source: str,
    *,
    fmt: str | None = None,
    output: str | None = None,
    extrema: str | None = None,
    plot: str | None = None,
    overwrite: bool = False,
    stream: bool = False,
    terminal: bool = False,
) -> OutputPlan:
    """Decide and check every output of a run before any work is done.

    ``terminal`` says whether stdout is a terminal: the default format is then
    ``table`` (a summary), else ``csv``. ``output="-"`` means stdout.

    Raises
    ------
    InputError
        On an existing file (unless ``overwrite``), a missing folder, an output
        that is the input or another output, or a format that cannot go there.
    """
    from ..outputs.plotting import plot_format

    to_file = output is not None and output != "-"
    if to_file:
        fmt = fmt or format_for_path(output)
        if fmt == "table":
            raise InputError("--format table is for the terminal; write csv, json or parquet")
    else:
        fmt = fmt or ("table" if terminal and output is None else "csv")
        if fmt == "parquet" and terminal:
            raise InputError("Parquet is binary: write it with --output FILE.parquet or a pipe")
    if plot is not None:
        if stream:
            raise InputError("--plot needs the whole log; run without --stream to plot")
        plot_format(plot)
    plan = OutputPlan(
        fmt,
        Path(output) if to_file else None,
        Path(extrema) if extrema else None,
        Path(plot) if plot else None,
        overwrite,
    )
    _check_distinct(source, plan)
    return plan


def _check_distinct(source: str, plan: OutputPlan) -> None:
    inp = None if source == "-" else Path(source).resolve()
    seen: dict[Path, str] = {}
    for role, path in plan.files().items():
        check_output_path(path, overwrite=plan.overwrite)
        resolved = path.resolve()
        if resolved == inp:
            raise InputError(f"the {role} file {str(path)!r} is the input; choose another path")
        if resolved in seen:
            raise InputError(f"the {role} and {seen[resolved]} files are both {str(path)!r}")
        seen[resolved] = role


def _rate_period(request: SignalRequest, time_name: str | None) -> float | None:
    """``1 / rate`` when the times were made from the rate: the period is given, not measured."""
    return 1.0 / request.rate if time_name is None and request.rate else None


def analyze_log(
    source: str | Path,
    request: SignalRequest,
    config: ObserverConfig,
    plan: OutputPlan,
    stdout: BinaryIO | None = None,
) -> AnalysisReport:
    """Read a whole log, run the observer, and write what ``plan`` asks for.

    Parameters
    ----------
    source : str or Path
        A CSV or Parquet file, or ``"-"`` for stdin.
    request : SignalRequest
        Which column, time unit, rate, NaN policy.
    config : ObserverConfig
    plan : OutputPlan
        From :func:`plan_outputs`.
    stdout : binary file, optional
        Where a timeline without a file goes (default ``sys.stdout.buffer``).
    """
    from ..readers import read_signal

    signal = read_signal(source, request)
    result = observe(
        signal.time,
        signal.value,
        config,
        sample_period=_rate_period(request, signal.time_name),
        signal_name=signal.name,
    )
    columns = {name: getattr(result, name) for name in TIMELINE_COLUMNS}
    files = plan.files()
    with atomic_outputs(files, overwrite=plan.overwrite) as temps:
        if "timeline" in temps:
            with open(temps["timeline"], "wb") as out:
                _write_all(out, plan.timeline_format, columns)
        if "extrema" in temps:
            with open(temps["extrema"], "wb") as out:
                _write_all(out, format_for_path(files["extrema"]), result.extrema_columns())
        if "plot" in temps:
            from ..outputs.plotting import plot_format, plot_result

            plot_result(result).savefig(temps["plot"], format=plot_format(files["plot"]))
    if plan.timeline is None and plan.timeline_format != "table":
        _write_all(stdout or sys.stdout.buffer, plan.timeline_format, columns)
    return AnalysisReport(summarize(result), signal.notes, result)


#: Rows formatted at a time when writing a whole timeline (bounds the text in memory).
WRITE_ROWS = 1 << 16


def _write_all(out: BinaryIO, fmt: str, columns: dict) -> None:
    writer = open_writer(fmt, out, list(columns))
    rows = len(next(iter(columns.values())))
    for start in range(0, rows, WRITE_ROWS):
        writer.write({k: v[start : start + WRITE_ROWS] for k, v in columns.items()})
    writer.close()


def analyze_stream(
    source: str | Path,
    request: SignalRequest,
    config: ObserverConfig,
    plan: OutputPlan,
    stdout: BinaryIO | None = None,
    *,
    warmup: int | None = None,
) -> AnalysisReport:
    """Stream a CSV (a path, or ``"-"`` for stdin) through the observer, in constant memory.

    Rows go to the timeline file or to ``stdout`` as soon as they are computed;
    ``stdout`` is flushed whenever the input has nothing more to read at that
    moment (not after every row while input is plentiful). Without ``--rate``
    the first ``warmup`` samples are held back to measure ``T_s``.
    """
    from ..readers import STDIN_NAME, open_input
    from ..readers.csv_stream import CsvStream
    from ..readers.ros2_csv import Ros2CsvStream
    from .pipeline import DEFAULT_WARMUP, observe_chunks

    if request.resample:
        raise InputError("--resample needs the whole log; run without --stream to resample")
    stdout = stdout or sys.stdout.buffer
    with contextlib.ExitStack() as stack:
        stdin = str(source) == "-"
        raw = open_input(source) if stdin else stack.enter_context(open_input(source))
        stream = Ros2CsvStream if request.ros2_csv is not None else CsvStream
        reader = stream(raw, request, source=STDIN_NAME if stdin else str(source))
        temps = stack.enter_context(atomic_outputs(plan.files(), overwrite=plan.overwrite))
        out = stack.enter_context(open(temps["timeline"], "wb")) if plan.timeline else stdout
        writer = open_writer(plan.timeline_format, out, list(TIMELINE_COLUMNS))
        ext = None
        if plan.extrema is not None:
            ext = open_writer(
                format_for_path(plan.extrema),
                stack.enter_context(open(temps["extrema"], "wb")),
                list(EXTREMA_COLUMNS),
            )
        builder = None
        stream_notes: list[str] = []
        chunks = observe_chunks(
            reader.chunks(),
            config,
            notes=stream_notes,
            sample_period=_rate_period(request, reader.time_name),
            warmup=DEFAULT_WARMUP if warmup is None else warmup,
        )
        for chunk in chunks:
            builder = builder or SummaryBuilder(reader.signal_name, chunk.sample_period)
            builder.add(chunk.time, chunk.index_raw, chunk.index, chunk.eta, chunk.extrema_kind)
            writer.write(chunk.columns())
            if ext is not None and chunk.extrema_kind.size:
                ext.write(chunk.extrema_columns())
            if not reader.pending():
                out.flush()
        writer.close()
        if ext is not None:
            ext.close()
        if builder is None:
            raise DataError(f"{reader.source} has no data rows")
    return AnalysisReport(builder.summary(), (*reader.notes, *stream_notes))


# --------------------------------------------------------------------------- baselines

#: ``analyze --observer``: the paper's time-domain observer, and the two baselines.
OBSERVERS = ("time", "passivity", "spectral")


@dataclass(frozen=True)
class BaselineReport:
    """What a baseline run (``--observer passivity|spectral``) reports.

    Attributes
    ----------
    text : str
        The summary for a terminal.
    notes : tuple of str
        How the data were read.
    result : PassivityResult or SpectralResult
        The whole timeline.
    peak : float or None
        The largest index (spectral) for ``--fail-above``; None for passivity.
    """

    text: str
    notes: tuple[str, ...]
    result: object
    peak: float | None = None

    def exceeds(self, limit: float | None) -> bool:
        """Whether the index ever went above ``limit`` (None: never)."""
        return limit is not None and self.peak is not None and self.peak > limit


def check_baseline_plan(
    observer: str,
    plan: OutputPlan,
    *,
    stream: bool = False,
    fail_above: float | None = None,
    port_columns: bool = False,
) -> None:
    """Refuse what an observer does not produce or use, before any work.

    ``port_columns`` says whether ``--force-column``/``--velocity-column`` were given.

    Raises
    ------
    InputError
        For an unknown observer; port columns without ``--observer passivity``;
        ``--stream``, ``--extrema`` or ``--plot`` with a baseline;
        ``--fail-above`` with the passivity observer (it has no index).
    """
    if observer not in OBSERVERS:
        raise InputError(f"unknown observer {observer!r}; valid: {', '.join(OBSERVERS)}")
    if port_columns and observer != "passivity":
        raise InputError(
            "--force-column and --velocity-column are for --observer passivity; "
            "the other observers watch --signal"
        )
    if observer == "time":
        return
    if observer == "passivity" and fail_above is not None:
        raise InputError(
            "--fail-above compares an index; the passivity observer has none "
            "(it reports energy and damping)"
        )
    for flag, given in (
        ("--stream", stream),
        ("--extrema", plan.extrema is not None),
        ("--plot", plan.plot is not None),
    ):
        if given:
            raise InputError(
                f"{flag} is for the time-domain observer; --observer {observer} "
                f"writes its timeline only (run without {flag})"
            )


def _buffered_stdin(source: str | Path):
    """``"-"`` read once into memory (two columns mean two reads); other sources as they are."""
    if str(source) != "-":
        return source, None
    import io

    from ..readers import readers
    from ..readers.base import STDIN_NAME

    data = sys.stdin.buffer.read()
    if not data:
        raise InputError(f"{STDIN_NAME} is empty; pipe a CSV log in or pass a file name")
    head = data[:4096]
    # as read_signal does for stdin: content decides, and text means CSV
    reader = next((r for r in readers() if r.sniff(head)), None)
    reader = reader or next(r for r in readers() if r.name == "csv")
    return io.BytesIO(data), reader


def read_columns(source: str | Path, request: SignalRequest, columns: dict[str, str]) -> dict:
    """Read several signals of one log, on the same time column, checked to share their times.

    Parameters
    ----------
    source : str or Path
        A log, or ``"-"`` (read once).
    request : SignalRequest
        Time column and cleaning options; its ``signal`` is replaced by each column.
    columns : dict
        Option name (for messages, e.g. ``"--force-column"``) to column name.

    Returns
    -------
    dict
        Option name to :class:`~vibtool.timeseries.Signal`.

    Raises
    ------
    InputError
        If a column is missing (the message names the option and lists the columns).
    DataError
        If the signals do not have the same times (e.g. after ``--nan drop``).
    """
    import dataclasses

    from ..readers import read_signal

    handle, reader = _buffered_stdin(source)
    signals = {}
    for option, name in columns.items():
        req = dataclasses.replace(request, signal=name)
        try:
            if reader is None:
                signals[option] = read_signal(handle, req)
            else:
                handle.seek(0)
                signals[option] = reader.read_signal(handle, req)
        except InputError as exc:
            raise InputError(f"{option}: {exc}") from None
    _check_same_times(signals)
    return signals


def _check_same_times(signals: dict) -> None:
    (first, a), *rest = signals.items()
    for option, b in rest:
        if a.time.shape == b.time.shape and np.array_equal(a.time, b.time):
            continue
        if a.time.shape != b.time.shape:
            detail = f"{a.time.size} and {b.time.size} samples"
        else:
            k = int(np.flatnonzero(a.time != b.time)[0])
            detail = f"sample {k} at t = {float(a.time[k])!r} s and {float(b.time[k])!r} s"
        raise DataError(
            f"the {first} column {a.name!r} and the {option} column {b.name!r} do "
            f"not have the same times ({detail}); they must come from the same "
            f"rows (check --nan, or the topics' time stamps)"
        )


def _write_baseline(columns: dict, plan: OutputPlan, stdout: BinaryIO | None) -> None:
    files = plan.files()
    with atomic_outputs(files, overwrite=plan.overwrite) as temps:
        if "timeline" in temps:
            with open(temps["timeline"], "wb") as out:
                _write_all(out, plan.timeline_format, columns)
    if plan.timeline is None and plan.timeline_format != "table":
        _write_all(stdout or sys.stdout.buffer, plan.timeline_format, columns)


def analyze_passivity(
    source: str | Path,
    request: SignalRequest,
    force: str | None,
    velocity: str | None,
    plan: OutputPlan,
    stdout: BinaryIO | None = None,
    *,
    velocity_floor: float | None = None,
) -> BaselineReport:
    """Read a force and a velocity column, run the passivity observer, write its timeline.

    The timeline has :data:`vibtool.passivity.PASSIVITY_COLUMNS`
    (s, N, m/s, W, J, N s/m). See :mod:`vibtool.passivity` for the formulas.

    Raises
    ------
    InputError
        If ``force`` or ``velocity`` is not given or not in the log.
    """
    from ..baselines.passivity import DEFAULT_VELOCITY_FLOOR, passivity_observer

    if not force or not velocity:
        raise InputError(
            "--observer passivity needs --force-column COL and --velocity-column "
            "COL (the force on the robot and the velocity at the same port); "
            "'vibtool topics LOG' lists the columns"
        )
    signals = read_columns(
        source, request, {"--force-column": force, "--velocity-column": velocity}
    )
    f, v = signals["--force-column"], signals["--velocity-column"]
    result = passivity_observer(
        f.time,
        f.value,
        v.value,
        sample_period=_rate_period(request, f.time_name),
        velocity_floor=DEFAULT_VELOCITY_FLOOR if velocity_floor is None else velocity_floor,
    )
    _write_baseline(result.columns(), plan, stdout)
    notes = tuple(dict.fromkeys(f.notes + v.notes))  # once each, in order
    return BaselineReport(result.to_text(f.name, v.name), notes, result)


def analyze_spectral(
    source: str | Path,
    request: SignalRequest,
    config,
    plan: OutputPlan,
    stdout: BinaryIO | None = None,
) -> BaselineReport:
    """Read one signal, run the frequency-domain observer, write its timeline.

    ``config`` is a :class:`vibtool.spectral.SpectralConfig`. The timeline has
    :data:`vibtool.spectral.SPECTRAL_COLUMNS` (s, signal units, signal units, Hz,
    signal units). See :mod:`vibtool.spectral` for the definition.
    """
    from ..baselines.spectral import spectral_observer
    from ..readers import read_signal

    signal = read_signal(source, request)
    result = spectral_observer(
        signal.time, signal.value, config, sample_period=_rate_period(request, signal.time_name)
    )
    notes = signal.notes
    if len(result) < config.window_samples:
        notes += (
            f"the log has {len(result)} samples, fewer than the FFT window of "
            f"{config.window_samples}: the index is 0 throughout",
        )
    _write_baseline(result.columns(), plan, stdout)
    return BaselineReport(result.to_text(signal.name), notes, result, float(np.max(result.index)))
