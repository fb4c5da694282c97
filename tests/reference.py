"""A brute-force observer written plainly from the contract, for tests only.

No state, no cleverness: every sample re-scans its whole wide window and every
candidate re-scans its whole narrow window. O(N * w * h).
"""

from __future__ import annotations

import math


def reference_extrema(y, h):
    """Kinds per sample: 1 maximum, -1 minimum, 0 neither (eqs. 4-5 and the rule after)."""
    n = len(y)
    kinds = [0] * n
    for k in range(h, n - h):
        window = y[k - h : k + h + 1]
        is_max = y[k] == max(window)
        is_min = y[k] == min(window)
        if is_max and not is_min:
            kinds[k] = 1
        elif is_min and not is_max:
            kinds[k] = -1
    return kinds


def reference_observer(t, y, h, w, scale, saturation=None, rise=None, fall=None, ts=None,
                       v_min=None, v_max=None, eta_min=None):
    """Return lists ``(raw, index, eta)``; limits in index units per second."""
    kinds = reference_extrema(y, h)
    raw, index, eta = [], [], []
    v = 0.0
    for n in range(len(y)):
        ext = [k for k in range(max(0, n - w), n - h + 1) if kinds[k] != 0]
        if len(ext) < 2:
            r = 0.0
        else:
            r = scale * math.fsum(
                abs(y[b] - y[a]) / (t[b] - t[a]) for a, b in zip(ext, ext[1:])
            )
        raw.append(r)
        target = r if saturation is None else min(r, saturation)
        lo = -math.inf if fall is None else -fall * ts
        hi = math.inf if rise is None else rise * ts
        v = v + min(max(target - v, lo), hi)
        index.append(v)
        if v_min is not None:
            if v <= v_min:
                e = 1.0
            elif v >= v_max:
                e = 0.0
            else:
                e = (v_max - v) / (v_max - v_min)
            eta.append(max(e, eta_min))
    return raw, index, eta
