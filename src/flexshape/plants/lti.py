"""Linear time-invariant plants: exact zero-order-hold simulation, vectorized over moves.

The modal and the state-space plants share this machinery.  A continuous
system ``x' = A x + B u``, ``y = C x + D u`` is driven by the reference of a
move through three input channels, ``u = (r, r', r'')``: position, velocity
and acceleration of the profile.  On the sample grid ``t_k = k dt`` each
channel holds its mean over the step: ``(r'(t_{k+1}) - r'(t_k)) / dt`` for
the acceleration and ``(r(t_{k+1}) - r(t_k)) / dt`` for the velocity
(exact), ``(r_k + r_{k+1}) / 2 - dt (r'_{k+1} - r'_k) / 12`` for the
position (exact for a cubic piece).  So each held channel integrates to the
true one over every step: the velocity integrated from the held
acceleration is exact at every sample, a move ends exactly at rest, and the
hold adds no half-step delay.

With the input held over each step, the discrete system

.. math:: x_{k+1} = e^{A\\,dt} x_k + \\int_0^{dt} e^{A s}\\,ds\\,B\\,u_k

is exact (the zero-order-hold discretization, computed as the matrix
exponential of the augmented matrix ``[[A, B], [0, 0]] dt``).  A batch of
moves is one matrix of inputs; the recurrence runs in compiled code.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from flexshape import validate as v
from flexshape.profile import Profile

__all__ = [
    "INPUT_CHANNELS",
    "MAX_SAMPLES",
    "MAX_STATES",
    "DiscreteSystem",
    "zoh",
    "held_inputs",
    "run",
    "batch_moves",
    "step_count",
    "check_matrix",
    "simulate_batch",
    "Tail",
    "score_batch",
    "state_at_rest",
]

#: The input channels every linear plant sees: the reference's position, velocity, acceleration.
INPUT_CHANNELS = ("position", "velocity", "acceleration")
#: Largest number of samples of one simulated move (moves x samples x states stay bounded).
MAX_SAMPLES = 2_000_000
#: Largest number of states of a linear plant.
MAX_STATES = 200
_MAX_BATCH_VALUES = 20_000_000  # samples x moves x states held at once by one batch


@dataclass(frozen=True, eq=False)
class DiscreteSystem:
    """A continuous system discretized with zero-order hold at step ``dt`` s.

    ``Ad``, ``Bd`` are the discrete state matrices, ``C``, ``D`` the
    unchanged output matrices (one output row).
    """

    Ad: np.ndarray
    Bd: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float
    _tails: dict[int, Tail] = field(default_factory=dict, repr=False)

    def tail(self, steps: int) -> Tail:
        """The :class:`Tail` of ``steps`` samples (computed once per length and kept)."""
        if steps not in self._tails:
            n = self.Ad.shape[0]
            P, Q = np.empty((steps, n)), np.empty((steps, self.Bd.shape[1]))
            M, S = np.empty((n, n)), np.empty((n, self.Bd.shape[1]))
            _tail_rows(self.Ad, self.Bd, self.C[0], self.D[0], P, Q, M, S)
            self._tails[steps] = Tail(P, Q, M, S)
        return self._tails[steps]


@dataclass(frozen=True, eq=False)
class Tail:
    """The output after a move, when the input rests at ``u_r``, as matrices.

    ``y_{K+i} = P[i] @ x_K + Q[i] @ u_r`` for ``i < steps``, and the last
    state ``x_{K+steps-1} = M @ x_K + S @ u_r``.
    """

    P: np.ndarray
    Q: np.ndarray
    M: np.ndarray
    S: np.ndarray


@njit(cache=True)
def _tail_rows(Ad, Bd, c, d, P, Q, M, S):  # pragma: no cover - compiled
    n = Ad.shape[0]
    m = Bd.shape[1]
    for i in range(n):
        for q in range(n):
            M[i, q] = 1.0 if i == q else 0.0
        for q in range(m):
            S[i, q] = 0.0
    for k in range(P.shape[0]):
        for q in range(n):
            s = 0.0
            for i in range(n):
                s += c[i] * M[i, q]
            P[k, q] = s
        for q in range(m):
            s = d[q]
            for i in range(n):
                s += c[i] * S[i, q]
            Q[k, q] = s
        if k + 1 < P.shape[0]:
            S[:, :] = Ad @ S + Bd
            M[:, :] = Ad @ M


def zoh(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, dt: float) -> DiscreteSystem:
    """The exact zero-order-hold discretization of ``(A, B, C, D)`` at step ``dt``.

    Examples
    --------
    >>> sys = zoh(np.array([[0.0]]), np.array([[1.0]]), np.array([[1.0]]), np.array([[0.0]]), 0.5)
    >>> float(sys.Ad[0, 0]), float(sys.Bd[0, 0])
    (1.0, 0.5)
    """
    from scipy.linalg import expm  # scipy submodule: loaded on first simulation

    n, m = B.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = A * dt
    aug[:n, n:] = B * dt
    e = expm(aug)
    return DiscreteSystem(np.ascontiguousarray(e[:n, :n]), np.ascontiguousarray(e[:n, n:]), C, D, float(dt))


def held_inputs(profiles: Sequence[Profile], dt: float, steps: int) -> np.ndarray:
    """The held input channels of each move on ``steps`` samples ``k dt``.

    Returns
    -------
    ndarray, shape (moves, steps, 3)
        The mean position, velocity and acceleration over each step
        ``[t_k, t_{k+1})`` (see the module notes).

    Examples
    --------
    >>> from flexshape.families import bang_bang
    >>> u = held_inputs([bang_bang(1.0, 1.0)], 0.5, 6)[0]
    >>> u[:, 2].tolist(), u[:, 1].tolist()
    ([1.0, 1.0, -1.0, -1.0, 0.0, 0.0], [0.25, 0.75, 0.75, 0.25, 0.0, 0.0])
    """
    t = np.arange(steps + 1) * dt
    u = np.empty((len(profiles), steps, 3))
    for j, prof in enumerate(profiles):
        p, vel, _ = prof.at(t)
        p, vel = np.asarray(p, dtype=float), np.asarray(vel, dtype=float)
        dv = np.diff(vel)
        u[j, :, 0] = 0.5 * (p[:-1] + p[1:]) - dt * dv / 12.0
        u[j, :, 1] = np.diff(p) / dt
        u[j, :, 2] = dv / dt
    return u


@njit(cache=True)
def _recurrence(Ad, Bd, U, X):  # pragma: no cover - compiled
    moves, steps, m = U.shape
    n = Ad.shape[0]
    x = np.zeros(n)
    xn = np.zeros(n)
    for j in range(moves):
        for i in range(n):
            x[i] = 0.0
        for k in range(steps):
            for i in range(n):
                X[j, k, i] = x[i]
            for i in range(n):
                s = 0.0
                for q in range(n):
                    s += Ad[i, q] * x[q]
                for q in range(m):
                    s += Bd[i, q] * U[j, k, q]
                xn[i] = s
            for i in range(n):
                x[i] = xn[i]


@njit(cache=True)
def _outputs(Ad, Bd, c, d, p, v, dt, y, x, u):  # pragma: no cover - compiled
    """Held inputs of samples ``p, v`` (as :func:`held_inputs`), stepped; ``y`` out, last state ``x`` and input ``u``."""
    steps = y.size
    n = Ad.shape[0]
    xn = np.zeros(n)
    for i in range(n):
        x[i] = 0.0
    for k in range(steps):
        dv = v[k + 1] - v[k]
        u[0] = 0.5 * (p[k] + p[k + 1]) - dt * dv / 12.0
        u[1] = (p[k + 1] - p[k]) / dt
        u[2] = dv / dt
        s = 0.0
        for i in range(n):
            s += c[i] * x[i]
        for q in range(3):
            s += d[q] * u[q]
        y[k] = s
        if k + 1 == steps:
            break
        for i in range(n):
            s = 0.0
            for q in range(n):
                s += Ad[i, q] * x[q]
            for q in range(3):
                s += Bd[i, q] * u[q]
            xn[i] = s
        for i in range(n):
            x[i] = xn[i]


def run(system: DiscreteSystem, inputs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Simulate a batch of held inputs from rest.

    Parameters
    ----------
    system : DiscreteSystem
    inputs : ndarray, shape (moves, steps, inputs)

    Returns
    -------
    states : ndarray, shape (moves, steps, n)
        The state at each sample (the first is the rest state 0).
    output : ndarray, shape (moves, steps)
        ``C x_k + D u_k``, the signed output at each sample.
    """
    u = np.ascontiguousarray(inputs, dtype=float)
    moves, steps, _ = u.shape
    n = system.Ad.shape[0]
    if moves * steps * max(n, 1) > _MAX_BATCH_VALUES * 10:
        raise v.InputError(f"a batch of {moves} moves x {steps} samples x {n} states is too large to simulate at once")
    x = np.empty((moves, steps, n))
    _recurrence(system.Ad, system.Bd, u, x)
    y = x @ system.C[0] + u @ system.D[0]
    return x, y


def batch_moves(steps: int, states: int) -> int:
    """How many moves of ``steps`` samples and ``states`` states one batch holds."""
    return max(1, _MAX_BATCH_VALUES // max(1, steps * max(states, 1)))


def step_count(end_s: float, dt: float, what: str) -> int:
    """Samples covering ``[0, end_s]`` at step ``dt``, bounded by :data:`MAX_SAMPLES`."""
    steps = math.ceil(end_s / dt - 1e-9) + 1
    if steps > MAX_SAMPLES:
        raise v.InputError(
            f"{what}: {end_s:g} s at a {dt:.3g} s step is {steps} samples, more than {MAX_SAMPLES}; shorten the hold or lower the rate"
        )
    return steps


def simulate_batch(
    system: DiscreteSystem, profiles: Sequence[Profile], hold_s: float | Sequence[float], what: str
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """Simulate each move for its duration plus ``hold_s`` s (one, or one per move), in batches of equal length.

    Returns
    -------
    list of (t, inputs, states, output)
        Per move, its own samples: times ``(steps,)``, held inputs
        ``(steps, 3)``, states ``(steps, n)`` and signed output ``(steps,)``.
    """
    dt = system.dt
    holds = [float(h) for h in hold_s] if isinstance(hold_s, Sequence) else [float(hold_s)] * len(profiles)
    steps = [step_count(p.duration + h, dt, what) for p, h in zip(profiles, holds, strict=True)]
    order = np.argsort(steps, kind="stable")
    out: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None] = [None] * len(profiles)
    n = system.Ad.shape[0]
    i = 0
    while i < len(order):
        longest = steps[order[min(len(order) - 1, i + batch_moves(steps[order[i]], n) - 1)]]
        group = [int(j) for j in order[i : i + batch_moves(longest, n)]]
        longest = max(steps[j] for j in group)
        u = held_inputs([profiles[j] for j in group], dt, longest)
        x, y = run(system, u)
        t = np.arange(longest) * dt
        for g, j in enumerate(group):
            k = steps[j]
            out[j] = (t[:k], u[g, :k], x[g, :k], y[g, :k])
        i += len(group)
    return [o for o in out if o is not None]


def state_at_rest(system: DiscreteSystem, profile: Profile) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """The move by recurrence up to its first sample ``K`` at rest: ``K``, the output to it, ``x_K``, the rest input.

    Examples
    --------
    >>> from flexshape.families import bang_bang
    >>> sys = zoh(np.zeros((1, 1)), np.array([[0.0, 1.0, 0.0]]), np.ones((1, 1)), np.zeros((1, 3)), 0.5)
    >>> k, y, x, u = state_at_rest(sys, bang_bang(1.0, 1.0))
    >>> k, float(x[0]), u.tolist()
    (5, 1.0, [1.0, 0.0, 0.0])
    """
    dt = system.dt
    moving = math.ceil(profile.duration / dt - 1e-9) + 1
    samples = profile.at(np.arange(moving + 2) * dt)
    p, vel = np.asarray(samples.position, dtype=float), np.asarray(samples.velocity, dtype=float)
    y, x_k, u_r = np.empty(moving + 1), np.empty(system.Ad.shape[0]), np.empty(3)
    _outputs(system.Ad, system.Bd, system.C[0], system.D[0], p, vel, dt, y, x_k, u_r)
    return moving, y, x_k, u_r


def score_batch(
    system: DiscreteSystem, profiles: Sequence[Profile], hold_s: float, what: str
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """The signed output of each move without its states: the move by recurrence, the rest by :class:`Tail`.

    Returns, per move, ``(t, rest_input, final_state, output)``; the output
    equals :func:`simulate_batch`'s to rounding.
    """
    dt = system.dt
    n = system.Ad.shape[0]
    out = []
    for prof in profiles:
        total = step_count(prof.duration + hold_s, dt, what)
        moving = min(total, math.ceil(prof.duration / dt - 1e-9) + 1)
        rest = total - moving
        if rest * max(n, 1) > _MAX_BATCH_VALUES:
            t, u, x, y = simulate_batch(system, [prof], hold_s, what)[0]
            out.append((t, u[-1], x[-1], y))
            continue
        steps = moving + 1 if rest else moving
        samples = prof.at(np.arange(steps + 1) * dt)
        y, x_k, u_r = np.empty(total), np.empty(n), np.empty(3)
        p, vel = np.asarray(samples.position, dtype=float), np.asarray(samples.velocity, dtype=float)
        _outputs(system.Ad, system.Bd, system.C[0], system.D[0], p, vel, dt, y[:steps], x_k, u_r)
        if rest:
            tail = system.tail(rest)
            y[moving:] = tail.P @ x_k + tail.Q @ u_r
            x_k = tail.M @ x_k + tail.S @ u_r
        out.append((np.arange(total) * dt, u_r, x_k, y))
    return out


def check_matrix(name: str, value: object, shape: tuple[int | None, int | None]) -> np.ndarray:
    """``value`` as a finite 2-D float array of ``shape`` (None: any size up to :data:`MAX_STATES`).

    Examples
    --------
    >>> check_matrix("A", [[0, 1], [-4, -0.4]], (None, None)).shape
    (2, 2)
    """
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise v.InputError(f"{name} must be a matrix of numbers (an array of rows)") from None
    if a.ndim == 1 and shape[0] == 1:
        a = a[None, :]
    if a.ndim != 2:
        raise v.InputError(f"{name} must be a 2-D matrix (an array of rows), got {a.ndim} dimensions")
    for axis, want in enumerate(shape):
        if want is not None and a.shape[axis] != want:
            raise v.InputError(f"{name} must have shape {_shape(shape)}, got {a.shape[0]} x {a.shape[1]}")
    if max(a.shape) > MAX_STATES:
        raise v.InputError(f"{name} is {a.shape[0]} x {a.shape[1]}; at most {MAX_STATES} states are supported")
    if not np.all(np.isfinite(a)):
        raise v.InputError(f"{name} must contain only finite numbers")
    return a


def _shape(shape: tuple[int | None, int | None]) -> str:
    return " x ".join("n" if s is None else str(s) for s in shape)
