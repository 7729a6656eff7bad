"""The plain-Python Brent root finder against scipy's ``brentq``: the same root, bit for bit."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import optimize

from flexshape.shaping._brent import brentq
from flexshape.shaping.basis import ramped_sinusoid_alphas


@settings(max_examples=100, deadline=None)
@given(st.floats(-5.0, 5.0), st.floats(0.1, 3.0), st.floats(0.0, 2.0), st.sampled_from([1e-15, 1e-12, 1e-6]))
def test_same_root_as_scipy(shift, width, tilt, xtol):
    f = lambda x: math.tanh(x - shift) + tilt * (x - shift) ** 3  # noqa: E731
    a, b = shift - width, shift + 1.3 * width
    assert brentq(f, a, b, xtol=xtol, rtol=1e-15) == optimize.brentq(f, a, b, xtol=xtol, rtol=1e-15)


def test_characteristic_numbers_are_scipys():
    g = lambda x: np.sin(x) - x * np.cos(x)  # noqa: E731
    ref = [2.0 * optimize.brentq(g, l * np.pi + 1e-9, l * np.pi + 0.5 * np.pi - 1e-12, xtol=1e-15, rtol=1e-15) for l in range(1, 21)]
    np.testing.assert_array_equal(ramped_sinusoid_alphas(20), ref)


def test_bad_bracket_and_no_convergence_are_refused():
    with pytest.raises(ValueError, match="different signs"):
        brentq(lambda x: x * x + 1.0, -1.0, 1.0)
    with pytest.raises(RuntimeError, match="did not converge"):
        brentq(lambda x: x**3 - 2.0, 0.0, 2.0, xtol=1e-15, rtol=1e-15, maxiter=3)
