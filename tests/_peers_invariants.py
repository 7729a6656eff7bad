"""Invariants every rest-to-rest profile must satisfy (shared by the peers tests)."""

import numpy as np


def check_profile(p, distance, a_max, v_max=None, rtol=1e-9):
    """Starts at rest at 0, ends at rest at ``distance``, respects a_max and v_max."""
    start = p.at(0.0)
    assert start.position == 0.0 and abs(start.velocity) <= 1e-12 * max(1.0, abs(distance))
    end = p.final
    np.testing.assert_allclose(end.position, distance, rtol=rtol, atol=0)
    scale = np.sqrt(abs(distance) * a_max)  # bang-bang peak velocity, rad/s
    assert abs(end.velocity) <= 1e-9 * scale
    np.testing.assert_allclose(p.distance, distance, rtol=rtol, atol=0)
    assert p.peak_acceleration <= a_max * (1 + 1e-12)
    if v_max is not None:
        assert p.peak_velocity <= v_max * (1 + 1e-12)
    # a dense check that the reported peaks are real bounds
    t = np.linspace(0.0, p.duration, 2001)
    pt = p.at(t)
    assert np.max(np.abs(pt.acceleration)) <= p.peak_acceleration * (1 + 1e-12) + 1e-12
    assert np.max(np.abs(pt.velocity)) <= p.peak_velocity * (1 + 1e-12) + 1e-12
