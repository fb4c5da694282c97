# Types of the C extension built from vibtool/observer/csrc/pymodule.c (see vibtool/observer/kernel.py).
# buffers are checked at run time (a C-contiguous float64 or int8 array, a bytearray state)
from collections.abc import Sequence
from typing import Any as Buffer

HEADER_BYTES: int

def size(h: int, w: int, /) -> int: ...
def init(
    state: Buffer,
    h: int,
    w: int,
    scale: float,
    saturation: float,
    rise_step: float,
    fall_step: float,
    v_min: float,
    v_max: float,
    eta_min: float,
    min_amplitude: float,
    /,
) -> None: ...
def step(state: Buffer, t: float, y: float, /) -> tuple[float, float, float] | None: ...
def run(
    state: Buffer, t: Buffer, y: Buffer, raw: Buffer, index: Buffer, eta: Buffer, kind: Buffer, /
) -> int: ...
def recent(state: Buffer, t: Buffer, y: Buffer, /) -> int: ...
def header(state: Buffer, /) -> dict[str, int | float]: ...
def windows(
    wide_window: float, narrow_window: float, sample_period: float, /
) -> tuple[int, int] | None: ...
def csv_rows(columns: Sequence[Buffer], /) -> bytes: ...
