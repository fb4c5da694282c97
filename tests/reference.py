"""A brute-force observer written plainly from the contract, for tests only.

No state, no cleverness: every sample re-scans its whole wide window and every
candidate re-scans its whole narrow window. O(N * w * h).

Contract (see the project brief / paper section 3 and eqs. 12-13):

* sample ``k`` with ``h <= k <= N-1-h`` is a maximum if ``y[k] == max(y[k-h..k+h])``,
  a minimum if ``y[k] == min(y[k-h..k+h])``, neither if both;
* at sample ``n`` the extrema ``n - w <= k <= n - h`` are considered, in time order;
* raw index: 0 with fewer than two, else ``scale * sum |dy| / dt`` over consecutive ones;
* amplitude deadband ``min_amplitude`` (>= 0; 0 is off, the paper): in that sum a pair
  of consecutive extrema with ``|dy| < min_amplitude`` (strictly) adds 0. It removes
  only that pair's term: which samples are extrema, and so which pairs are
  consecutive, does not depend on it;
* ``target = min(raw, saturation)``; the rate limiter returns ``target`` itself when
  the step is within ``[-fall * ts, +rise * ts]``, else the previous value plus the
  limit (``V_{-1} = 0``);
* ``eta' = 1`` if ``V <= v_min``, 0 if ``V >= v_max``, else linear; ``eta = max(eta', eta_min)``.
"""

from __future__ import annotations

import math


def reference_extrema(y, h):
    """Kinds per sample: 1 maximum, -1 minimum, 0 neither (eqs. 4-5 and the rule after)."""
    n = len(y)
    kinds = [0] * n
    for k in range(h, n - h):  # h <= k <= n - 1 - h
        window = [float(v) for v in y[k - h : k + h + 1]]  # 2h + 1 samples, centre k
        is_max = float(y[k]) == max(window)
        is_min = float(y[k]) == min(window)
        if is_max and not is_min:
            kinds[k] = 1
        elif is_min and not is_max:
            kinds[k] = -1
    return kinds


def reference_control_ratio(v, v_min, v_max, eta_min):
    """Eqs. (12)-(13) for one index value."""
    if v <= v_min:
        e = 1.0
    elif v >= v_max:
        e = 0.0
    else:
        e = (v_max - v) / (v_max - v_min)
    return max(e, eta_min)


def reference_pair_term(ya, yb, ta, tb, min_amplitude=0.0):
    """One pair's term of the sum: ``|dy| / dt``, or 0 inside the deadband."""
    dy = abs(float(yb) - float(ya))
    if dy < min_amplitude:
        return 0.0
    return dy / (float(tb) - float(ta))


def reference_observer(
    t,
    y,
    h,
    w,
    scale,
    saturation=None,
    rise=None,
    fall=None,
    ts=None,
    v_min=None,
    v_max=None,
    eta_min=None,
    min_amplitude=0.0,
):
    """Return lists ``(raw, index, eta)``; limits in index units per second.

    ``ts`` (the sample period) is only needed when a rate limit is given; ``eta``
    is only computed (else left empty) when ``v_min``, ``v_max`` and ``eta_min`` are.
    """
    # kinds[k] only depends on y[k-h .. k+h]; below only k <= n - h is read at
    # sample n, so nothing after sample n is ever used for the outputs at n.
    kinds = reference_extrema(y, h)
    raw, index, eta = [], [], []
    lo = -math.inf if fall is None else -(fall * ts)
    hi = math.inf if rise is None else rise * ts
    v = 0.0  # V_{-1}
    for n in range(len(y)):
        ext = [k for k in range(max(0, n - w), n - h + 1) if kinds[k] != 0]
        if len(ext) < 2:
            r = 0.0
        else:
            r = scale * math.fsum(
                reference_pair_term(y[a], y[b], t[a], t[b], min_amplitude)
                for a, b in zip(ext, ext[1:], strict=False)
            )
        raw.append(r)
        target = r if saturation is None else min(r, saturation)
        step = target - v
        if step > hi:
            v = v + hi
        elif step < lo:
            v = v + lo
        else:
            v = target  # within the limits: exactly the target (Simulink Rate Limiter)
        index.append(v)
        if v_min is not None:
            eta.append(reference_control_ratio(v, v_min, v_max, eta_min))
    return raw, index, eta
