"""The compiled Gamma solve (``shaping.prepared`` / ``shaping._solve_kernels``) against the reference path.

The reference is the step-by-step solve: the Gamma map (numba ``gamma_map_many``
or plain numpy), the Python bracket scan, ``scipy.optimize.brentq``, the numpy
fit and the Newton-polished scale factor.  The compiled path must give the
same Gamma (1e-9; in fact the same Brent steps), the same coefficients and the
same profile.
"""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from conftest import THESIS_MODES
from flexshape import shaping
from flexshape.shaping import prepared
from flexshape.shaping.objective import fit_coefficients
from flexshape.shaping.peaks import scale_factor
from flexshape.validate import InputError

MODES = st.lists(st.floats(0.5, 60.0), min_size=1, max_size=3)


def _reference_segment(problem, t_s, engine):
    """Gamma root, raw coefficients, SF and exact Gamma by the reference path."""
    sol = shaping.solve_gamma(problem, t_s, engine=engine)
    coeffs = fit_coefficients(problem, sol.gamma * t_s)
    sf, _ = scale_factor(problem.basis, coeffs, exact=True)
    exact = float(problem.basis.gamma_from_fit(np.atleast_1d(sf), np.atleast_1d(coeffs @ problem.basis.travel_moment()))[0])
    return sol.gamma, coeffs, float(sf), exact


def _check_segment(problem, t_s):
    fast = prepared.solve_segment(problem, t_s)
    for engine in ("numba", "numpy"):
        root, coeffs, sf, exact = _reference_segment(problem, t_s, engine)
        np.testing.assert_allclose(fast.gamma, root, rtol=1e-9)
        np.testing.assert_allclose(fast.exact_gamma, exact, rtol=1e-9)
        np.testing.assert_allclose(fast.scale_factor, sf, rtol=1e-9)
        np.testing.assert_allclose(fast.coefficients / fast.scale_factor, coeffs / sf, rtol=1e-9, atol=1e-9 * np.max(np.abs(coeffs / sf)))
    # the compiled map sums in the numba map's order: Brent takes the very same steps
    assert fast.gamma == shaping.solve_gamma(problem, t_s, engine="numba").gamma


@pytest.mark.parametrize("basis, rho, t_s", [("ramped-sinusoid", 0.435, 2 * np.sqrt(6 / 45)), ("versine", 2.5, 6 / 45)])
def test_compiled_solve_matches_reference_at_thesis_defaults(basis, rho, t_s):
    _check_segment(shaping.make_problem(basis, THESIS_MODES, rho=rho), t_s)


@given(st.sampled_from(["ramped-sinusoid", "versine"]), st.floats(0.0, 3.0), st.floats(0.05, 2.0), MODES, st.booleans(), st.integers(4, 24))
def test_compiled_solve_matches_reference_for_random_problems(basis, rho, t_s, modes, normalize, harmonics):
    try:
        problem = shaping.make_problem(basis, modes, rho=rho, normalize=normalize, harmonics=harmonics)
        _reference_segment(problem, t_s, "numba")
    except shaping.ShapingError:
        with pytest.raises(shaping.ShapingError):
            prepared.solve_segment(problem, t_s)
        return
    _check_segment(problem, t_s)


def _sampled(profile, n=3001):
    t = np.linspace(-0.05, profile.duration + 0.05, n)
    return t, profile.at(t), profile.exact_at(t)


def _assert_same_profile(fast, ref):
    np.testing.assert_allclose(fast.info.gamma, ref.info.gamma, rtol=1e-9)
    np.testing.assert_allclose(fast.duration, ref.duration, rtol=1e-9)
    np.testing.assert_allclose(fast.peak_velocity, ref.peak_velocity, rtol=1e-9)
    np.testing.assert_allclose(fast.info.coefficients, ref.info.coefficients, rtol=1e-9, atol=1e-9)
    t = np.linspace(0.0, ref.duration, 1001)
    for a, b in zip(fast.exact_at(t), ref.exact_at(t), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-8, atol=1e-8 * np.max(np.abs(b)))


@pytest.mark.parametrize("engine", ["numba", "numpy"])
def test_compiled_profiles_match_the_reference_path(engine):
    rs = shaping.ramped_sinusoid(6.0, 45.0, THESIS_MODES, rho=0.435)
    _assert_same_profile(rs, shaping.ramped_sinusoid(6.0, 45.0, THESIS_MODES, rho=0.435, engine=engine))
    vs = shaping.versine(6.0, 45.0, THESIS_MODES, 6.0, rho=2.5)
    _assert_same_profile(vs, shaping.versine(6.0, 45.0, THESIS_MODES, 6.0, rho=2.5, engine=engine))


@given(st.floats(0.5, 20.0), st.floats(5.0, 120.0), st.floats(0.0, 2.0), MODES)
def test_compiled_ramped_sinusoid_matches_reference(distance, a_max, rho, modes):
    try:
        ref = shaping.ramped_sinusoid(distance, a_max, modes, rho=rho, engine="numba")
    except shaping.ShapingError:
        with pytest.raises(shaping.ShapingError):
            shaping.ramped_sinusoid(distance, a_max, modes, rho=rho)
        return
    _assert_same_profile(shaping.ramped_sinusoid(distance, a_max, modes, rho=rho), ref)


def test_unknown_engine_names_the_value():
    problem = shaping.make_problem("ramped-sinusoid", THESIS_MODES)
    with pytest.raises(InputError, match="engine must be"):
        shaping.solve_gamma(problem, 0.7, engine="fortran")


@given(st.sampled_from(["ramped-sinusoid", "versine"]), st.lists(st.floats(-2.0, 2.0), min_size=20, max_size=20))
def test_compiled_velocity_peak_bound_is_the_reference(basis, coeffs):
    """The same bound to rounding, and still a bound: above the velocity on a grid 64 times finer than the coarse one."""
    b = shaping.get_basis(basis)
    c = np.array(coeffs)
    fast, ref = prepared.compiled_velocity_peak_bound(b, c), shaping.velocity_peak_bound(b, c)
    np.testing.assert_allclose(fast, ref, rtol=1e-13, atol=1e-300)
    fine = float(np.max(np.abs(b.integral(np.linspace(0.0, 1.0, 2048 * 64 + 1)) @ c)))
    assert fast >= fine * (1.0 - 4.0 * np.finfo(float).eps)  # a peak at tau = 1 is a sample: both sides round
