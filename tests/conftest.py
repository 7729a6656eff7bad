"""Shared fixtures: the thesis move and modes, and hypothesis settings."""

import itertools
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "flexshape",
    deadline=None,
    max_examples=int(os.environ.get("FLEXSHAPE_HYPOTHESIS_EXAMPLES", "25")),
    suppress_health_check=[HealthCheck.too_slow],
    # .ci/run draws the same examples on every run, so a landing never hangs on a lucky draw;
    # local runs keep drawing new ones (and keep failures in .hypothesis/).
    derandomize=os.environ.get("FLEXSHAPE_HYPOTHESIS_DERANDOMIZE") == "1",
)
settings.load_profile("flexshape")

#: Linearised closed-loop modes of the thesis robot at theta = (0, 0), rad/s.
THESIS_MODES = (3.629, 16.726)


@pytest.fixture
def thesis_modes():
    return np.array(THESIS_MODES)


def exact_peak_abs(fn, t_end: float, n: int = 20001, breaks=()) -> float:
    """``max |fn(t)|`` on [0, t_end]: ``n`` grid points per piece, then a bounded scalar search."""
    from scipy.optimize import minimize_scalar

    edges = np.unique(np.concatenate([[0.0, t_end], np.asarray(breaks, dtype=float)]))
    t = np.concatenate([np.linspace(a, b, n) for a, b in itertools.pairwise(edges)])
    n = t.size
    vals = np.abs(fn(t))
    k = int(np.argmax(vals))
    lo, hi = t[max(k - 1, 0)], t[min(k + 1, n - 1)]
    res = minimize_scalar(lambda x: -abs(float(fn(np.array([x]))[0])), bounds=(lo, hi), method="bounded", options={"xatol": 1e-13})
    return max(vals[k], -res.fun)


def check_rest_to_rest(profile, distance: float, a_max: float, v_max=None, *, smooth: bool = False, exact_peak: bool = False):
    """Invariants every profile must satisfy (the profile contract).

    Starts at rest at 0, ends at rest at ``distance`` and stays there, respects
    ``a_max`` and ``v_max``, and its reported peaks are true bounds.
    """
    start = profile.at(np.array([0.0]))
    assert start.position[0] == 0.0 and start.velocity[0] == 0.0
    final = profile.final
    np.testing.assert_allclose(final.position, distance, rtol=1e-9)
    vscale = max(abs(distance) / profile.duration, 1e-12)
    # absolute times carry eps * duration of rounding, which a_max turns into velocity
    roundoff = 8 * np.finfo(float).eps * a_max * profile.duration
    np.testing.assert_allclose(final.velocity, 0.0, atol=1e-10 * vscale + roundoff)
    if smooth:
        np.testing.assert_allclose(start.acceleration[0], 0.0, atol=1e-9 * a_max)
        np.testing.assert_allclose(final.acceleration, 0.0, atol=1e-9 * a_max)
    breaks = ()
    if getattr(profile.info, "coast_time", None) is not None:  # versine: accelerate, coast, decelerate
        t_f, t_c = profile.info.profile_time, profile.info.coast_time
        breaks = (t_f, t_f + t_c)
    peak_a = exact_peak_abs(lambda t: profile.at(t).acceleration, profile.duration, breaks=breaks)
    if exact_peak:
        np.testing.assert_allclose(peak_a, a_max, rtol=1e-6)
    else:
        assert peak_a <= a_max * (1 + 1e-9)
    if v_max is not None:
        peak_v = exact_peak_abs(lambda t: profile.at(t).velocity, profile.duration, breaks=breaks)
        assert peak_v <= v_max * (1 + 1e-9)
    np.testing.assert_allclose(profile.distance, distance, rtol=1e-9, atol=0)
    assert abs(final.velocity) <= 1e-9 * np.sqrt(abs(distance) * a_max)  # of the bang-bang peak velocity
    assert profile.peak_acceleration <= a_max * (1 + 1e-12)
    if v_max is not None:
        assert profile.peak_velocity <= v_max * (1 + 1e-12)
    dense = profile.at(np.linspace(0.0, profile.duration, 2001))
    assert np.max(np.abs(dense.acceleration)) <= profile.peak_acceleration * (1 + 1e-12) + 1e-12
    assert np.max(np.abs(dense.velocity)) <= profile.peak_velocity * (1 + 1e-12) + 1e-12
    after = profile.at(np.array([profile.duration + 1.0]))
    np.testing.assert_allclose(after.position, distance, rtol=1e-12)
    assert after.velocity[0] == 0.0 and after.acceleration[0] == 0.0


def run_cli(capsys, *args):
    """Run ``flexshape ARGS`` in-process: ``(exit code, stdout, stderr)``."""
    from flexshape.cli import main

    with pytest.raises(SystemExit) as exc:
        main(list(args))
        raise SystemExit(0)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err
