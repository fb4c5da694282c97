"""What an analysis may write, and which observer may write it: checked before any work."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError, arg, quote
from ..outputs.plan import (
    BAG,
    COLUMNS,
    FIGURE,
    MCAP,
    MCAP_COPY,
    STDOUT,
    TIMELINE,
    Output,
    OutputKind,
    Plan,
    output_for,
    plan_files,
)

__all__ = [
    "SUMMARY",
    "OutputPlan",
    "check_baseline_plan",
    "check_signals",
    "plan_outputs",
]

#: ``analyze --summary``, ``--summary-output``: JSON (.json) or the terminal's table (.txt).
SUMMARY = OutputKind(
    "summary", {".json": "json", ".txt": "table"}, formats=("table", "json"), default="json"
)


@dataclass(frozen=True)
class OutputPlan(Plan):
    """Where an analysis's results go: ``timeline``, ``extrema``, ``plot``, ``merge``, ``summary``."""

    @property
    def timeline_format(self) -> str:
        """The timeline's format (``table``: the summary); ``""`` when none is written."""
        out = self.get("timeline")
        return "" if out is None else out.format

    @property
    def timeline_to_stdout(self) -> bool:
        """Whether timeline rows go to standard output."""
        out = self.get("timeline")
        return out is not None and out.path is None and out.format != "table"

    @property
    def messages(self) -> bool:
        """Whether the timeline, or a merged copy, is written as messages (MCAP, a bag)."""
        return self.timeline_format in (MCAP, BAG) or "merge" in self


def plan_outputs(
    source: str,
    *,
    format: str | None = None,
    output: str | None = None,
    extrema: str | None = None,
    plot: str | None = None,
    overwrite: bool = False,
    stream: bool = False,
    terminal: bool = False,
    merge_into: str | None = None,
    summary: bool = False,
    summary_output: str | None = None,
) -> OutputPlan:
    """Decide and check every output of an analysis before any work is done.

    Parameters
    ----------
    source : str
        The log (``"-"``: standard input); no output may be it.
    format : str, optional
        Timeline format; by default ``output``'s suffix's, a ROS 2 bag for a folder (a
        path ending in ``/``, an existing folder, a name without suffix), and for
        standard output ``table`` (a summary) on a ``terminal``, else ``csv``.
    output, extrema, plot, merge_into, summary_output : str, optional
        The timeline (None or ``"-"``: stdout), extrema, figure, copy of the MCAP
        input with vibtool's channels, and summary (``.json``, ``.txt``) files.
    overwrite, stream, terminal : bool
        Replace existing files; the run is streamed; stdout is a terminal.
    summary : bool
        Print the summary instead of the timeline (``format`` is then its form).

    Raises
    ------
    InputError
        On an existing file (unless ``overwrite``), a missing folder, an output that
        is the input or another output, a suffix of no format, a format that cannot
        go there, or an output the other options exclude.
    """
    summary_out = _summary_output(summary, summary_output, format, terminal)
    if summary:
        format = None  # it was the summary's
    stdout_format = "table" if terminal and output is None else "csv"
    # a merged copy is the output asked for: piped, stdout gets no timeline beside it
    # unless -o - asks (a terminal still sees the summary)
    copy_only = merge_into is not None and output is None and not terminal
    timeline = (
        None
        if (summary and output in (None, STDOUT)) or copy_only
        else output_for(
            "timeline",
            STDOUT if output is None else output,
            TIMELINE,
            argument="output",
            format=format,
            stdout_format=stdout_format,
            terminal=terminal,
        )
    )
    if stream:  # the outputs a stream cannot give: it never holds the whole log
        given = (("summary", summary or None), ("summary_output", summary_output), ("plot", plot))
        whole = [arg(n) for n, value in (*given, ("merge_into", merge_into)) if value is not None]
        if timeline is not None and timeline.format in (MCAP, BAG):
            whole.append(f"{arg('output', timeline.name)} ({_format_name(timeline.format)})")
        if whole:
            raise InputError(f"{whole[0]} needs the whole log; run without {arg('stream', True)}")
    merge = None
    if merge_into is not None:
        _check_mcap_source(source)
        merge = output_for("merge", merge_into, MCAP_COPY, argument="merge_into", dash=False)
    plan = plan_files(
        [
            timeline,
            # files only, as in every command ("-" would be a file's name): standard
            # output holds the timeline, or the summary
            output_for("extrema", extrema, COLUMNS, dash=False) if extrema else None,
            output_for("plot", plot, FIGURE, dash=False) if plot is not None else None,
            merge,
            summary_out,
        ],
        inputs=(source,),
        overwrite=overwrite,
    )
    return OutputPlan(plan.outputs, plan.overwrite)


def _summary_output(
    summary: bool, path: str | None, format: str | None, terminal: bool
) -> Output | None:
    if summary and path is not None:
        raise InputError(
            f"{arg('summary', True)} prints the summary and {arg('summary_output')} writes it "
            f"to a file; give one of them"
        )
    if summary:
        if format is not None and format not in SUMMARY.formats:
            raise InputError(
                f"{arg('summary', True)} prints a table or JSON, not {arg('format', format)}; "
                f"write the timeline to a file with {arg('output', 'FILE')}"
            )
        return output_for(
            "summary",
            STDOUT,
            SUMMARY,
            argument="summary_output",
            format=format,
            stdout_format="table" if terminal else "json",
            terminal=terminal,
        )
    if path is None:
        return None
    return output_for("summary", path, SUMMARY, argument="summary_output", dash=False)


def check_signals(signals: Sequence[str], *, observer: str = "time", stream: bool = False) -> None:
    """Refuse several signals (or a pattern) with ``stream`` or a baseline ``observer``."""
    from ..readers.patterns import is_pattern

    if len(signals) < 2 and not any(is_pattern(s, table=False) for s in signals):
        return
    what = "several signals" if len(signals) > 1 else f"a pattern ({quote(signals[0])})"
    if stream or observer != "time":
        one = arg("stream", True) if stream else arg("observer", observer)
        raise InputError(
            f"{one} follows one signal, and {arg('signal')} names {what}; pass one "
            f"{arg('signal')}, or drop {one}"
        )


def _format_name(fmt: str) -> str:
    return "a ROS 2 bag" if fmt == BAG else fmt.upper()


def _check_mcap_source(source: str) -> None:
    """Refuse an input ``--merge-into`` cannot copy: stdin, a folder, a file that is no MCAP."""
    from ..readers.messages.mcap import MAGIC

    path, why = Path(source), None
    if source == STDOUT:
        why = "standard input is not one; pass the .mcap file"
    elif path.is_dir():
        mcaps = ", ".join(sorted(p.name for p in path.glob("*.mcap")))
        hint = f" ({mcaps})" if mcaps else ""
        why = f"{quote(source)} is a folder; pass its .mcap file{hint}"
    elif path.is_file():
        try:
            with path.open("rb") as handle:
                head = handle.read(len(MAGIC))
        except OSError as exc:
            raise InputError(f"cannot read {quote(source)}: {exc.strerror}") from None
        if head != MAGIC:
            why = f"{quote(source)} is not one (it does not start with the MCAP magic bytes)"
    if why is not None:
        raise InputError(f"{arg('merge_into')} copies an MCAP input and adds to it; {why}")


def check_baseline_plan(
    observer: str,
    plan: OutputPlan,
    *,
    stream: bool = False,
    fail_above: float | None = None,
    port_columns: bool = False,
) -> None:
    """Refuse (InputError) what ``observer`` (``time``, ``passivity`` or ``spectral``) does not
    produce or use, before any work."""
    if port_columns and observer != "passivity":
        raise InputError(
            f"{arg('force_column')} and {arg('velocity_column')} are for "
            f"{arg('observer', 'passivity')}; the other observers watch {arg('signal')}"
        )
    if observer == "time":
        return
    if observer == "passivity" and fail_above is not None:
        raise InputError(
            f"{arg('fail_above')} compares an index; the passivity observer has none "
            "(it reports energy and damping)"
        )
    if plan.timeline_format in (MCAP, BAG):
        raise InputError(
            f"{_format_name(plan.timeline_format)} output is for the time-domain observer; "
            f"{arg('observer', observer)} writes its timeline as csv, json or parquet"
        )
    for name, given in (
        ("stream", stream),
        ("extrema", "extrema" in plan),
        ("plot", "plot" in plan),
        ("merge_into", "merge" in plan),
        ("summary", "summary" in plan),
    ):
        if given:
            raise InputError(
                f"{arg(name)} is for the time-domain observer; {arg('observer', observer)} "
                f"writes its timeline only (run without {arg(name)})"
            )
