"""Readers: each file format, the format told from its header, and every class of bad data named."""

import warnings

import numpy as np
import pytest

from flexshape.identify import (
    Format,
    Spectrum,
    TimeSeries,
    detect_format,
    forced_response,
    identify,
    read_csv,
    read_klipper_psd,
    read_klipper_raw,
    read_measurement,
    write_klipper_psd,
    write_klipper_raw,
)
from flexshape.validate import InputError


def _raw_rows(n=400, fs=3200.0):
    t = 100.0 + np.arange(n) / fs  # Klipper's times are the printer's clock, not from 0
    a = np.column_stack([1000 * np.sin(2 * np.pi * 50 * t), 500 * np.cos(2 * np.pi * 80 * t), 9810 + np.sin(t)])
    return t, a


def test_generic_csv_takes_every_other_numeric_column(tmp_path):
    p = tmp_path / "a.csv"
    t = np.arange(200) / 100.0
    rows = "\n".join(f"{x:.3f},{np.sin(x):.5f},{np.cos(x):.5f},note" for x in t)
    p.write_text("t,ax,ay,label\n" + rows + "\n")
    ts = read_csv(p)
    assert isinstance(ts, TimeSeries) and ts.format is Format.CSV
    assert list(ts.channels) == ["ax", "ay"]
    assert ts.sample_rate_hz == pytest.approx(100.0)
    assert read_csv(p, columns=["ay"]).channels.keys() == {"ay"}
    assert len(repr(ts)) < 200


def test_generic_csv_with_another_time_column(tmp_path):
    p = tmp_path / "b.csv"
    p.write_text("time_s,acc\n" + "\n".join(f"{i / 50:.3f},{np.sin(i / 4):.4f}" for i in range(100)) + "\n")
    assert read_csv(p, time_col="time_s").channels["acc"].size == 100
    with pytest.raises(InputError, match=r"wrong header.*no time column 't'"):
        read_csv(p)


def test_klipper_raw_with_comment_lines_above_the_header(tmp_path):
    t, a = _raw_rows()
    p = write_klipper_raw(tmp_path / "raw_data_x.csv", t, a, stats="#adxl345 rate=3200 errors=0")
    lines = p.read_text().splitlines()
    assert lines[0].startswith("##") and lines[1] == "#time,accel_x,accel_y,accel_z"
    assert lines[2].count(",") == 3 and len(lines[2].split(",")[1].split(".")[1]) == 6  # %.6f
    assert detect_format(p) is Format.KLIPPER_RAW
    ts = read_klipper_raw(p)
    assert list(ts.channels) == ["accel_x", "accel_y", "accel_z"] and ts.unit == "mm/s^2"
    assert ts.sample_rate_hz == pytest.approx(3200.0, rel=1e-3)
    np.testing.assert_allclose(ts.channels["accel_z"], a[:, 2], atol=1e-6)
    assert isinstance(read_measurement(p), TimeSeries)


def test_klipper_psd_ignores_the_shaper_columns(tmp_path):
    f = np.arange(128) * 1.5625
    psd = np.column_stack([np.ones(128), 2 * np.ones(128), 3 * np.ones(128)]) * 1e-3
    p = write_klipper_psd(tmp_path / "calibration_data_x.csv", f, psd, shapers=[("zv", 50.0, np.ones(128)), ("mzv", 45.2, np.ones(128))])
    head = p.read_text().splitlines()[0]
    assert head == "freq,psd_x,psd_y,psd_z,psd_xyz,shapers:,zv(50.0),mzv(45.2)"
    assert detect_format(p) is Format.KLIPPER_PSD
    s = read_klipper_psd(p)
    assert isinstance(s, Spectrum) and list(s.psd) == ["psd_x", "psd_y", "psd_z", "psd_xyz"]
    np.testing.assert_allclose(s.psd["psd_xyz"], 6e-3)
    assert s.freq_hz[1] == pytest.approx(1.6)  # Klipper writes the frequency as %.1f


def test_size_bound_is_checked_before_reading(tmp_path):
    t, a = _raw_rows()
    p = write_klipper_raw(tmp_path / "raw.csv", t, a)
    with pytest.raises(InputError, match="bytes is over the 1000 byte bound"):
        read_measurement(p, max_bytes=1000)
    with pytest.raises(InputError, match="more than 100 data rows, over the row bound"):
        read_measurement(p, max_rows=100)


# --- bad data: each class named in the message -------------------------------------------------


def test_empty_file(tmp_path):
    p = tmp_path / "empty.csv"
    p.write_text("")
    with pytest.raises(InputError, match="the file is empty"):
        read_measurement(p)


def test_header_only(tmp_path):
    p = tmp_path / "head.csv"
    p.write_text("#time,accel_x,accel_y,accel_z\n")
    with pytest.raises(InputError, match="no data rows"):
        read_measurement(p)


def test_wrong_header(tmp_path):
    p = tmp_path / "wrong.csv"
    p.write_text("#time,ax,ay\n0.0,1,2\n0.1,1,2\n")
    with pytest.raises(InputError, match="wrong header at line 1: expected #time,accel_x,accel_y,accel_z"):
        read_klipper_raw(p)
    q = tmp_path / "wrong_psd.csv"
    q.write_text("frequency,psd\n1.0,2.0\n")
    with pytest.raises(InputError, match="wrong header at line 1: expected freq,psd_x"):
        read_klipper_psd(q)


def test_no_header_at_all(tmp_path):
    p = tmp_path / "bare.csv"
    p.write_text("0.0,1.0\n0.1,2.0\n")
    with pytest.raises(InputError, match="no header line naming the columns"):
        read_measurement(p)


def test_nan_rows_name_their_line(tmp_path):
    t, a = _raw_rows()
    p = write_klipper_raw(tmp_path / "nan.csv", t, a)
    lines = p.read_text().splitlines()
    lines[10] = lines[10].split(",")[0] + ",nan,0.0,9810.0"  # file line 11
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="NaN or missing value at line 11"):
        read_measurement(p)
    lines[10] = lines[10].split(",")[0] + ",,0.0,9810.0"  # an empty field
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="NaN or missing value at line 11"):
        read_measurement(p)


def test_non_monotonic_time_names_its_line(tmp_path):
    t, a = _raw_rows()
    t[20] = t[18]  # data row 21 = file line 22 (one header line)
    p = write_klipper_raw(tmp_path / "back.csv", t, a)
    with pytest.raises(InputError, match="time does not increase at line 22"):
        read_measurement(p)


def test_too_short_to_resolve_a_mode(tmp_path):
    t, a = _raw_rows(n=40)
    p = write_klipper_raw(tmp_path / "short.csv", t, a)
    with pytest.raises(InputError, match="40 samples is too short to resolve a mode"):
        read_measurement(p)
    ts = forced_response([20.0], [0.05], fs=500.0, duration_s=2.0)
    with pytest.raises(InputError, match="too short to resolve a mode at 1 Hz: 2 s recorded, 10 s"):
        identify(ts, method="psd")


def test_sampled_too_slowly_for_the_band():
    ts = forced_response([20.0], [0.05], fs=100.0, duration_s=30.0)
    with pytest.raises(InputError, match="sampled too slowly for the band: 100 Hz resolves up to 50 Hz"):
        identify(ts, band_hz=(5.0, 80.0))


def test_clipped_sensor_warns_by_channel(tmp_path):
    t, a = _raw_rows(n=3200)
    a[:, 0] = np.clip(a[:, 0], -700.0, 700.0)
    p = write_klipper_raw(tmp_path / "clip.csv", t, a)
    with pytest.warns(UserWarning, match="channel accel_x looks clipped: .* flat at its max 700"):
        ts = read_measurement(p)
    assert any("accel_x looks clipped" in w for w in ts.warnings)
    assert not any("accel_y" in w for w in ts.warnings)


def test_unclipped_data_does_not_warn(tmp_path):
    t, a = _raw_rows(n=3200)
    p = write_klipper_raw(tmp_path / "fine.csv", t, a)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert read_measurement(p).warnings == ()


def test_no_peak_above_the_noise():
    rng = np.random.default_rng(0)
    t = np.arange(30000) / 500.0
    ts = TimeSeries(t, {"a": rng.normal(size=t.size)})
    with pytest.raises(InputError, match="no peak above the noise floor in 1-200 Hz"):
        identify(ts, method="psd")
