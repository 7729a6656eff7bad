"""Compiled kernels of :mod:`flexshape.plants._sparse_zoh`: the recurrence, the settling bound and the residual.

The state and input matrices are held row by row as their nonzero entries
(``acol``, ``aval``: ``(n, w)``; ``bcol``, ``bval``: ``(n, wb)``; in column
order, padded with zero entries); the output row ``c``, ``d`` is dense.  Each
sum runs in the order of the dense recurrence of
:mod:`flexshape.plants.lti`, with the exact zero terms left out, so every
sample is the dense one's to the bit (see the module notes there).
"""

from __future__ import annotations

import math

import numpy as np

from flexshape._jit import njit

__all__ = ["advance", "jump", "quiet_after", "residual", "settle", "steps", "steps_until_quiet", "tail_stats"]

_SAFETY = 1e-3  # the free-response bound must clear a level by this fraction before the record is cut (costs ~1e-3 / decay rate s)


@njit(cache=True, inline="always")
def _inputs(p, vel, dt, k, u):  # pragma: no cover - compiled
    """The held input over step ``k`` from the samples ``p, vel`` (:func:`flexshape.plants.lti.held_inputs`)."""
    dv = vel[k + 1] - vel[k]
    u[0] = 0.5 * (p[k] + p[k + 1]) - dt * dv / 12.0
    u[1] = (p[k + 1] - p[k]) / dt
    u[2] = dv / dt


@njit(cache=True, inline="always")
def _output(c, d, x, u):  # pragma: no cover - compiled
    s = 0.0
    for i in range(x.size):
        s += c[i] * x[i]
    return s + d[0] * u[0] + d[1] * u[1] + d[2] * u[2]


@njit(cache=True, inline="always")
def _add_inputs(s, bcol, bval, i, u):  # pragma: no cover - compiled
    """``s`` plus row ``i`` of ``Bd u`` over its nonzero entries, in column order."""
    wb = bcol.shape[1]
    if wb == 1:
        return s + bval[i, 0] * u[bcol[i, 0]]
    if wb == 2:
        return s + bval[i, 0] * u[bcol[i, 0]] + bval[i, 1] * u[bcol[i, 1]]
    for j in range(wb):
        s += bval[i, j] * u[bcol[i, j]]
    return s


@njit(cache=True, inline="always")
def advance(acol, aval, bcol, bval, x, u, xn):  # pragma: no cover - compiled
    """``xn = Ad x + Bd u`` over the nonzero entries, in column order."""
    n, w = acol.shape
    if w == 2:  # an ideal-servo modal plant: each row couples two states
        for i in range(n):
            xn[i] = _add_inputs(aval[i, 0] * x[acol[i, 0]] + aval[i, 1] * x[acol[i, 1]], bcol, bval, i, u)
    elif w == 4:  # a servo-driven one: a mode's row also couples the carriage
        for i in range(n):
            s = aval[i, 0] * x[acol[i, 0]] + aval[i, 1] * x[acol[i, 1]] + aval[i, 2] * x[acol[i, 2]] + aval[i, 3] * x[acol[i, 3]]
            xn[i] = _add_inputs(s, bcol, bval, i, u)
    else:
        for i in range(n):
            s = 0.0
            for j in range(w):
                s += aval[i, j] * x[acol[i, j]]
            xn[i] = _add_inputs(s, bcol, bval, i, u)


@njit(cache=True, inline="always")
def _keep_state(x, xa, swaps):  # pragma: no cover - compiled
    """The ping-pong stepping's last state into ``x``: after an odd number of swaps it is in the scratch buffer."""
    if swaps % 2 == 1:
        for i in range(x.size):
            x[i] = xa[i]


@njit(cache=True)
def steps(acol, aval, bcol, bval, c, d, p, vel, dt, k0, k1, last, x, u, y, X, keep):  # pragma: no cover - compiled
    """Samples ``k0 .. k1-1``: output ``y`` (states, then ``y``, in ``X`` with ``keep``), ``x`` stepped to sample ``k1`` (not past ``last - 1``).

    The input is held from ``p, vel`` while they last, then frozen.
    """
    n = x.size
    held = p.size - 1
    xa, xb = x, np.empty(n)
    swaps = 0
    for k in range(k0, k1):
        if k < held:
            _inputs(p, vel, dt, k, u)
        yk = _output(c, d, xa, u)
        y[k] = yk
        if keep:
            for i in range(n):
                X[k, i] = xa[i]
            X[k, n] = yk
        if k + 1 == last:
            break
        advance(acol, aval, bcol, bval, xa, u, xb)
        xa, xb = xb, xa
        swaps += 1
    _keep_state(x, xa, swaps)


@njit(cache=True)
def steps_until_quiet(
    acol, aval, bcol, bval, c, d, dt, k0, k1, total, x, u, y, g, decay, tiny, base, t_rest, thr, stats
):  # pragma: no cover - compiled
    """:func:`steps` at the rest input from sample ``k0``, until the bound proves the rest of the record changes no metric.

    ``stats`` holds the running peak and last sample at or above ``thr``
    (updated).  Every 16 samples the free-response bound
    ``base + sum_k g_k exp(-decay_k (t - t_rest))`` is checked: once it is
    below the peak and the threshold (by a safety fraction), no later sample
    can raise the peak or cross the threshold.  Returns the sample the record
    was cut after (``x`` is its state), or -1 when ``k1`` was reached (``x``
    is the state at ``k1``).
    """
    n = x.size
    xa, xb = x, np.empty(n)
    swaps = 0
    peak, above = stats[0], int(stats[1])
    cut = -1
    for k in range(k0, k1):
        yk = _output(c, d, xa, u)
        y[k] = yk
        a = abs(yk)
        if a > peak or not np.isfinite(a):
            peak = a if np.isfinite(a) else np.inf
        if a >= thr:
            above = k
        if k + 1 == total:
            break
        if (k - k0) % 16 == 15 and k > above + 1 and np.isfinite(peak):
            tau = k * dt - t_rest
            bound = base
            for j in range(decay.size):
                if not tiny[j]:
                    bound += g[j] * math.exp(-decay[j] * tau)
            if bound * (1.0 + _SAFETY) < min(thr, peak):
                cut = k
                break
        advance(acol, aval, bcol, bval, xa, u, xb)
        xa, xb = xb, xa
        swaps += 1
    _keep_state(x, xa, swaps)
    stats[0], stats[1] = peak, above
    return cut


@njit(cache=True)
def tail_stats(y, upto, dt, end, thr, stats):  # pragma: no cover - compiled
    """The peak of ``|y[:upto]|`` from the profile end and its last sample at or above ``thr``, into ``stats``."""
    peak, above = -np.inf, -1
    for k in range(upto):
        if k * dt >= end - 1e-12:
            a = abs(y[k])
            if a > peak or not np.isfinite(a):
                peak = a if np.isfinite(a) else np.inf
            if a >= thr:
                above = k
    stats[0], stats[1] = peak, above


@njit(cache=True)
def settle(gains, forced, decay, tiny, x, u, y, ref, threshold, longest, g):  # pragma: no cover - compiled
    """The free response at state ``x`` (rest input ``u``, output ``y``): amplitudes ``|g_k|`` into ``g``; quiet time, offset, still part.

    :meth:`FreeResponse.amplitudes`, :meth:`~FreeResponse.offset` (less the
    reference ``ref``) and :meth:`~FreeResponse.quiet_after` in one call, the
    sums in sequence; ``still`` is the amplitude of the modes that do not decay.
    """
    vib = 0.0
    still = 0.0
    for k in range(gains.shape[0]):
        a = 0j
        for i in range(x.size):
            a += gains[k, i] * x[i]
        for q in range(u.size):
            a += forced[k, q] * u[q]
        vib += a.real
        g[k] = abs(a)
        if tiny[k]:
            still += g[k]
    offset = (y - vib) - ref
    return quiet_after(g, decay, tiny, offset, threshold, longest), offset, still


@njit(cache=True)
def jump(powers, sums, steps, x, u):  # pragma: no cover - compiled
    """``x`` advanced ``steps`` samples at the constant input ``u``: ``x <- Ad^(2^j) x + S_j u`` for each bit ``j`` of ``steps``."""
    n = x.size
    xn = np.empty(n)
    j = 0
    while steps > 0:
        if steps & 1:
            for i in range(n):
                s = 0.0
                for q in range(n):
                    s += powers[j, i, q] * x[q]
                xn[i] = s + sums[j, i, 0] * u[0] + sums[j, i, 1] * u[1] + sums[j, i, 2] * u[2]
            for i in range(n):
                x[i] = xn[i]
        steps >>= 1
        j += 1


@njit(cache=True)
def quiet_after(g, decay, tiny, offset, threshold, longest):  # pragma: no cover - compiled
    """:meth:`FreeResponse.quiet_after` from the amplitudes ``g``, its sums in sequence."""
    still = 0.0
    kept = 0
    total = 0.0
    for k in range(g.size):
        if tiny[k]:
            still += g[k]
        else:
            kept += 1
            total += g[k]
    margin = threshold - abs(offset) - still
    if margin <= 0.0:
        return np.inf
    if total < margin:
        return 0.0
    hi = 0.0
    for k in range(g.size):
        if not tiny[k]:
            hi = max(hi, math.log(max(g[k] * kept / margin, 1.0)) / decay[k])
    lo = 0.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        s = 0.0
        for k in range(g.size):
            if not tiny[k]:
                s += g[k] * math.exp(-decay[k] * mid)
        if s < margin:
            hi = mid
        else:
            lo = mid
    return hi if hi <= longest else np.inf


@njit(cache=True)
def residual(y, stepped, size, dt, end, thr, quiet):  # pragma: no cover - compiled
    """:func:`flexshape.plants.metrics.residual` of ``|y|`` on ``t_k = k dt``: peak, settling time, settled, a tail exists.

    Only ``y[:stepped]`` is read; the record has ``size`` samples and its
    later ones are known below the peak and the threshold.
    """
    first = -1
    finite = True
    peak = -np.inf
    above = -1
    for k in range(stepped):
        a = abs(y[k])
        if not np.isfinite(a):
            finite = False
        if k * dt >= end - 1e-12:
            if first < 0:
                first = k
            if a > peak:
                peak = a
            if a >= thr:
                above = k
    if first < 0 and stepped == size:
        return 0.0, 0.0, False, False
    if not finite:
        return np.inf, np.inf, False, True
    t_last = (size - 1) * dt
    if above < 0:
        if t_last - max(end, 0.0) < quiet:
            return peak, np.inf, False, True
        return peak, 0.0, True, True
    i = above
    if i + 1 >= size:
        return peak, np.inf, False, True
    ai, an = abs(y[i]), abs(y[i + 1])
    frac = (ai - thr) / (ai - an)
    t_cross = i * dt + frac * ((i + 1) * dt - i * dt)
    if t_last - t_cross < quiet:
        return peak, np.inf, False, True
    return peak, max(t_cross - end, 0.0), True, True
