"""The text and table readers' registry entries: what each format can do besides reading a signal."""

from __future__ import annotations

from collections.abc import Sequence
from contextlib import AbstractContextManager
from pathlib import Path
from typing import BinaryIO

from ..errors import InputError, arg
from ..series.request import Signal, SignalRequest
from .base import BaseReader, SignalStream, read_bytes, source_name, stream_from
from .outcome import SignalOutcome
from .tabular.csv import CsvReader, CsvStream
from .tabular.parquet import ParquetReader
from .tabular.ros2_csv import Ros2CsvStream, read_ros2_csv, ros2_csv_outcomes

__all__ = ["CsvFormat", "ParquetFormat", "Ros2CsvFormat"]


class CsvFormat(CsvReader):
    """Delimited text: read, listed, streamed; the reader of input no other recognises."""

    kind = "CSV"
    fallback = True

    def open_stream(
        self, source: Path | BinaryIO, request: SignalRequest, *, label: str
    ) -> AbstractContextManager[SignalStream]:
        """Chunks of the signal as rows arrive (see :class:`~vibtool.readers.tabular.csv.CsvStream`)."""
        return stream_from(CsvStream, source, request, label=label)


class ParquetFormat(ParquetReader):
    """Parquet: read and listed as a table; not streamed (its index is at its end)."""

    kind = "Parquet"

    def open_stream(
        self, source: Path | BinaryIO, request: SignalRequest, *, label: str
    ) -> AbstractContextManager[SignalStream]:
        """Always raises: a stream reads CSV."""
        raise InputError(
            f"{label} is Parquet; {arg('stream', True)} reads CSV: run without {arg('stream', True)}"
        )


class Ros2CsvFormat(BaseReader):
    """``ros2 topic echo --csv`` output (see :mod:`~vibtool.readers.tabular.ros2_csv`)."""

    name = "ros2_csv"
    kind = "ros2 topic echo --csv output"
    variant_of = "csv"

    def wants(self, request: SignalRequest) -> bool:
        """True when the request names the message type (``ros2_csv``)."""
        return request.ros2_csv is not None

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """Read the field ``request.signal``."""
        return read_ros2_csv(read_bytes(source), request, source=source_name(source))

    def read_signal_outcomes(
        self, source: Path | BinaryIO, requests: Sequence[SignalRequest]
    ) -> list[SignalOutcome]:
        """Several fields, the input read once."""
        return (
            ros2_csv_outcomes(read_bytes(source), requests, source_name(source)) if requests else []
        )

    def open_stream(
        self, source: Path | BinaryIO, request: SignalRequest, *, label: str
    ) -> AbstractContextManager[SignalStream]:
        """Chunks of the field as lines arrive."""
        return stream_from(Ros2CsvStream, source, request, label=label)
