"""The certified bracket scan (``shaping._scan_kernels``) against the exact scan it replaces.

The certified scan skips the exact ``g`` where a cheap bound proves ``h`` is
not positive.  It must find the very same bracket, so that Brent's method
takes the same steps: the root is asserted bitwise equal to the exact scan's
and to the step-by-step numba reference.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import THESIS_MODES
from flexshape import shaping
from flexshape.shaping import _fit_bounds, _scan_kernels, _solve_kernels, prepared

MODES = st.lists(st.floats(0.5, 60.0), min_size=1, max_size=3)


def _same_solve(problem, t_s):
    try:
        ref = prepared.solve_segment_exact_scan(problem, t_s)
    except shaping.ShapingError:
        with pytest.raises(shaping.ShapingError):
            prepared.solve_segment(problem, t_s)
        return None
    fast = prepared.solve_segment(problem, t_s)
    assert fast.gamma == ref.gamma
    assert fast.exact_gamma == ref.exact_gamma and fast.scale_factor == ref.scale_factor
    np.testing.assert_array_equal(fast.coefficients, ref.coefficients)
    return fast, ref


@pytest.mark.parametrize("basis, rho, t_s", [("ramped-sinusoid", 0.435, 2 * np.sqrt(6 / 45)), ("versine", 2.5, 6 / 45)])
def test_thesis_defaults_take_the_same_steps_with_fewer_exact_evaluations(basis, rho, t_s):
    problem = shaping.make_problem(basis, THESIS_MODES, rho=rho)
    fast, ref = _same_solve(problem, t_s)
    assert fast.gamma == shaping.solve_gamma(problem, t_s, engine="numba").gamma
    assert fast.bounds > 30 and fast.evaluations <= 10 < ref.evaluations


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(["ramped-sinusoid", "versine"]), st.floats(0.0, 3.0), st.floats(0.05, 2.0), MODES, st.booleans(), st.integers(4, 24))
def test_random_problems_give_the_exact_scans_root_bit_for_bit(basis, rho, t_s, modes, normalize, harmonics):
    problem = shaping.make_problem(basis, modes, rho=rho, normalize=normalize, harmonics=harmonics)
    _same_solve(problem, t_s)


def _bound_and_exact(problem, t_f, lean):
    """The cheap fit, its error bound (the residual-free one when ``lean``, else the residual bound) and the exact fit."""
    k, c = prepared.basis_constants(problem.basis), prepared.scan_constants(problem.basis)
    n_p, n_l = problem.omega_rad_s.size, k.poles.size
    inv, a, b = np.empty((n_p, n_l)), np.empty((n_l, n_l)), np.empty(n_l)
    common = (k.kind, k.poles, c.p2, c.q, c.dinv, k.gram, k.projection, problem.omega_rad_s, problem.weights)
    fit = (problem.rho, problem.normalize, t_f, c.lam_min)
    if lean:
        err = _fit_bounds._lean_bound_fit(*common, *fit, inv, a, b, np.empty(n_l), np.empty(n_l), np.empty(n_l))
    else:
        s, cc = np.empty((n_p, n_l)), np.empty(n_p)
        err = _scan_kernels._bound_fit(*common, *fit, s, inv, cc, a, b, np.empty(n_l), np.empty(n_l))
    exact = _solve_kernels.fit_at(
        k.kind, k.poles, k.gram, k.projection, problem.omega_rad_s, problem.weights, problem.rho, problem.normalize, t_f
    )
    return b, err, exact


@pytest.mark.parametrize("lean", [False, True], ids=["residual", "residual-free"])
@settings(max_examples=40, deadline=None)
@given(st.sampled_from(["ramped-sinusoid", "versine"]), st.floats(0.0, 3.0), st.floats(0.05, 3.0), MODES, st.booleans())
def test_the_fit_error_bound_holds(lean, basis, rho, t_f, modes, normalize):
    b, err, exact = _bound_and_exact(shaping.make_problem(basis, modes, rho=rho, normalize=normalize), t_f, lean)
    if np.isfinite(err):
        assert np.linalg.norm(b - exact) <= err


@pytest.mark.parametrize("lean", [False, True], ids=["residual", "residual-free"])
@pytest.mark.parametrize("basis, rho, t_f", [("ramped-sinusoid", 0.435, 1.98), ("versine", 2.5, 0.9)])
def test_the_bound_is_tight_at_the_thesis_defaults(lean, basis, rho, t_f):
    b, err, exact = _bound_and_exact(shaping.make_problem(basis, THESIS_MODES, rho=rho), t_f, lean)
    assert np.linalg.norm(b - exact) <= err <= 1e-6 * np.linalg.norm(exact)


def test_grid_entries_are_the_exact_scans_solves():
    a_vals, rhos = [30.0, 45.0, 75.0], [0.0, 0.2, 0.435, 1.0]
    grid = shaping.solve_grid("ramped-sinusoid", THESIS_MODES, a_vals, rhos)
    for i, a in enumerate(a_vals):
        for j, rho in enumerate(rhos):
            ref = prepared.solve_segment_exact_scan(shaping.make_problem("ramped-sinusoid", THESIS_MODES, rho=rho), 2 * np.sqrt(6.0 / a))
            assert grid.gamma_root[i, j] == ref.gamma and grid.gamma[i, j] == ref.exact_gamma


@settings(max_examples=30, deadline=None)
@given(st.sampled_from(["ramped-sinusoid", "versine"]), st.floats(0.0, 3.0), st.floats(0.05, 2.0), MODES, st.booleans())
def test_the_residual_bound_scan_takes_the_same_steps(basis, rho, t_s, modes, normalize):
    problem = shaping.make_problem(basis, modes, rho=rho, normalize=normalize)
    try:
        ref = prepared.solve_segment(problem, t_s, lean=False)
    except shaping.ShapingError:
        with pytest.raises(shaping.ShapingError):
            prepared.solve_segment(problem, t_s)
        return
    fast = prepared.solve_segment(problem, t_s)
    assert fast.gamma == ref.gamma and fast.exact_gamma == ref.exact_gamma and fast.evaluations <= ref.evaluations + 2
    np.testing.assert_array_equal(fast.coefficients, ref.coefficients)


@pytest.mark.parametrize("basis, rho, t_s", [("ramped-sinusoid", 0.435, 2 * np.sqrt(6 / 45)), ("versine", 2.5, 6 / 45)])
def test_the_solves_peak_velocity_is_the_compiled_bound(basis, rho, t_s):
    problem = shaping.make_problem(basis, THESIS_MODES, rho=rho)
    seg = prepared.solve_segment(problem, t_s)
    assert seg.peak_velocity == prepared.compiled_velocity_peak_bound(problem.basis, seg.coefficients)
    np.testing.assert_allclose(seg.peak_velocity, shaping.velocity_peak_bound(problem.basis, seg.coefficients), rtol=1e-15)


@pytest.mark.parametrize("basis, velocity", [("ramped-sinusoid", None), ("versine", 6.0)])
def test_grid_entries_sharing_the_scans_sums_are_the_single_solves_with_normalisation(basis, velocity):
    a_vals, rhos = [30.0, 60.0], [0.1, 1.0, 2.5]
    grid = shaping.solve_grid(basis, THESIS_MODES, a_vals, rhos, velocity=velocity, normalize=True)
    for i in range(len(a_vals)):
        for j, rho in enumerate(rhos):
            problem = shaping.make_problem(basis, THESIS_MODES, rho=rho, normalize=True)
            ref = prepared.solve_segment(problem, grid.t_s[i])
            assert grid.gamma_root[i, j] == ref.gamma and grid.gamma[i, j] == ref.exact_gamma
