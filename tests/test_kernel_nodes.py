"""The shaped profiles' kernel nodes by angle addition (shaping/_kernel_nodes.py) against the direct closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from flexshape.shaping import _kernel_nodes as kn
from flexshape.shaping.basis import get_basis

MODES = [3.63, 16.72]
#: Of the largest value of each shape sum on the grid: the rearranged sums round a few units of their largest term apart.
REL = 1e-13


@pytest.mark.parametrize("name", ["ramped-sinusoid", "versine"])
@pytest.mark.parametrize("harmonics", [1, 4, 20])
def test_the_form_at_the_nodes_is_the_direct_closed_form(name, harmonics):
    basis = get_basis(name, harmonics)
    rng = np.random.default_rng(harmonics)
    b = rng.standard_normal(harmonics) * (1.0 + np.arange(harmonics)) ** -1.0
    form = kn.trig_form(basis, b)
    pieces = 37
    half = 0.5 / pieces
    mid = (np.arange(pieces) + 0.5) / pieces
    x = np.cos(np.pi * (np.arange(12) + 0.5) / 12)
    fast = kn.form_at_nodes(form, basis.poles, mid, half, x)
    tau = mid[None, :] + half * x[:, None]
    direct = [shape @ b for shape in basis.shapes(tau)]
    for row in range(3):
        scale = float(np.max(np.abs(direct[row])))
        assert scale > 0.0
        np.testing.assert_allclose(fast[row], direct[row], rtol=0.0, atol=REL * scale)


@pytest.mark.parametrize(
    ("name", "kw"),
    [("ramped-sinusoid", {"rho": 0.435}), ("versine", {"v_max": 6.0, "rho": 2.5}), ("versine", {"rho": 2.5}), ("versine-per-segment", {})],
    ids=["ramped", "versine-coast", "versine", "per-segment"],
)
def test_the_kernel_nodes_are_the_profiles_exact_values(name, kw):
    from flexshape.families.table import get_profile
    from flexshape.shaping.segments import versine_per_segment

    if name == "versine-per-segment":  # two segments tuned to the modes at either end, a coast between
        profile = versine_per_segment(6.0, 45.0, MODES, [3.96, 13.91], 6.0)
    else:
        profile = get_profile(name, 6.0, 45.0, modes_rad_s=MODES, **kw)
    kernel = profile.kernel()
    assert kernel is not None
    # the kernel interpolates its nodes: at each piece's Chebyshev nodes it is the exact profile to the kernel's accuracy
    breaks = kernel.breaks
    x = np.cos(np.pi * (np.arange(12) + 0.5) / 12)
    t = (0.5 * (breaks[1:] + breaks[:-1]))[None, :] + (0.5 * np.diff(breaks))[None, :] * x[:, None]
    scales = (abs(profile.distance), profile.peak_velocity, profile.peak_acceleration)
    for fast, exact, scale in zip(profile.at(t.ravel()), profile.exact_at(t.ravel()), scales, strict=True):
        np.testing.assert_allclose(fast, exact, rtol=0.0, atol=1e-13 * scale)


def test_a_piece_evaluator_of_the_wrong_kind_or_shape_is_one_clear_error():
    from flexshape.profile import chebyshev_kernel
    from flexshape.validate import InputError, InputTypeError

    def evaluate(t):
        t = np.asarray(t, dtype=float)
        return t, np.ones_like(t), np.zeros_like(t)

    breaks = np.array([0.0, 1.0])
    with pytest.raises(InputTypeError, match="evaluate_pieces must be a function"):
        chebyshev_kernel(evaluate, breaks, 10.0, 1.0, evaluate_pieces="nodes")
    with pytest.raises(InputError, match=r"evaluate_pieces must give 3 arrays of shape \(12, 7\) here, got an array of shape \(3, 7, 12\)"):
        chebyshev_kernel(evaluate, breaks, 10.0, 1.0, evaluate_pieces=lambda mid, half, x: evaluate(np.add.outer(mid, half * x)))
    good = chebyshev_kernel(evaluate, breaks, 10.0, 1.0, evaluate_pieces=lambda mid, half, x: evaluate(mid[None, :] + half * x[:, None]))
    plain = chebyshev_kernel(evaluate, breaks, 10.0, 1.0)
    np.testing.assert_allclose(good.coefficients, plain.coefficients, rtol=0.0, atol=1e-15)
