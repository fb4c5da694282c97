"""``vibtool topics``: what a log holds (topics, fields, columns), to choose ``--signal``."""

from __future__ import annotations

import click

from .options import format_option, ros_distro_option
from .session import as_json, stdout_is_terminal


@click.command()
@click.argument("log", metavar="FILE")
@format_option(("text", "json"), "Output format [default: text on a terminal, else json].")
@ros_distro_option()
def topics(log: str, fmt: str | None, ros_distro: str | None) -> int:
    """List what a log holds, to choose --signal.

    For bags and MCAP: each topic with its type, message count, time span,
    rate (Hz, as analyze --time-source log reads it), mean rate and jitter,
    and its numeric field paths (arrays with their lengths). For CSV and
    Parquet: columns, types, rows, and the rate, span and start analyze
    reports.

    \b
    Examples:
      vibtool topics run.bag
      vibtool topics rosbag2_folder/ --format json | jq '.topics[].name'
      vibtool topics log.csv
    """
    from ..readers.inventory import format_inventory, inventory

    inv = inventory(log, ros_distro=ros_distro)
    fmt = fmt or ("text" if stdout_is_terminal() else "json")
    click.echo(as_json(inv.to_dict()) if fmt == "json" else format_inventory(inv), nl=False)
    return 0
