"""The compiled basis shapes (shaping/_shape_kernels.py) are the numpy ``Basis.shapes``, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from flexshape.shaping._shape_kernels import compiled_shapes
from flexshape.shaping.basis import get_basis

MODES = [3.63, 16.72]


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("name", ["ramped-sinusoid", "versine"])
@pytest.mark.parametrize("harmonics", [1, 3, 20])
def test_compiled_shapes_are_the_numpy_shapes_bit_for_bit(name, harmonics):
    basis = get_basis(name, harmonics)
    rng = np.random.default_rng(harmonics)
    cases = [
        rng.random(5000),
        rng.uniform(-0.5, 1.5, (12, 40)),
        np.array([0.0, -0.0, 1.0, 0.5, 1e-300, 1 - 2**-53]),
        np.array(0.37),
        rng.uniform(-1e3, 1e3, 300),
    ]
    shapes = compiled_shapes(basis)
    for tau in cases:
        for new, ref in zip(shapes(tau), basis.shapes(tau), strict=True):
            assert _same(new, ref)


def test_shaped_profiles_evaluate_the_same_with_either_shapes():
    """One solve, its profile built for the compiled and the numba-free evaluation: the exact evaluators and kernels agree to the bit."""
    from flexshape.shaping.builders import _ramped_profile, _shape, three_phase_profile
    from flexshape.shaping.objective import make_problem

    t = np.linspace(-0.1, 2.5, 2001)
    rs = make_problem("ramped-sinusoid", MODES, 0.435)
    seg = _shape(rs, 2 * np.sqrt(6.0 / 45.0), "robust", "test")
    vs_acc, vs_dec = make_problem("versine", MODES, 2.5), make_problem("versine", [3.96, 13.91], 2.5)
    acc, dec = _shape(vs_acc, 6.0 / 60.0, "robust", "test"), _shape(vs_dec, 6.0 / 60.0, "robust", "test")
    builds = [
        lambda engine: _ramped_profile(rs, seg, 2 * np.sqrt(6.0 / 45.0), -6.0, 45.0, engine),
        lambda engine: three_phase_profile(vs_acc.basis, acc, dec, 0.3, 60.0, 6.0, 6.0, None, engine),
    ]
    for build in builds:
        fast, ref = build("compiled"), build("numpy")
        assert ref.engine == "numpy" and fast.engine == "compiled"
        for a, b in zip(fast.exact_at(t), ref.exact_at(t), strict=True):
            assert _same(a, b)
        assert _same(fast.kernel().coefficients, ref.kernel().coefficients)


def test_an_unknown_basis_keeps_its_own_shapes():
    class Other:
        harmonics = 2

        def shapes(self, tau):
            return tau, tau, tau

    other = Other()
    assert compiled_shapes(other) == other.shapes
