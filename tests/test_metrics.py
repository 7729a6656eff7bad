"""Residual acceleration and settling time (Sec. 4.1) on a sampled output."""

import math

import numpy as np
import pytest

from flexshape.plants.metrics import residual


def test_residual_on_a_known_signal():
    """|OB''| = 2 exp(-t) after T_f = 1 s crosses 0.3 at 1 + ln(2/0.3)."""
    t = np.arange(0, 20001) / 2000.0
    a = np.where(t < 1.0, 5.0, 2.0 * np.exp(-(t - 1.0)))
    res = residual(t, a, 1.0, threshold=0.3)
    assert res.settled and res.peak_acceleration == pytest.approx(2.0, rel=1e-12)
    assert res.settling_time == pytest.approx(math.log(2 / 0.3), abs=1e-6)
    assert residual(t, a, 1.0, threshold=3.0).settling_time == 0.0


def test_residual_not_settled_is_inf_and_flagged():
    t = np.arange(0, 4001) / 2000.0
    a = 1.0 + 0.0 * t
    res = residual(t, a, 0.5)
    assert not res.settled and math.isinf(res.settling_time)
    a = np.where(t < 1.6, 1.0, 0.0)  # drops 0.4 s before the record ends: too late to tell
    res = residual(t, a, 0.5, quiet_s=1.0)
    assert not res.settled and math.isinf(res.settling_time)


def test_too_short_a_record_cannot_be_called_settled():
    t = np.arange(0, 1201) / 2000.0  # 0.1 s after a 0.5 s profile
    res = residual(t, np.zeros_like(t), 0.5, quiet_s=1.0)
    assert not res.settled and math.isinf(res.settling_time)
    assert residual(t, np.zeros_like(t), 0.5, quiet_s=0.05).settling_time == 0.0
