"""Klipper's two files, written here exactly as Klipper writes them, read and identified."""

import numpy as np
import pytest
from scipy import signal

from flexshape.identify import Format, Method, forced_response, free_decay, identify, read_measurement, write_klipper_psd, write_klipper_raw

FS = 3200.0  # the ADXL345 rate Klipper's resonance test uses


X_MODES, X_ZETA = [40.0, 100.0], [0.08, 0.06]
Y_MODES, Y_ZETA = [65.0], [0.07]


def _three_axes(duration_s, seed):
    # x rings at 40 and 100 Hz, y at 65 Hz; z carries gravity (mm/s^2) and noise
    x = forced_response(X_MODES, X_ZETA, fs=FS, duration_s=duration_s, seed=seed).channels["a"]
    y = forced_response(Y_MODES, Y_ZETA, fs=FS, duration_s=duration_s, seed=seed + 1).channels["a"]
    z = 9806.65 + np.random.default_rng(seed).normal(0.0, 20.0, x.size)
    t = 1234.5 + np.arange(x.size) / FS  # the printer's clock
    return t, np.column_stack([1000.0 * x, 800.0 * y, z])


def test_raw_capture_of_a_forced_test_is_identified(tmp_path):
    t, a = _three_axes(60.0, seed=3)
    p = write_klipper_raw(tmp_path / "raw_data_x_20261214.csv", t, a, stats="#adxl345 samples=192000 overflows=0")
    assert p.read_text().splitlines()[1] == "#time,accel_x,accel_y,accel_z"
    m = read_measurement(p)
    assert m.format is Format.KLIPPER_RAW and m.unit == "mm/s^2"
    r = identify(p, band_hz=(10.0, 200.0), max_modes=3)  # every axis summed
    assert r.method is Method.PSD
    # in the sum the 40 Hz mode sits on the 65 Hz one's skirt (each peak is fitted alone): 3 %; 1 % per axis below
    np.testing.assert_allclose([x.frequency_hz for x in r.modes], [40.0, 65.0, 100.0], rtol=0.03)
    # per axis: within 2 % and within four of the reported standard deviations (60 s gives ~30 averages)
    for channel, modes, zetas in (("accel_x", X_MODES, X_ZETA), ("accel_y", Y_MODES, Y_ZETA)):
        rc = identify(p, channel=channel, band_hz=(10.0, 200.0))
        got = np.array([x.frequency_hz for x in rc.modes])
        np.testing.assert_allclose(got, modes, rtol=0.02)
        assert np.all(np.abs(got - modes) < 4 * np.array([x.frequency_uncertainty_hz for x in rc.modes]))
        np.testing.assert_allclose([x.zeta for x in rc.modes], zetas, rtol=0.25)


def test_raw_capture_of_a_ring_down_is_fitted_as_a_decay(tmp_path):
    ring = free_decay([38.0, 91.0], [0.03, 0.02], [1500.0, 700.0], fs=FS, duration_s=1.5, seed=4).channels["a"]
    t = 50.0 + np.arange(ring.size) / FS
    a = np.column_stack([ring, 0.1 * ring, 9806.65 + np.zeros(ring.size)])
    p = write_klipper_raw(tmp_path / "raw_data_ringdown.csv", t, a)
    r = identify(p)
    assert r.method is Method.DECAY and r.details["channel"] == "accel_x"
    np.testing.assert_allclose([x.frequency_hz for x in r.modes], [38.0, 91.0], rtol=0.01)
    np.testing.assert_allclose([x.zeta for x in r.modes], [0.03, 0.02], rtol=0.10)


def test_psd_file_as_klipper_writes_it_is_identified(tmp_path):
    # Klipper's spectrum: Kaiser(6) windows of a power of two >= 0.5 s, half overlap, up to 200 Hz
    _, a = _three_axes(40.0, seed=5)
    nfft = 1 << int(FS * 0.5 - 1).bit_length()
    f, pxx = signal.welch(a.T, fs=FS, window=("kaiser", 6.0), nperseg=nfft, noverlap=nfft // 2, detrend="constant")
    keep = f < 200.0
    psd = pxx[:, keep].T
    shaper_vals = np.linspace(1.0, 0.0, int(keep.sum()))
    p = write_klipper_psd(
        tmp_path / "calibration_data_x.csv", f[keep], psd, shapers=[("zv", 40.2, shaper_vals), ("mzv", 38.8, shaper_vals)]
    )
    assert p.read_text().splitlines()[0].startswith("freq,psd_x,psd_y,psd_z,psd_xyz,shapers:,zv(40.2)")
    s = read_measurement(p)
    assert s.format is Format.KLIPPER_PSD and s.resolution_hz == pytest.approx(1.6, abs=0.05)
    r = identify(p, band_hz=(20.0, 190.0), max_modes=3)
    assert r.method is Method.PSD and r.details["channel"] == "psd_xyz"
    # 1.6 Hz bins written to 0.1 Hz, and the overlap in the sum: 3 %; 2 % per axis below
    np.testing.assert_allclose([x.frequency_hz for x in r.modes], [40.0, 65.0, 100.0], rtol=0.03)
    for channel, modes, zetas in (("psd_x", X_MODES, X_ZETA), ("psd_y", Y_MODES, Y_ZETA)):
        rc = identify(p, channel=channel, band_hz=(20.0, 190.0))
        np.testing.assert_allclose([x.frequency_hz for x in rc.modes], modes, rtol=0.02)
        np.testing.assert_allclose([x.zeta for x in rc.modes], zetas, rtol=0.25)
