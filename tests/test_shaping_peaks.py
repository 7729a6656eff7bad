"""The velocity peak bound: a true upper bound of the peak, tight to ~1e-13, and the v_max it guards."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from flexshape.shaping import versine
from flexshape.shaping.basis import RampedSinusoidBasis, VersineBasis
from flexshape.shaping.peaks import peak_velocity, velocity_peak_bound

BASES = {"ramped": RampedSinusoidBasis(8), "versine": VersineBasis(8)}


def true_peak(basis, c) -> float:
    """``max |v|`` by a dense grid, each local maximum polished by a bounded scalar search to 1e-15."""
    tau = np.linspace(0.0, 1.0, 20001)
    vals = np.abs(basis.integral(tau) @ c)
    best = float(vals.max())
    inner = np.flatnonzero((vals[1:-1] >= vals[:-2]) & (vals[1:-1] >= vals[2:])) + 1
    for i in inner[np.argsort(-vals[inner])][:4]:
        res = minimize_scalar(
            lambda x: -abs(float(basis.integral(np.array([x]))[0] @ c)),
            bounds=(tau[i - 1], tau[i + 1]),
            method="bounded",
            options={"xatol": 1e-15},
        )
        best = max(best, -float(res.fun))
    return best


@pytest.mark.parametrize("name", BASES)
@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), decay=st.floats(0.0, 1.5))
def test_the_bound_holds_and_is_tight(name, seed, decay):
    basis = BASES[name]
    c = np.random.default_rng(seed).normal(size=8) * np.exp(-decay * np.arange(8))
    peak = true_peak(basis, c)
    bound = velocity_peak_bound(basis, c)
    assert bound >= peak * (1 - 1e-15)
    assert bound <= peak * (1 + 1e-12)
    # the grid's parabola is neither: it errs either side of the peak by up to ~1e-8
    assert abs(peak_velocity(basis, c) - peak) <= 1e-6 * peak


@pytest.mark.parametrize(
    "distance,a_max,modes,v_max,rho",
    [
        (1.0, 39.0, [11.0, 23.0, 37.0], 1.0, 4.0),  # the grid parabola put the peak 3.4e-8 above v_max
        (1.0, 35.0, [6.0, 9.0], 1.5, 8.0),  # the peak jumps with v_c: Brent's crossing was 1.6 % above v_max
        (1.0, 31.0, [2.0, 6.0, 9.0], None, 8.0),  # the reported peak was 1e-8 below the true one
    ],
)
def test_versine_peak_velocity_is_a_true_bound_within_v_max(distance, a_max, modes, v_max, rho):
    prof = versine(distance, a_max, modes, v_max, rho=rho)
    t = np.linspace(0.0, prof.duration, 400001)
    dense = float(np.max(np.abs(prof.at(t).velocity)))
    assert dense <= prof.peak_velocity * (1 + 1e-12)
    assert prof.peak_velocity <= dense * (1 + 1e-9)
    if v_max is not None:
        assert prof.peak_velocity <= v_max * (1 + 1e-12)
    np.testing.assert_allclose(prof.final.position, distance, rtol=1e-12)
