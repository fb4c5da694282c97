"""Reading a config file: untrusted text, with a size limit, into a plain table.

:func:`read_config_file` reads a TOML file (or JSON, by suffix), checks only
that it is a table, and names the file in every error;
:mod:`vibtool.observer.config` builds an
:class:`~vibtool.observer.config.ObserverConfig` from that table, and
:mod:`vibtool.survey.configs` a config per signal.
"""

from __future__ import annotations

import json
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..errors import ConfigError, quote

__all__ = ["CONFIG_FILE_LIMIT", "PATH_LIMIT", "described", "read_config_file"]


def described(value: object) -> str:
    """What a value that should have been a number is, for a message: ``the string '0.25'``.

    Parameters
    ----------
    value : object
        A value from a file or a caller.

    Returns
    -------
    str
        Its kind as a TOML or JSON file would call it, and the value quoted short.
    """
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, str):
        return f"the string {quote(value)}"
    if isinstance(value, Mapping):
        return f"a table ({len(value)} key(s))"
    if isinstance(value, list | tuple):
        return f"an array ({len(value)} item(s))"
    return f"{type(value).__name__} {quote(value)}"


#: Characters of a config file's path a message shows (its name is at the end: more than
#: :data:`~vibtool.errors.QUOTE_LIMIT`).
PATH_LIMIT = 160
#: Largest config file read, in bytes: a tuning is under 2 KB, so a larger file is not one.
CONFIG_FILE_LIMIT = 2**20


def _read_text(path: Path, shown: str) -> str:
    """The file's text: at most :data:`CONFIG_FILE_LIMIT` bytes of UTF-8 (a BOM is dropped)."""
    try:
        with path.open("rb") as file:
            raw = file.read(CONFIG_FILE_LIMIT + 1)
    except FileNotFoundError:
        raise ConfigError(f"config file {shown} does not exist") from None
    except OSError as exc:
        raise ConfigError(f"cannot read config file {shown}: {exc.strerror or exc}") from exc
    if len(raw) > CONFIG_FILE_LIMIT:
        raise ConfigError(
            f"config file {shown} is larger than {CONFIG_FILE_LIMIT // 1024} KiB, so it is not "
            "a parameter file (a tuning 'vibtool tune' writes is under 2 KB)"
        )
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"config file {shown} is not UTF-8 text (byte {exc.start} is "
            f"{raw[exc.start : exc.start + 1]!r}): a parameter file is TOML, or JSON by "
            "its .json suffix, as 'vibtool tune' writes"
        ) from exc


def read_config_file(path: str | Path) -> tuple[dict[str, Any], str]:
    """The top-level table of a config file, unchecked, and the file as messages show it.

    Parameters
    ----------
    path : str or Path
        The file; ``.json`` is read as JSON, anything else as TOML.

    Returns
    -------
    tuple of (dict, str)
        The parsed table, and ``'path'`` quoted for messages.

    Raises
    ------
    ConfigError
        As :func:`load_config` (but for the keys and values).
    """
    path = Path(path)
    shown = quote(str(path), PATH_LIMIT)
    text = _read_text(path, shown)
    kind = "JSON" if path.suffix.lower() == ".json" else "TOML"
    try:
        data = json.loads(text) if kind == "JSON" else tomllib.loads(text)
    except RecursionError as exc:
        raise ConfigError(f"config file {shown} nests too deeply to be a parameter file") from exc
    except ValueError as exc:  # the decode errors, and integers of over 4300 digits
        reason = str(exc).split(";")[0]
        if len(reason) > 160:
            reason = reason[:159] + "…"
        raise ConfigError(f"config file {shown} is not valid {kind}: {reason}") from exc
    if not isinstance(data, dict):
        raise ConfigError(
            f"config file {shown} must hold a table of parameters (key = value), not "
            f"{described(data)}"
        )
    return data, shown
