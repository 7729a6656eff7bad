"""When a linear plant has settled, from the exact free response after the move.

After a move the reference rests, so a linear plant obeys ``x' = A x + B u_r``
with a constant input ``u_r``.  Decomposed on the eigenvectors of ``A``
(right ``v_k``, left ``w_k`` with ``w_k^H v_k = 1``), its output from the
first sample ``x_K`` at rest is

.. math::

    y(t) = y_c + \\sum_k g_k e^{\\lambda_k (t - t_K)},
    \\qquad g_k = (C v_k) \\, w_k^H (x_K + B u_r / \\lambda_k),

over the eigenvalues ``lambda_k != 0``; ``y_c`` is what the rigid states
(``lambda = 0``, at rest after a rest-to-rest move) contribute.  In modal form
each term is a mode's envelope decaying as ``e^{-zeta omega_n t}``.  So the
scored vibration ``|y - y_ref|`` is bounded by

.. math::

    E(t) = |y_c - y_{ref}| + \\sum_k |g_k| e^{\\mathrm{Re}\\,\\lambda_k (t - t_K)},

which decreases; once ``E`` is below the threshold the output stays below it
for ever.  :class:`FreeResponse` computes the time at which it is, so a plant
simulates each move exactly as long as it needs: until that time plus the
metric's quiet time, and the last crossing in that record is the settling
time.  A mode that does not decay (``zeta = 0``) keeps its amplitude in ``E``;
when the undamped part alone reaches the threshold the move never settles,
which :func:`never_settles` names.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from flexshape import validate as v
from flexshape.plants import lti
from flexshape.plants.base import Modes
from flexshape.profile import Profile

__all__ = [
    "FreeResponse",
    "MAX_SETTLE_PERIODS",
    "Settle",
    "SettleRule",
    "never_settles",
    "record_holds",
    "score_moves",
    "score_settled",
    "settle_holds",
]

#: How long to record after a move, given its first sample ``K`` at rest:
#: ``settle(x_K, u_rest, y_K, lag_s, profile) -> hold_s``, ``lag_s`` the time from the profile's end to ``t_K``.
Settle = Callable[[np.ndarray, np.ndarray, float, float, Profile], float]

#: Longest record, in periods of the slowest mode, a move is simulated for to see it settle.
MAX_SETTLE_PERIODS = 20_000.0
_RIGID = 1e-9  # |lambda| below this fraction of the largest is a rigid (non-vibrating) state
_ILL_CONDITIONED = 1e8  # eigenvalue condition number above which the modal bound is not trusted


@dataclass(frozen=True, eq=False)
class FreeResponse:
    """The modal form of a linear plant's free response after a move.

    Attributes
    ----------
    rates : ndarray, shape (m,)
        The non-zero eigenvalues ``lambda_k`` of ``A``, 1/s.
    gains : ndarray, shape (m, n)
        Row ``k`` is ``(C v_k) w_k^H``.
    forced : ndarray, shape (m, inputs)
        Row ``k`` is ``(C v_k) w_k^H B / lambda_k``.
    longest_s : float
        The longest time after a move the bound is followed for
        (:data:`MAX_SETTLE_PERIODS` periods of the slowest mode).
    trusted : bool
        False when ``A`` is too close to defective for the modal bound.

    Examples
    --------
    >>> w, z = 2 * np.pi * 10.0, 0.05
    >>> A = np.array([[0.0, 1.0], [-w * w, -2 * z * w]])
    >>> free = FreeResponse.of(A, np.zeros((2, 3)), np.array([[1.0, 0.0]]))
    >>> round(free.quiet_after(np.array([1.0, 0.0]), np.zeros(3), 0.0, 1e-3), 4)  # ln(1001.25) / (zeta omega)
    2.1992
    """

    rates: np.ndarray
    gains: np.ndarray
    forced: np.ndarray
    longest_s: float
    trusted: bool = True

    @classmethod
    def of(cls, A: np.ndarray, B: np.ndarray, C: np.ndarray) -> FreeResponse:
        """The modal form of ``x' = A x + B u``, ``y = C x`` (one output row)."""
        from scipy.linalg import eig  # scipy submodule: loaded with the first linear plant

        lam, left, right = eig(A, left=True, right=True)
        scale = max(1.0, float(np.max(np.abs(lam)))) if lam.size else 1.0
        keep = np.abs(lam) > _RIGID * scale
        lam, left, right = lam[keep], left[:, keep], right[:, keep]
        dots = np.einsum("ik,ik->k", left.conj(), right)
        norms = np.linalg.norm(left, axis=0) * np.linalg.norm(right, axis=0)
        trusted = bool(np.all(np.abs(dots) * _ILL_CONDITIONED > norms)) if lam.size else True
        rows = (left.conj() / np.where(dots == 0, 1.0, dots)).T  # w_k^H, normalized
        if lam.size:  # a repeated eigenvalue's vectors need not pair up: then the bound is not used
            trusted = trusted and bool(np.allclose(rows @ right, np.eye(lam.size), atol=1e-8))
        out = (np.asarray(C, dtype=float)[0] @ right)[:, None]
        gains = out * rows
        forced = gains @ np.asarray(B, dtype=float) / lam[:, None] if lam.size else np.zeros((0, B.shape[1]))
        moving = np.abs(lam.imag[lam.imag > 0])
        slowest = float(np.min(moving)) if moving.size else float(np.min(np.abs(lam.real))) if lam.size else 1.0
        return cls(lam, gains, forced, MAX_SETTLE_PERIODS * 2 * math.pi / slowest, trusted)

    def amplitudes(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``g_k`` of each eigenvalue from the state ``x`` at rest input ``u``."""
        return self.gains @ x + self.forced @ u

    def quiet_after(self, x: np.ndarray, u: np.ndarray, offset: float, threshold: float) -> float:
        """The time after state ``x`` from which ``|y - y_ref|`` stays below ``threshold`` for sure, s.

        ``offset`` is ``y_c - y_ref``, the output's part that does not vibrate.
        ``inf`` when it never does: the non-decaying part alone reaches the
        threshold, or the time is beyond :attr:`longest_s`.
        """
        if not self.trusted:
            return math.inf
        g = np.abs(self.amplitudes(x, u))
        decay = -self.rates.real
        tiny = decay <= _RIGID * max(1.0, float(np.max(np.abs(self.rates)))) if self.rates.size else np.zeros(0, bool)
        margin = threshold - abs(offset) - float(np.sum(g[tiny]))
        if margin <= 0.0:
            return math.inf
        g, decay = g[~tiny], decay[~tiny]
        if g.sum() < margin:
            return 0.0
        # every term below margin / m is enough; then bisect the decreasing sum
        hi = float(np.max(np.log(np.maximum(g * g.size / margin, 1.0)) / decay))
        lo = 0.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            if float(np.sum(g * np.exp(-decay * mid))) < margin:
                hi = mid
            else:
                lo = mid
        return hi if hi <= self.longest_s else math.inf

    def offset(self, x: np.ndarray, u: np.ndarray, y: float) -> float:
        """``y_c``: the output ``y`` at state ``x`` less its vibrating part."""
        return float(y - np.sum(self.amplitudes(x, u)).real)


def never_settles(modes: Modes) -> str:
    """Why a move on a plant with these modes may never settle ('' when every mode is damped).

    Examples
    --------
    >>> never_settles(Modes(np.array([251.3, 600.0]), np.array([0.0, 0.05])))
    'mode 1 (40 Hz) is undamped (zeta = 0): a move that leaves it ringing above the threshold never settles'
    """
    undamped = [i for i, z in enumerate(modes.damping_ratios) if z <= 0.0]
    if not undamped:
        return ""
    names = ", ".join(f"mode {i + 1} ({modes.frequencies_hz[i]:.4g} Hz)" for i in undamped)
    verb = "is" if len(undamped) == 1 else "are"
    return f"{names} {verb} undamped (zeta = 0): a move that leaves it ringing above the threshold never settles"


@dataclass(frozen=True, eq=False)
class SettleRule:
    """A :data:`Settle`: record until the free response is below ``threshold`` for sure, then ``quiet_s`` more.

    A move that never settles is recorded for ``never_s`` (and scores
    ``inf``).  With ``relative`` the vibration is ``y - distance`` (a
    position output), else ``y``.
    """

    free: FreeResponse
    threshold: float
    quiet_s: float
    dt: float
    never_s: float
    relative: bool = False

    @classmethod
    def of(cls, plant: Any, never_s: float, relative: bool = False) -> SettleRule:
        """The rule of a linear plant: its ``state_space()``, ``metric`` and ``rate_hz``."""
        A, B, C, _ = plant.state_space()
        metric = plant.metric
        return cls(FreeResponse.of(A, B, C), metric.threshold, metric.quiet_s, 1.0 / plant.rate_hz, never_s, relative)

    def __call__(self, x: np.ndarray, u: np.ndarray, y: float, lag_s: float, profile: Profile) -> float:
        ref = float(profile.distance) if self.relative else 0.0
        quiet = self.free.quiet_after(x, u, self.free.offset(x, u, y) - ref, self.threshold)
        return self.never_s if math.isinf(quiet) else lag_s + quiet + self.quiet_s + self.dt


def record_holds(system: lti.DiscreteSystem, profiles: Sequence[Profile], rule: Settle, hold_s: float | None) -> float | list[float]:
    """``hold_s`` when given, else each move's own from ``rule``."""
    return settle_holds(system, profiles, rule) if hold_s is None else v.nonnegative("hold_s", hold_s)


def score_moves(
    system: lti.DiscreteSystem, profiles: Sequence[Profile], rule: Settle, hold_s: float | None, what: str
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """:func:`score_settled` by ``rule``, or :func:`flexshape.plants.lti.score_batch` for a fixed ``hold_s``."""
    if hold_s is None:
        return score_settled(system, profiles, rule, what)
    return lti.score_batch(system, profiles, v.nonnegative("hold_s", hold_s), what)


def settle_holds(system: lti.DiscreteSystem, profiles: Sequence[Profile], settle: Settle) -> list[float]:
    """The hold each move needs (:data:`Settle` at its first sample at rest), s after its end."""
    out = []
    for prof in profiles:
        k, y, x_k, u_r = lti.state_at_rest(system, prof)
        out.append(settle(x_k, u_r, float(y[k]), k * system.dt - prof.duration, prof))
    return out


def score_settled(
    system: lti.DiscreteSystem, profiles: Sequence[Profile], settle: Settle, what: str
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """:func:`flexshape.plants.lti.score_batch` with each move recorded as long as :data:`Settle` says.

    The move by recurrence to its first sample at rest, then the free response
    stepped on from there for the hold it needs.  Returns, per move, ``(t,
    rest_input, final_state, output)``.
    """
    dt = system.dt
    out = []
    for prof in profiles:
        k, y_move, x_k, u_r = lti.state_at_rest(system, prof)
        hold = settle(x_k, u_r, float(y_move[k]), k * dt - prof.duration, prof)
        total = max(lti.step_count(prof.duration + hold, dt, what), k + 1)
        y = np.empty(total)
        y[:k] = y_move[:k]
        _free_outputs(system.Ad, system.Bd, system.C[0], system.D[0], x_k, u_r, y[k:])
        out.append((np.arange(total) * dt, u_r, x_k, y))
    return out


@njit(cache=True)
def _free_outputs(Ad, Bd, c, d, x, u, y):  # pragma: no cover - compiled
    """The output ``y`` from state ``x`` at the constant input ``u``; ``x`` ends as the last sample's state."""
    n = Ad.shape[0]
    xn = np.zeros(n)
    for k in range(y.size):
        s = 0.0
        for i in range(n):
            s += c[i] * x[i]
        for q in range(u.size):
            s += d[q] * u[q]
        y[k] = s
        if k + 1 == y.size:
            break
        for i in range(n):
            s = 0.0
            for q in range(n):
                s += Ad[i, q] * x[q]
            for q in range(u.size):
                s += Bd[i, q] * u[q]
            xn[i] = s
        for i in range(n):
            x[i] = xn[i]
