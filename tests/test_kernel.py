"""The C kernel is the plain-Python loop, bit for bit: outputs and every word of the state.

:mod:`vibtool.observer.kernel` (the C step, ``csrc/vibtool_observer.c``) against
``kernel_reference.observe_loop`` (the reference it is written from) over
the same chunks, with arbitrary boundaries, single-sample steps and states that
went through pickle, in each reading of the rate limits (``limit_unit``); the state's
checks (``vib_valid``) against corrupted bytes; the C window rounding against :func:`vibtool.observer.windows.window_sizes`. ``tests/reference.py``
holds the kernel to the contract in ``test_agreement.py``.
"""

from __future__ import annotations

import math
import pickle
import struct
import subprocess
import sys
from itertools import repeat

import numpy as np
import pytest
from cli_helpers import REPO
from hypothesis import given, settings
from hypothesis import strategies as st
from kernel_reference import (
    F_BACKSUM,
    F_LASTT,
    F_LASTY,
    F_V,
    I_HAVELAST,
    I_HEAD,
    I_LASTK,
    I_MAXH,
    I_MAXT,
    I_MID,
    I_MINH,
    I_MINT,
    I_N,
    I_TAIL,
    KernelState,
    run_loop,
)
from test_agreement import assert_bits_equal
from test_observer_contract import unit_scenarios

import _vibtool_observer as _observer
from vibtool import ConfigError, StreamingObserver
from vibtool.observer import kernel
from vibtool.observer.offline import kernel_params
from vibtool.observer.windows import window_sizes

INTS = {
    "n": I_N,
    "maxh": I_MAXH,
    "maxt": I_MAXT,
    "minh": I_MINH,
    "mint": I_MINT,
    "head": I_HEAD,
    "mid": I_MID,
    "tail": I_TAIL,
    "lastk": I_LASTK,
    "havelast": I_HAVELAST,
}
FLOATS = {"backsum": F_BACKSUM, "lastt": F_LASTT, "lasty": F_LASTY, "v": F_V}


def assert_same_state(state: bytearray, ref: KernelState) -> None:
    """The C state holds what the Python loop's state holds, word for word."""
    head = kernel.header(state)
    assert {k: head[k] for k in INTS} == {k: int(ref.istate[i]) for k, i in INTS.items()}
    for name, i in FLOATS.items():  # as bits: -0.0 is not 0.0
        assert struct.pack("<d", head[name]) == ref.fstate[i : i + 1].tobytes(), name
    assert bytes(state[kernel.HEADER_BYTES :]) == b"".join(map(interleaved, RINGS, repeat(ref)))


# The C state keeps the loop's arrays side by side (sample t and y, deque entry n and y,
# pair d, suf and first), in this order after its fixed part.
RINGS = (
    ("ring_t", "ring_y"),
    ("maxq", "maxv"),
    ("minq", "minv"),
    ("pair_d", "pair_suf", "pair_first"),
)


def interleaved(names: tuple[str, ...], ref: KernelState) -> bytes:
    arrays = [getattr(ref, name) for name in names]
    table = np.empty(arrays[0].size, dtype=[(name, a.dtype) for name, a in zip(names, arrays)])
    for name, a in zip(names, arrays):
        table[name] = a
    return table.tobytes()


def assert_same_outputs(got, want) -> None:
    for name, g, w in zip(("index_raw", "index", "eta"), got, want, strict=False):
        assert_bits_equal(g, w, name)
    assert np.array_equal(got[3], want[3]) and got[3].dtype == np.int8


@given(s=unit_scenarios(), cuts=st.lists(st.integers(0, 250), max_size=8))
@settings(deadline=None, max_examples=300)
def test_c_kernel_is_the_python_loop_over_any_chunks(s, cuts):
    params = kernel_params(s.config, s.ts)
    state, ref = kernel.new_state(s.h, s.w, params), KernelState(s.h, s.w)
    assert len(state) == kernel.state_bytes(s.h, s.w) == _observer.size(s.h, s.w)
    assert_same_state(state, ref)
    edges = [0, *sorted(c for c in cuts if c <= s.t.size), s.t.size]
    for a, b in zip(edges, edges[1:], strict=False):
        t, y = s.t[a:b], s.y[a:b]
        assert_same_outputs(kernel.run(state, t, y), run_loop(ref, t, y, s.h, s.w, params))
        assert_same_state(state, ref)


@given(s=unit_scenarios(max_n=120), data=st.data())
@settings(deadline=None, max_examples=100)
def test_single_steps_and_pickled_states_are_the_python_loop(s, data):
    """One sample at a time, the state pickled and restored at random points."""
    params = kernel_params(s.config, s.ts)
    obs, ref = StreamingObserver(s.config, s.ts), KernelState(s.h, s.w)
    for i in range(s.t.size):
        if data.draw(st.integers(0, 9), label="pickle here") == 0:
            obs = pickle.loads(pickle.dumps(obs))
        got = obs.update(s.t[i], s.y[i])
        want = run_loop(ref, s.t[i : i + 1], s.y[i : i + 1], s.h, s.w, params)
        assert [struct.pack("<d", v) for v in got] == [a.tobytes() for a in want[:3]]
        assert obs.last_kind == int(want[3][0])
        assert_same_state(obs._state, ref)  # private on purpose: the state is the contract


@given(s=unit_scenarios(max_n=150), cut=st.integers(0, 150))
@settings(deadline=None, max_examples=60)
def test_a_restored_observer_carries_on_as_the_one_that_was_saved(s, cut):
    cut = min(cut, s.t.size)
    whole = StreamingObserver(s.config, s.ts).process(s.t, s.y)
    obs = StreamingObserver(s.config, s.ts)
    first = obs.process(s.t[:cut], s.y[:cut])
    copy = pickle.loads(pickle.dumps(obs))
    assert bytes(copy._state) == bytes(obs._state) and kernel.header(obs._state)["n"] == cut
    rest = copy.process(s.t[cut:], s.y[cut:])
    assert_bits_equal(np.r_[first.index, rest.index], whole.index, "index")
    assert_bits_equal(np.r_[first.eta, rest.eta], whole.eta, "eta")
    assert np.array_equal(np.r_[first.kind, rest.kind], whole.kind)


def test_a_refused_sample_changes_nothing():
    obs = StreamingObserver(window_config(), 0.002)
    obs.process(np.arange(50) * 0.002, np.sin(np.arange(50.0)))
    before = bytes(obs._state)
    for t, y in [(0.05, 1.0), (0.098, 0.0), (math.nan, 0.0), (math.inf, 0.0), (1.0, math.nan)]:
        with pytest.raises(Exception, match="strictly increase|not finite"):
            obs.update(t, y)
        assert bytes(obs._state) == before
    assert kernel.step(obs._state, 1.0, -math.inf) is None
    assert bytes(obs._state) == before


def window_config():
    from vibtool import preset

    return preset("slider")


def test_corrupted_states_are_refused_not_followed():
    """The extension checks a state before using it: no bytes make it index out of its memory."""
    state = kernel.new_state(8, 125, kernel_params(window_config(), 0.002))
    t, y = np.array([0.0]), np.array([1.0])
    out = [np.empty(1), np.empty(1), np.empty(1), np.empty(1, dtype=np.int8)]
    bad = [
        bytearray(len(state)),  # zeros: no layout mark
        state[:-8],  # too short for its windows
        state + bytearray(8),  # too long
    ]
    for word, value in [(1, 10**6), (3, 5), (5, -1), (7, 10**17), (11, 3), (13, 10**18)]:
        copy = bytearray(state)  # header words h, ring_mask, n, maxt, mid, lastk
        copy[8 * word : 8 * word + 8] = struct.pack("<q", value)
        bad.append(copy)
    for b in bad:
        with pytest.raises(ValueError, match="not an observer state"):
            _observer.run(b, t, y, *out)
        with pytest.raises(ValueError, match="not an observer state"):
            _observer.step(b, 0.0, 1.0)
    with pytest.raises(ValueError):  # arrays of the wrong type or length
        _observer.run(state, t.astype(np.float32), y, *out)
    with pytest.raises(ValueError):
        _observer.run(state, np.zeros(2), y, *out)
    assert _observer.run(state, t, y, *out) == 1  # the real one still works


@given(
    wide=st.floats(1e-4, 10.0),
    narrow=st.floats(1e-5, 5.0),
    ts=st.sampled_from([0.002, 0.001, 1 / 3, 0.01, 1e-4, 1.0]),
    m=st.integers(0, 300),
)
def test_c_window_rounding_is_window_sizes(wide, narrow, ts, m):
    """vib_windows (for C callers) rounds as window_sizes does, exact halves included."""
    for wide_s, narrow_s in [(wide, narrow), ((4 * m + 8) * ts, (2 * m + 1) * ts)]:
        try:
            win = window_sizes(wide_s, narrow_s, ts)
        except ConfigError:
            assert _observer.windows(wide_s, narrow_s, ts) is None
        else:
            assert _observer.windows(wide_s, narrow_s, ts) == (win.half_narrow, win.wide)


def test_observing_loads_no_numba():
    code = (
        "import sys, numpy as np; from vibtool import observe, preset; t = np.arange(10**5) / 500;"
        " observe(t, np.sin(t), preset('slider')); print('numba' in sys.modules)"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, check=True
    )
    assert done.stdout.split() == ["False"]
