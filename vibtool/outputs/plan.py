"""One planner for the outputs of every command: check all of them before any work, then
write all of them together.

A command describes each output it may write with :func:`output_for`: its
*role* (the word messages use: ``"timeline"``, ``"plot"``, ``"tuning"``), where
it goes (a path, or None or ``"-"`` for standard output) and its :class:`OutputKind`
(formats by suffix, which of them are binary, which are only for a terminal).
:func:`output_for` decides the format and refuses a format that cannot go where
it is asked to; :func:`plan_files` then checks the outputs together and
returns a :class:`Plan` (each output is checked as it is taken, so a generator
of :func:`output_for` calls checks each file just after its format). Only then
does the command do its work, and :meth:`Plan.write` (or :meth:`Plan.writing`,
for outputs written while the work goes on) writes every file atomically: all
of them appear, or (on any error) none does. What goes to standard output
(:meth:`Plan.stdout`) the command writes itself, after the files.

The checks, each before any work:

* the format: an explicit ``format``, else the file's suffix (a suffix the
  kind does not know is an error naming the ones it does), else, for a kind
  that writes a folder (a ROS 2 bag), a path ending in ``/``, an existing folder
  or a name without suffix is that folder; with ``match_suffix`` an explicit
  format must agree with a known suffix; standard output takes the kind's
  default;
* a format only for a terminal (``table``) is not written to a file; a binary
  format (``parquet``) is not written to standard output when it is a terminal;
  a format only for files (``mcap``, a bag) is never written to standard output;
* a file that exists (unless ``overwrite``), a folder that does not, a path
  that is a folder, an output that is an input or another output, two outputs
  both to standard output; a bag folder that exists (unless ``overwrite``, and
  only a bag's folder is ever replaced).

Example: ``simulate`` with a timeline and a figure (``tune`` and ``compare``
work the same way with their own kinds)::

    from vibtool.outputs.plan import FIGURE, OutputKind, output_for, plan_files
    from vibtool.outputs.writers import write_columns

    TIMELINE = OutputKind("timeline", {".csv": "csv", ".parquet": "parquet"},
                          binary=("parquet",))
    plan = plan_files(
        [output_for("timeline", "run.parquet", TIMELINE, argument="output"),
         output_for("plot", "run.png", FIGURE)],
        overwrite=False,
    )                                   # raises InputError before any work
    run = simulate_run(...)             # the work
    plan.write({
        "timeline": lambda path: write_columns(path, plan["timeline"].format, run.columns()),
        "plot": lambda path: run.plot().savefig(path, format=plan["plot"].format),
    })                                  # both files, or neither

    # tune: a .toml/.json tuning whose explicit format must match its suffix: TUNING
    # compare: a report to a file or stdout, in the format asked for: REPORT
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError, arg, quote
from .files import atomic_outputs, check_output_folder, check_output_path, format_by_suffix
from .plotting import PLOT_FORMATS
from .writers import FORMATS, SUFFIX_FORMATS

__all__ = [
    "BAG",
    "COLUMNS",
    "FIGURE",
    "MCAP",
    "MCAP_COPY",
    "REPORT",
    "STDOUT",
    "TIMELINE",
    "TUNING",
    "Output",
    "OutputKind",
    "Plan",
    "output_for",
    "plan_files",
]

#: The path that means standard output.
STDOUT = "-"
#: The format of an MCAP file.
MCAP = "mcap"
#: The format of a ROS 2 bag (a folder with mcap storage).
BAG = "rosbag2"


@dataclass(frozen=True)
class OutputKind:
    """A sort of output file: its formats and where each may go.

    Attributes
    ----------
    name : str
        What the files are, for messages (``"figure"``: "not a figure format").
    suffixes : mapping of str to str
        Format by lower-case suffix with the dot, e.g. ``{".png": "png"}``.
    formats : tuple of str
        Every format an explicit ``format`` may ask for; by default the
        suffixes' formats, in order.
    default : str or None
        The format of standard output when none is asked for. (A file whose
        suffix is not in ``suffixes`` is an error, whatever the default.)
    terminal_only : tuple of str
        Formats for a person at a terminal, never written to a file.
    binary : tuple of str
        Formats that are bytes, never written to standard output on a terminal.
    match_suffix : bool
        An explicit format must be the format of a known suffix (for files that
        are read back by their suffix, as configs are).
    file_only : tuple of str
        Formats that need a file (or folder), never standard output.
    folder : str or None
        The format written as a folder, chosen for a path ending in ``/``, an
        existing folder or a name without suffix; None: outputs are files.
    """

    name: str
    suffixes: Mapping[str, str]
    formats: tuple[str, ...] = ()
    default: str | None = None
    terminal_only: tuple[str, ...] = ()
    binary: tuple[str, ...] = ()
    match_suffix: bool = False
    file_only: tuple[str, ...] = ()
    folder: str | None = None

    def __post_init__(self) -> None:
        if not self.formats:
            object.__setattr__(self, "formats", tuple(dict.fromkeys(self.suffixes.values())))

    def file_formats(self) -> tuple[str, ...]:
        """The formats that may be written to a file."""
        return tuple(f for f in self.formats if f not in self.terminal_only)


#: Columns (timelines, extrema): csv, json, parquet; ``table`` for a terminal only.
COLUMNS = OutputKind(
    "columns",
    SUFFIX_FORMATS,
    formats=FORMATS,
    default="csv",
    terminal_only=("table",),
    binary=("parquet",),
)
#: Figures: png, pdf or svg by suffix.
FIGURE = OutputKind("figure", PLOT_FORMATS)
#: Tunings (observer configs): toml or json by suffix (toml on standard output); read back
#: by suffix.
TUNING = OutputKind("tuning", {".toml": "toml", ".json": "json"}, default="toml", match_suffix=True)
#: Reports: a table (.txt) or JSON (.json), or as asked (json by default on standard output).
REPORT = OutputKind(
    "report", {".json": "json", ".txt": "table"}, formats=("table", "json"), default="json"
)
#: ``analyze``'s timeline: the columns' formats, MCAP (.mcap) and a ROS 2 bag (a folder).
TIMELINE = OutputKind(
    "timeline",
    {**SUFFIX_FORMATS, ".mcap": MCAP},
    formats=(*FORMATS, MCAP, BAG),
    default="csv",
    terminal_only=("table",),
    binary=("parquet",),
    file_only=(MCAP, BAG),
    folder=BAG,
)
#: A copy of an MCAP file with vibtool's channels added (``.mcap``).
MCAP_COPY = OutputKind("MCAP", {".mcap": MCAP}, file_only=(MCAP,))


@dataclass(frozen=True)
class Output:
    """One output of a command, its format decided.

    Attributes
    ----------
    role : str
        What it is (``"timeline"``, ``"plot"``): its key in a :class:`Plan` and
        its name in messages.
    path : Path or None
        The file; None for standard output.
    format : str
        The format to write it in.
    name : str
        The path as it was given (``./run.csv``, where :attr:`path` reads
        ``run.csv``), for messages; ``"-"`` for standard output.
    folder : bool
        The output is a folder (a ROS 2 bag), not a file.
    """

    role: str
    path: Path | None
    format: str
    name: str = ""
    folder: bool = False

    def __post_init__(self) -> None:
        if not self.name:
            object.__setattr__(self, "name", STDOUT if self.path is None else str(self.path))

    @property
    def to_stdout(self) -> bool:
        """Whether it goes to standard output."""
        return self.path is None


def _either(names: Sequence[str]) -> str:
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} or {names[-1]}"


def output_for(
    role: str,
    path: str | Path | None,
    kind: OutputKind,
    *,
    argument: str | None = None,
    format: str | None = None,
    stdout_format: str | None = None,
    terminal: bool = False,
    dash: bool = True,
    format_argument: str = "format",
) -> Output:
    """Decide the format of one output and check that it can go where it is asked to.

    Parameters
    ----------
    role : str
        What the output is, for messages and as its key in the plan.
    path : str or Path or None
        The file; None, or :data:`STDOUT` (``"-"``) unless ``dash`` is false, for
        standard output.
    kind : OutputKind
        Its formats.
    argument : str, optional
        The argument that names the file, for messages (default: ``role``).
    format : str, optional
        The format asked for; by default from the suffix (a file) or
        ``stdout_format`` (standard output), else ``kind.default``.
    stdout_format : str, optional
        The format for standard output when none is asked for.
    terminal : bool
        Whether standard output is a terminal.
    dash : bool
        Whether ``"-"`` means standard output; false: it is a file of that name.
    format_argument : str
        The argument that names the format, for messages.

    Returns
    -------
    Output
        The output with its format.

    Raises
    ------
    InputError
        For a format the kind does not have, a suffix the kind does not know (no
        format given), a format that contradicts the suffix (``match_suffix``), a
        folder (``DIR/``) for a file format, a terminal-only format to a file, a
        binary format to a terminal, or a file-only format to standard output.
    """
    if format is not None and format not in kind.formats:
        raise InputError(f"unknown {role} format {format!r}; valid: {', '.join(kind.formats)}")
    if path is None or (dash and str(path) == STDOUT):
        return _to_stdout(role, kind, format or stdout_format or kind.default, argument, terminal)
    text = str(path)
    slash = text.endswith(("/", os.sep))
    try:
        names_folder = slash or Path(path).is_dir() or not Path(path).suffix
    except OSError as exc:  # a name the file system refuses, e.g. too long
        raise InputError(f"the {role} file {quote(text)}: {exc.strerror or exc}") from exc
    by_suffix = kind.suffixes.get(Path(path).suffix.lower())
    if format is not None:
        if kind.match_suffix and by_suffix is not None and by_suffix != format:
            raise InputError(
                f"{arg(format_argument, format)} does not match the suffix of {quote(text)}; "
                f"name the file .{format} or drop {arg(format_argument)}"
            )
        if slash and format != kind.folder:
            raise InputError(
                f"{quote(text)} names a folder, and {arg(format_argument, format)} is written "
                f"to a file: name a file, or drop the final /"
            )
        fmt = format
    elif by_suffix is not None:
        fmt = by_suffix
    elif kind.folder is not None and names_folder:
        fmt = kind.folder
    else:
        also = "" if kind.folder is None else f", or a folder ({Path(path).stem}/) for a ROS 2 bag"
        fmt = format_by_suffix(path, kind.suffixes, role, kind.name, also=also)
    if fmt in kind.terminal_only:
        raise InputError(
            f"{arg(format_argument, fmt)} is for the terminal; write {_either(kind.file_formats())}"
        )
    return Output(role, Path(path), fmt, text, folder=fmt == kind.folder)


def _to_stdout(
    role: str, kind: OutputKind, fmt: str | None, argument: str | None, terminal: bool
) -> Output:
    """The output to standard output in ``fmt``, if it may go there."""
    if fmt is None:
        raise ValueError(f"no format for the {role} on standard output")
    suffix = next((s for s, f in kind.suffixes.items() if f == fmt), "")
    if fmt in kind.file_only:
        where = "FOLDER/" if fmt == kind.folder else "FILE" + suffix
        raise InputError(
            f"{'a ROS 2 bag' if fmt == BAG else fmt.upper()} is written to a "
            f"{'folder' if fmt == kind.folder else 'file'}, not to standard output: "
            f"give {arg(argument or role, where)}"
        )
    if fmt in kind.binary and terminal:
        raise InputError(
            f"{fmt.capitalize()} is binary: write it with "
            f"{arg(argument or role, 'FILE' + suffix)} or a pipe"
        )
    return Output(role, None, fmt)


@dataclass(frozen=True)
class Plan:
    """The checked outputs of a command; writes its files all together.

    Attributes
    ----------
    outputs : tuple of Output
        In the order they were planned (and are checked and written).
    overwrite : bool
        Replace existing files.
    """

    outputs: tuple[Output, ...]
    overwrite: bool = False

    def __post_init__(self) -> None:
        roles = [out.role for out in self.outputs]
        if len(set(roles)) != len(roles):
            raise ValueError(f"two outputs have the same role: {roles}")

    def __getitem__(self, role: str) -> Output:
        out = self.get(role)
        if out is None:
            raise KeyError(role)
        return out

    def __contains__(self, role: object) -> bool:
        return self.get(str(role)) is not None

    def get(self, role: str) -> Output | None:
        """The output of ``role``, or None if it was not asked for."""
        return next((out for out in self.outputs if out.role == role), None)

    def files(self) -> dict[str, Path]:
        """The file outputs' paths by role, in order."""
        return {out.role: out.path for out in self.outputs if out.path is not None}

    def stdout(self) -> Output | None:
        """The output that goes to standard output, if any."""
        return next((out for out in self.outputs if out.path is None), None)

    @contextlib.contextmanager
    def writing(self) -> Iterator[dict[str, Path]]:
        """Temporary paths by role for the files; all moved into place together on success.

        For outputs written while the work goes on (a stream); on any exception
        no file appears and no temporary file is left. A folder output's temporary
        path does not exist yet: its writer creates the folder.
        """
        folders = [out.role for out in self.outputs if out.folder]
        with atomic_outputs(self.files(), overwrite=self.overwrite, folders=folders) as temps:
            yield temps

    def write(self, writers: Mapping[str, Callable[[Path], object]]) -> list[Path]:
        """Write every file, each by ``writers[role](temporary_path)``, all or nothing.

        Parameters
        ----------
        writers : mapping of str to callable
            For each file's role, a function that writes the file at the path given
            (a temporary file beside the target). Writers of roles the plan has no
            file for are not called (so one mapping serves every plan of a command).

        Raises
        ------
        ValueError
            If a file of the plan has no writer.

        Returns
        -------
        list of Path
            The files written, in order.
        """
        files = self.files()
        missing = [role for role in files if role not in writers]
        if missing:
            raise ValueError(f"no writer for the {', '.join(missing)} file(s)")
        with self.writing() as temps:
            for role, temp in temps.items():
                writers[role](temp)
        return list(files.values())


def plan_files(
    outputs: Iterable[Output | None],
    *,
    inputs: Iterable[str | Path] = (),
    overwrite: bool = False,
    clash: Callable[[Output, Output], str] | None = None,
) -> Plan:
    """Check the outputs of a command together, before any work.

    Parameters
    ----------
    outputs : iterable of Output or None
        From :func:`output_for`; None (an output not asked for) is skipped. Each
        is checked as it is taken (with a generator, before the next is decided).
    inputs : iterable of str or Path
        The command's input files (``"-"``, standard input, is none).
    overwrite : bool
        Replace existing files.
    clash : callable, optional
        The message when two outputs are one file, from the earlier and the later
        output; by default it names their roles and the file.

    Returns
    -------
    Plan
        The outputs, checked, ready to be written.

    Raises
    ------
    InputError
        On an existing file (unless ``overwrite``), a path that is a folder, a
        missing folder, an output that is an input or another output, or two
        outputs to standard output.
    """
    sources = {Path(p).resolve() for p in inputs if str(p) != STDOUT}
    planned: list[Output] = []
    seen: dict[Path, Output] = {}
    for out in outputs:
        if out is None:
            continue
        if out.path is None:
            first = next((o for o in planned if o.path is None), None)
            if first is not None:
                raise InputError(
                    f"the {first.role} and {out.role} both go to standard output; "
                    f"write one of them to a file"
                )
            planned.append(out)
            continue
        resolved = out.path.resolve()
        if resolved in sources:  # first: --force must not make the input an output
            raise InputError(
                f"the {out.role} file {str(out.path)!r} is the input; choose another path"
            )
        (check_output_folder if out.folder else check_output_path)(out.path, overwrite=overwrite)
        if resolved in seen:
            earlier = seen[resolved]
            raise InputError(
                clash(earlier, out)
                if clash is not None
                else f"the {out.role} and {earlier.role} files are both {str(out.path)!r}"
            )
        seen[resolved] = out
        planned.append(out)
    return Plan(tuple(planned), overwrite)
