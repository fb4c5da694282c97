"""The C CSV formatter (``csv_rows``, Schubfach digits) writes ``float.__repr__``'s text.

Held to Python's own ``repr`` (David Gay's dtoa, an independent implementation)
on every class of double: each binary exponent with its edge significands
(powers of two, whose rounding interval is lopsided), subnormals, short
decimals and their neighbours, integers, ±0, infinities and NaN payloads; and
every text reads back as the same bits.
"""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vibtool.outputs.writers import open_writer, write_columns

csv_rows = pytest.importorskip("_vibtool_observer").csv_rows


def _repr_rows(*columns: np.ndarray) -> bytes:
    return "".join(
        ",".join(map(repr, row)) + "\n" for row in zip(*(c.tolist() for c in columns))
    ).encode()


def _from_bits(bits: np.ndarray) -> np.ndarray:
    return np.asarray(bits, dtype=np.uint64).view(np.float64)


def test_every_binary_exponent_and_edge_significand() -> None:
    exponents = np.arange(2048, dtype=np.uint64) << np.uint64(52)
    significands = np.array(
        [0, 1, 2, 3, 5, 1 << 51, (1 << 52) - 2, (1 << 52) - 1, 0x5555555555555, 12345678901234],
        dtype=np.uint64,
    )
    bits = (exponents[:, None] | significands[None, :]).ravel()
    values = np.concatenate([_from_bits(bits), -_from_bits(bits)])
    assert csv_rows([values]) == _repr_rows(values)


def test_subnormals_and_short_decimals_and_their_neighbours() -> None:
    rng = np.random.default_rng(19)
    tiny = _from_bits(np.arange(1, 20_000, dtype=np.uint64))
    decimals = np.array(
        [
            float(f"{m}e{e}")
            for m, e in zip(rng.integers(1, 10**9, 20_000), rng.integers(-330, 310, 20_000))
        ]
    )
    for values in (tiny, decimals, np.nextafter(decimals, np.inf), np.nextafter(decimals, 0)):
        assert csv_rows([values]) == _repr_rows(values)


def test_integers_and_steps() -> None:
    rng = np.random.default_rng(20)
    ints = np.concatenate([np.arange(-5000, 5000), rng.integers(0, 2**63, 5000)]).astype(float)
    steps = np.arange(20_000) * 0.002
    assert csv_rows([ints[:10_000], steps[:10_000]]) == _repr_rows(ints[:10_000], steps[:10_000])


@settings(max_examples=400, deadline=None)
@given(st.lists(st.integers(0, 2**64 - 1), min_size=1, max_size=60))
def test_any_bits_are_repr_and_read_back(bits: list[int]) -> None:
    values = _from_bits(np.array(bits, dtype=np.uint64))
    text = csv_rows([values])
    assert text == _repr_rows(values)
    back = np.array([float(t) for t in text.decode().split()])
    finite = ~np.isnan(values)
    assert np.array_equal(back[finite].view(np.uint64), values[finite].view(np.uint64))
    assert np.isnan(back[~finite]).all()


@settings(max_examples=100, deadline=None)
@given(
    st.lists(st.floats(width=64), min_size=1, max_size=300),
    st.integers(1, 7),
)
def test_stream_chunks_write_the_whole_run_s_bytes(values: list[float], chunk: int) -> None:
    """``--stream`` writes row blocks with the same formatter: the bytes of one write."""
    columns = {"t": np.arange(len(values)) * 0.002, "v": np.array(values)}
    whole = io.BytesIO()
    write_columns(whole, "csv", columns)
    chunked = io.BytesIO()
    writer = open_writer("csv", chunked, list(columns))
    for start in range(0, len(values), chunk):
        writer.write({k: c[start : start + chunk] for k, c in columns.items()})
    writer.close()
    assert chunked.getvalue() == whole.getvalue() == b"t,v\n" + _repr_rows(*columns.values())
