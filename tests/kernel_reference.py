"""The observer loop in plain Python: the reference the C kernel is held to, bit for bit.

:func:`observe_loop` is what ``vibtool/observer/csrc/vibtool_observer.c`` does, written to be read, with
the same IEEE double operations in the same order; the tests run both over the same
samples and compare every output and every word of the state. The algorithm is in
docs/observer.md ("How it computes"). Two points it relies on:

* deadband: a pair with ``|dy| < min_amp`` has the term ``0.0`` but is still queued and
  its second extremum still becomes the previous one, so only that pair's contribution
  goes; with ``min_amp = 0`` the test is never true (the paper's observer bit for bit);
* the queue's sum is kept with two stacks (suffix sums in front, a running sum behind):
  only non-negative terms are added and nothing is subtracted, so it does not drift.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["KernelState", "observe_loop", "run_loop"]

# Layout of the integer state vector.
I_N, I_MAXH, I_MAXT, I_MINH, I_MINT, I_HEAD, I_MID, I_TAIL, I_LASTK, I_HAVELAST = range(10)
N_ISTATE = 10
# Layout of the float state vector.
F_BACKSUM, F_LASTT, F_LASTY, F_V = range(4)
N_FSTATE = 4


def observe_loop(
    t,
    y,
    h,
    w,
    scale,
    saturation,
    rise_step,
    fall_step,
    v_min,
    v_max,
    eta_min,
    min_amp,
    relative,
    istate,
    fstate,
    ring_t,
    ring_y,
    maxq,
    maxv,
    minq,
    minv,
    pair_d,
    pair_suf,
    pair_first,
    out_raw,
    out_index,
    out_eta,
    out_kind,
):
    """Advance over ``t, y``: fill ``out_*``, update the state arrays in place.

    ``out_kind[i]`` is the kind of sample ``n_i - h``. The arrays are numpy arrays or
    memoryviews of them (which interpreted code reads fastest); ``relative`` is 0 or 1.
    """
    j = 2 * h + 1
    rmask = len(ring_t) - 1  # capacities are powers of two: masks, not modulo
    pmask = len(pair_d) - 1
    n = istate[I_N]
    maxh = istate[I_MAXH]
    maxt = istate[I_MAXT]
    minh = istate[I_MINH]
    mint = istate[I_MINT]
    head = istate[I_HEAD]
    mid = istate[I_MID]
    tail = istate[I_TAIL]
    lastk = istate[I_LASTK]
    havelast = istate[I_HAVELAST]
    backsum = fstate[F_BACKSUM]
    lastt = fstate[F_LASTT]
    lasty = fstate[F_LASTY]
    v = fstate[F_V]
    for i in range(len(t)):
        tn = t[i]
        yn = y[i]
        slot = n & rmask
        ring_t[slot] = tn
        ring_y[slot] = yn
        # sliding max / min of y[n-2h .. n]
        while maxt > maxh and maxv[(maxt - 1) & rmask] < yn:
            maxt -= 1
        maxq[maxt & rmask] = n
        maxv[maxt & rmask] = yn
        maxt += 1
        if maxq[maxh & rmask] <= n - j:
            maxh += 1
        while mint > minh and minv[(mint - 1) & rmask] > yn:
            mint -= 1
        minq[mint & rmask] = n
        minv[mint & rmask] = yn
        mint += 1
        if minq[minh & rmask] <= n - j:
            minh += 1
        kind = 0
        k = n - h
        if k >= h:
            yk = ring_y[k & rmask]
            is_max = yk == maxv[maxh & rmask]
            is_min = yk == minv[minh & rmask]
            if is_max != is_min:
                kind = 1 if is_max else -1
                tk = ring_t[k & rmask]
                if havelast == 1 and lastk >= n - w:
                    dy = abs(yk - lasty)
                    # deadband: the same |dy| as the term's numerator, so
                    # tests/reference.py decides identically
                    d = 0.0 if dy < min_amp else dy / (tk - lastt)
                    pair_d[tail & pmask] = d
                    pair_first[tail & pmask] = lastk
                    tail += 1
                    backsum = backsum + d
                lastk = k
                lastt = tk
                lasty = yk
                havelast = 1
        out_kind[i] = kind
        # pairs whose first extremum left the wide window
        while head < tail and pair_first[head & pmask] < n - w:
            if head == mid:
                # front stack empty: turn the back part into suffix sums
                acc = pair_d[(tail - 1) & pmask]
                pair_suf[(tail - 1) & pmask] = acc
                for p in range(tail - 2, mid - 1, -1):
                    acc = pair_d[p & pmask] + acc
                    pair_suf[p & pmask] = acc
                mid = tail
                backsum = 0.0
            head += 1
        if head == tail:
            raw = 0.0
        elif head == mid:
            raw = scale * backsum
        else:
            raw = scale * (pair_suf[head & pmask] + backsum)
        out_raw[i] = raw
        target = raw if raw < saturation else saturation
        step = target - v
        rise = rise_step
        fall = fall_step
        if relative:
            # a NaN product (inf * 0) fails both tests below: the index takes its target
            ref = target if target > v else v
            rise = rise * ref
            fall = fall * ref
        if step > rise:
            v = v + rise
        elif step < -fall:
            v = v - fall
        else:
            v = target
        out_index[i] = v
        # control ratio, eqs. 12-13
        if v <= v_min:
            eta = 1.0
        elif v >= v_max:
            eta = 0.0
        else:
            eta = (v_max - v) / (v_max - v_min)
        if eta < eta_min:
            eta = eta_min
        out_eta[i] = eta
        n += 1
    istate[I_N] = n
    istate[I_MAXH] = maxh
    istate[I_MAXT] = maxt
    istate[I_MINH] = minh
    istate[I_MINT] = mint
    istate[I_HEAD] = head
    istate[I_MID] = mid
    istate[I_TAIL] = tail
    istate[I_LASTK] = lastk
    istate[I_HAVELAST] = havelast
    fstate[F_BACKSUM] = backsum
    fstate[F_LASTT] = lastt
    fstate[F_LASTY] = lasty
    fstate[F_V] = v


def _pow2_at_least(n: int) -> int:
    return 1 << max(n - 1, 0).bit_length()


class KernelState:
    """The arrays :func:`observe_loop` carries from one call to the next."""

    __slots__ = (
        "istate",
        "fstate",
        "ring_t",
        "ring_y",
        "maxq",
        "maxv",
        "minq",
        "minv",
        "pair_d",
        "pair_suf",
        "pair_first",
    )

    def __init__(self, h: int, w: int) -> None:
        j = _pow2_at_least(2 * h + 1)
        cap = _pow2_at_least(w + 1)
        self.istate = np.zeros(N_ISTATE, dtype=np.int64)
        self.fstate = np.zeros(N_FSTATE, dtype=np.float64)
        self.ring_t = np.zeros(j, dtype=np.float64)
        self.ring_y = np.zeros(j, dtype=np.float64)
        self.maxq = np.zeros(j, dtype=np.int64)  # monotonic deques: sample numbers,
        self.maxv = np.zeros(j, dtype=np.float64)  # and their values
        self.minq = np.zeros(j, dtype=np.int64)
        self.minv = np.zeros(j, dtype=np.float64)
        self.pair_d = np.zeros(cap, dtype=np.float64)
        self.pair_suf = np.zeros(cap, dtype=np.float64)
        self.pair_first = np.zeros(cap, dtype=np.int64)


def run_loop(
    state: KernelState,
    t: np.ndarray,
    y: np.ndarray,
    h: int,
    w: int,
    params: tuple[float, ...],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`observe_loop` over ``t, y`` as :func:`vibtool.observer.kernel.run` runs the C step.

    ``params`` are :func:`~vibtool.observer.offline.kernel_params`'s.
    """
    t = np.ascontiguousarray(t, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    n = t.shape[0]
    raw, index, eta = np.empty(n), np.empty(n), np.empty(n)
    kind = np.empty(n, dtype=np.int8)
    arrays: list[Any] = [t, y, *(getattr(state, name) for name in KernelState.__slots__)]
    arrays += [raw, index, eta, kind]
    views = [memoryview(a) for a in arrays]
    args: list[Any] = [*views[:2], h, w, *(float(p) for p in params), *views[2:]]
    observe_loop(*args)
    return raw, index, eta, kind
