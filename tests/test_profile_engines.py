"""The ``"numpy"`` profile engine against the ``"compiled"`` one it stands in for.

A one-shot command builds and samples its move on numpy (no numba start-up);
every family must give the same profile there: Gamma within 1e-12 relative
(the numpy Gamma iteration differs from the compiled solve by <= 2.4e-13
measured), the samples and the JSON numbers within 1e-12 of their scale.  The
versine's fit amplifies its Gamma difference: its velocity and acceleration
differ by up to 1.4e-12 and 1.1e-11 of their peaks (measured), bounded here at 5e-11.  The kernel
evaluation itself is the same arithmetic, so it is checked bit for bit, and
:class:`~flexshape._ppoly.NumpyPPoly` is checked against scipy's ``PPoly``.
"""

import numpy as np
import pytest
from scipy.interpolate import PPoly

from conftest import THESIS_MODES
from flexshape._ppoly import NumpyPPoly
from flexshape._profile_kernels import PROFILE_ENGINES, check_engine, engine_routines
from flexshape.families.table import FAMILIES, ModeUse, get_profile
from flexshape.families.vibrations import profile_vibrations
from flexshape.profile import PiecewiseKernel, Profile, SeriesKind, from_piecewise_acceleration
from flexshape.validate import InputError

#: Cheap settings per family (the time-optimal LP with few points and coarse knots).
_CHEAP = {"time-optimal": {"points": 3, "knot_dt": 0.05}, "trapezoid": {"v_max": 6.0}}
#: Moves (distance, a_max, modes) every family is built for on both engines.
MOVES = [(6.0, 45.0, list(THESIS_MODES)), (-2.5, 20.0, [5.1, 22.0]), (1.0, 80.0, [9.0])]
REL = 1e-12
#: Per family, the bound on the samples' and record's differences relative to their scale (measured maxima in the docstring).
SAMPLE_REL = {"versine": 5e-11}


def _pair(name, distance, a_max, modes):
    row = FAMILIES[name]
    kw = dict(_CHEAP.get(name, {}))
    if row.modes is not ModeUse.UNUSED:
        kw["modes_rad_s"] = modes
    built = {engine: get_profile(name, distance, a_max, engine=engine, **kw) for engine in PROFILE_ENGINES}
    return built["compiled"], built["numpy"]


def _close(a, b, scale, what, rel=REL):
    np.testing.assert_allclose(a, b, rtol=rel, atol=rel * max(scale, 1e-300), err_msg=what)


@pytest.mark.parametrize("move", MOVES, ids=["thesis", "mirrored", "fast"])
@pytest.mark.parametrize("name", list(FAMILIES))
def test_every_family_is_the_same_profile_on_both_engines(name, move):
    compiled, fast = _pair(name, *move)
    assert compiled.engine == "compiled" and fast.engine == "numpy"
    assert fast.kind == compiled.kind == name
    gamma_c, gamma_n = getattr(compiled.info, "gamma", None), getattr(fast.info, "gamma", None)
    if gamma_c is not None:
        assert abs(gamma_n - gamma_c) <= REL * gamma_c  # measured: <= 4e-14 relative
    for attr in ("duration", "distance", "peak_acceleration", "peak_velocity"):
        _close(getattr(fast, attr), getattr(compiled, attr), abs(getattr(compiled, attr)), attr)
    rel = SAMPLE_REL.get(name, REL)
    a, b = compiled.sample(2000.0), fast.sample(2000.0)
    assert a.t.size == b.t.size
    for x, y, scale in zip(
        (a.position, a.velocity, a.acceleration),
        (b.position, b.velocity, b.acceleration),
        (abs(compiled.distance), compiled.peak_velocity, compiled.peak_acceleration),
        strict=True,
    ):
        _close(y, x, scale, name, rel)
    rec_c, rec_n = compiled.to_dict(), fast.to_dict()
    assert rec_c.keys() == rec_n.keys()
    for key, value in rec_c.items():
        if isinstance(value, float):
            _close(rec_n[key], value, max(abs(value), abs(compiled.distance)), key, rel)
        elif isinstance(value, list) and value and isinstance(value[0], float):
            _close(np.array(rec_n[key]), np.array(value), float(np.max(np.abs(value))), key, rel)
        elif key == "segments":  # a coast of rounding length (the two segments meet) may appear on either engine
            real = lambda segs: [x for x in segs if x["kind"] != "coast" or x["duration"] > REL * compiled.duration]  # noqa: E731
            assert [x["kind"] for x in real(rec_n[key])] == [x["kind"] for x in real(value)]
            _close([x["duration"] for x in real(rec_n[key])], [x["duration"] for x in real(value)], compiled.duration, key, rel)
        else:
            assert rec_n[key] == value, key


@pytest.mark.parametrize("name", ["ramped-sinusoid", "versine", "zvd", "bang-bang"])
def test_the_engines_evaluate_a_kernel_bit_for_bit(name):
    compiled, _ = _pair(name, *MOVES[0])
    fast = compiled.with_engine("numpy")  # the same kernel, evaluated in numpy
    assert fast.kernel is compiled.kernel
    t = np.linspace(-0.1, compiled.duration + 0.1, 6001)
    rng = np.random.default_rng(3)
    shuffled = rng.uniform(-0.1, compiled.duration + 0.1, 500)
    special = np.array([np.nan, -0.0, 0.0, compiled.duration, np.inf, -np.inf])
    for times in (t, shuffled, t.reshape(6001, 1)[::5], special):
        for x, y in zip(compiled.at(times), fast.at(times), strict=True):
            np.testing.assert_array_equal(x, y)
            assert np.shape(x) == np.shape(y)
    for s in (0.0, 0.3 * compiled.duration, compiled.duration, compiled.duration + 1.0, -1.0):
        assert [float(x) for x in compiled.at(s)] == [float(x) for x in fast.at(s)]


def test_vibrations_agree_on_both_engines():
    compiled, fast = _pair("ramped-sinusoid", *MOVES[0])
    rc = profile_vibrations(compiled, list(THESIS_MODES), [0.028, 0.065], band=0.1, a_max=45.0)
    rn = profile_vibrations(fast, list(THESIS_MODES), [0.028, 0.065], band=0.1, a_max=45.0)
    assert rn.bang_bang_duration_s == rc.bang_bang_duration_s
    for mc, mn in zip(rc.modes, rn.modes, strict=True):
        for key, value in mc.to_dict().items():
            assert mn.to_dict()[key] == pytest.approx(value, rel=1e-10, abs=1e-12), key


def _random_ppoly(rng, pieces, order):
    breaks = np.concatenate([[0.0], np.cumsum(rng.uniform(0.05, 1.0, pieces))])
    return rng.normal(size=(order, pieces)), breaks


@pytest.mark.parametrize("seed", range(6))
def test_numpy_ppoly_matches_scipy(seed):
    rng = np.random.default_rng(seed)
    coeffs, breaks = _random_ppoly(rng, int(rng.integers(1, 12)), int(rng.integers(1, 5)))
    ours, ref = NumpyPPoly(coeffs, breaks), PPoly(coeffs, breaks, extrapolate=False)
    t = np.concatenate([np.linspace(-0.5, breaks[-1] + 0.5, 997), breaks])
    for a, b in ((ours, ref), (ours.antiderivative(), ref.antiderivative()), (ours.derivative(), ref.derivative())):
        np.testing.assert_allclose(a(t), b(t), rtol=1e-13, atol=1e-13 * float(np.nanmax(np.abs(b(t)))))
        np.testing.assert_array_equal(np.isnan(a(t)), np.isnan(b(t)))
    twice = ours.antiderivative().antiderivative()
    np.testing.assert_allclose(twice.c, ref.antiderivative().antiderivative().c, rtol=1e-12, atol=1e-12 * float(np.max(np.abs(twice.c))))
    roots_ref = ref.roots(discontinuity=False, extrapolate=False)
    roots_ref = np.sort(roots_ref[np.isfinite(roots_ref)])
    np.testing.assert_allclose(ours.roots(), roots_ref, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_piecewise_profiles_agree_on_both_engines(seed):
    rng = np.random.default_rng(10 + seed)
    coeffs, breaks = _random_ppoly(rng, int(rng.integers(2, 9)), int(rng.integers(1, 4)))
    a = from_piecewise_acceleration("poly", breaks, coeffs)
    b = from_piecewise_acceleration("poly", breaks, coeffs, engine="numpy")
    for attr in ("duration", "distance", "peak_acceleration", "peak_velocity"):
        _close(getattr(b, attr), getattr(a, attr), max(abs(getattr(a, attr)), 1.0), attr)
    t = np.linspace(0.0, a.duration, 2001)
    for x, y, scale in zip(a.at(t), b.at(t), (max(abs(a.distance), 1.0), a.peak_velocity, a.peak_acceleration), strict=True):
        _close(y, x, scale, "samples")


def test_an_unknown_engine_is_refused_naming_the_choices():
    with pytest.raises(InputError, match="engine must be one of 'compiled', 'numpy', got 'numba'"):
        check_engine("numba")
    with pytest.raises(InputError, match="engine must be one of"):
        get_profile("bang-bang", 6.0, 45.0, engine="fast")
    with pytest.raises(InputError, match="engine must be one of"):
        engine_routines(3)  # type: ignore[arg-type]
    prof = get_profile("bang-bang", 6.0, 45.0)
    with pytest.raises(InputError, match="engine must be one of"):
        prof.with_engine("gpu")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="engine must be one of"):
        Profile("x", 1.0, 1.0, 1.0, 1.0, prof.evaluate, engine="scipy")  # type: ignore[arg-type]


def test_the_engine_survives_mirroring_and_renaming():
    fast = get_profile("versine", -6.0, 45.0, v_max=6.0, modes_rad_s=list(THESIS_MODES), engine="numpy")
    assert fast.engine == "numpy"
    assert fast.scaled(-1.0).engine == "numpy" and fast.renamed("other").engine == "numpy"
    assert fast.with_engine("numpy") is fast and fast.with_engine("compiled").engine == "compiled"


@pytest.mark.parametrize("terms", [1, 2, 3, 12])
def test_chebyshev_pieces_with_zero_leading_terms_agree_bit_for_bit(terms):
    # the compiled Clenshaw starts two steps in when the top coefficient is nonzero (zero and -0.0 tops take the full
    # path) and runs a piece of few samples two at a time: the numpy engine's numbers either way
    rng = np.random.default_rng(terms)
    pieces = 7
    coefficients = rng.standard_normal((3, terms, pieces))
    coefficients[0, -1, 1] = 0.0
    coefficients[1, -1, 2] = -0.0
    coefficients[2, -1, 3:5] = 0.0
    breaks = np.concatenate([[0.0], np.cumsum(rng.uniform(0.1, 0.3, pieces))])
    kernel = PiecewiseKernel(SeriesKind.CHEBYSHEV, breaks, coefficients, 1.0, rng.standard_normal((2, 3)))
    for count in (3001, 301, 97, 40, 9):  # from about 200 samples a piece (passes across them) to 1 (two at a time, and a single)
        t = np.linspace(-0.05, breaks[-1] + 0.05, count)
        for engine_out in (kernel.many(t, "compiled"), kernel.many(t, "numpy")):
            assert all(np.all(np.isfinite(x)) for x in engine_out)
        for x, y in zip(kernel.many(t, "compiled"), kernel.many(t, "numpy"), strict=True):
            assert x.tobytes() == y.tobytes(), count
