"""One planner for the outputs of every command: each decided by :func:`output_for`, all
checked together by :func:`plan_files` before any work, and written together by
:meth:`Plan.write` (atomically: every file appears, or none does)."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError, arg, quote
from .files import atomic_outputs, check_output, format_by_suffix
from .plotting import PLOT_FORMATS
from .writers import FORMATS, SUFFIX_FORMATS

#: The path that means standard output.
STDOUT = "-"
#: The format of an MCAP file.
MCAP = "mcap"
#: The format of a ROS 2 bag (a folder with mcap storage).
BAG = "rosbag2"


@dataclass(frozen=True)
class OutputKind:
    """A sort of output: ``name`` (for messages), the formats by lower-case suffix, all it may
    be (by default the suffixes'), standard output's ``default``. ``terminal_only`` formats
    never go to a file, ``binary`` ones never to a terminal, ``file_only`` ones never to
    stdout; ``match_suffix``: a format agrees with a known suffix; ``folder``: written as one."""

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


#: Columns (timelines, extrema).
COLUMNS = OutputKind(
    "columns",
    SUFFIX_FORMATS,
    formats=FORMATS,
    default="csv",
    terminal_only=("table",),
    binary=("parquet",),
)
FIGURE = OutputKind("figure", PLOT_FORMATS)
#: Tunings (observer configs), read back by suffix.
TUNING = OutputKind("tuning", {".toml": "toml", ".json": "json"}, default="toml", match_suffix=True)
REPORT = OutputKind(
    "report", {".json": "json", ".txt": "table"}, formats=("table", "json"), default="json"
)
#: ``analyze``'s timeline: the columns' formats, MCAP and a ROS 2 bag (a folder).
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
    """One output, its format decided; ``path`` None: standard output; ``name`` as given."""

    role: str
    path: Path | None
    format: str
    name: str = STDOUT
    folder: bool = False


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
    """Decide the format of one output (by default the suffix's; on standard output, which
    ``path`` None or, while ``dash``, ``"-"`` is: ``stdout_format`` or the kind's default);
    InputError if the kind cannot write it there. ``argument``, ``format_argument``: flags."""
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
        files = [f for f in kind.formats if f not in kind.terminal_only]
        raise InputError(
            f"{arg(format_argument, fmt)} is for the terminal; write "
            f"{', '.join(files[:-1])} or {files[-1]}"
        )
    return Output(role, Path(path), fmt, text, folder=fmt == kind.folder)


def _to_stdout(
    role: str, kind: OutputKind, fmt: str | None, argument: str | None, terminal: bool
) -> Output:
    assert fmt is not None, f"no format for the {role} on standard output"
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
    """The checked outputs of a command, in order; writes its files all together."""

    outputs: tuple[Output, ...]
    overwrite: bool = False

    def __getitem__(self, role: str) -> Output:
        out = self.get(role)
        if out is None:
            raise KeyError(role)
        return out

    def __contains__(self, role: object) -> bool:
        return self.get(str(role)) is not None

    def get(self, role: str) -> Output | None:
        return next((out for out in self.outputs if out.role == role), None)

    def files(self) -> dict[str, Path]:
        return {out.role: out.path for out in self.outputs if out.path is not None}

    @contextlib.contextmanager
    def writing(self) -> Iterator[dict[str, Path]]:
        """Temporary paths by role, all moved into place on success (a folder's, its writer makes)."""
        folders = [out.role for out in self.outputs if out.folder]
        with atomic_outputs(self.files(), overwrite=self.overwrite, folders=folders) as temps:
            yield temps

    def write(self, writers: Mapping[str, Callable[[Path], object]]) -> list[Path]:
        """Write every file by ``writers[role](temporary_path)``, all or nothing; return them."""
        with self.writing() as temps:
            for role, temp in temps.items():
                writers[role](temp)
        return list(self.files().values())


def plan_files(
    outputs: Iterable[Output | None],
    *,
    inputs: Iterable[str | Path] = (),
    overwrite: bool = False,
    clash: Callable[[Output, Output], str] | None = None,
) -> Plan:
    """Check the outputs of a command together before any work, each as it is taken (None
    skipped); ``clash`` makes the message when two outputs are one file."""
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
        check_output(out.path, overwrite=overwrite, folder=out.folder)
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
