"""Versine segments tuned for their own modes (shaping/segments.py)."""

from __future__ import annotations

import numpy as np
import pytest

from flexshape import thesis
from flexshape.families.table import get_profile
from flexshape.shaping.builders import versine
from flexshape.shaping.info import SegmentKind, SegmentTuning
from flexshape.shaping.segments import segment_tuning, versine_per_segment
from flexshape.shaping.spectra import profile_spectrum
from flexshape.validate import InputError

START = [3.6298, 16.7187]
END = [3.9584, 13.9097]


def test_equal_modes_give_the_mirrored_versine():
    per = versine_per_segment(6.0, 45.0, START, START, 6.0, rho=2.5)
    mirrored = versine(6.0, 45.0, START, 6.0, rho=2.5)
    assert per.duration == pytest.approx(mirrored.duration, rel=1e-12)
    t = np.linspace(0.0, per.duration, 401)
    np.testing.assert_allclose(per.at(t).acceleration, mirrored.at(t).acceleration, atol=1e-9 * 45.0)


@pytest.mark.parametrize("v_max", [6.0, None, 4.0])
def test_per_segment_move_is_exact_and_within_its_limits(v_max):
    p = versine_per_segment(6.0, 45.0, START, END, v_max, rho=2.5)
    end = p.at(p.duration)
    assert float(end.position) == pytest.approx(6.0, rel=1e-12)
    assert abs(float(end.velocity)) < 1e-9
    t = np.linspace(0.0, p.duration, 4001)
    x = p.at(t)
    assert np.max(np.abs(x.acceleration)) <= 45.0 * (1 + 1e-9)
    assert np.max(np.abs(x.acceleration)) >= 45.0 * (1 - 1e-3)
    if v_max is not None:
        assert np.max(np.abs(x.velocity)) <= v_max * (1 + 1e-9)


def test_segments_record_their_own_modes_and_add_up():
    p = versine_per_segment(6.0, 45.0, START, END, 6.0, rho=2.5)
    segs = p.info.segment_designs
    assert [s.kind for s in segs] == [SegmentKind.ACCELERATE, SegmentKind.COAST, SegmentKind.DECELERATE]
    assert sum(s.duration for s in segs) == pytest.approx(p.duration, rel=1e-12)
    assert segs[0].modes_rad_s == pytest.approx(START) and segs[2].modes_rad_s == pytest.approx(END)
    assert segs[0].gamma != pytest.approx(segs[2].gamma, rel=1e-3)
    rec = p.to_dict()
    assert [s["kind"] for s in rec["segments"]] == ["accelerate", "coast", "decelerate"]
    assert set(rec["segments"][0]) == {"kind", "duration", "gamma", "modes_rad_s"}
    assert p.info.tuning is SegmentTuning.PER_SEGMENT


def test_mirrored_versine_lists_its_segments_too():
    rec = versine(6.0, 45.0, START, 6.0, rho=2.5).to_dict()
    assert [s["kind"] for s in rec["segments"]] == ["accelerate", "coast", "decelerate"]
    assert rec["segments"][0]["gamma"] == rec["segments"][2]["gamma"]


def test_the_family_takes_the_tuning_as_an_enum_or_its_value():
    a = get_profile("versine", 6.0, 45.0, v_max=6.0, modes_rad_s=START, rho=2.5, segment_tuning="per-segment", end_modes_rad_s=END)
    b = get_profile(
        "versine", 6.0, 45.0, v_max=6.0, modes_rad_s=START, rho=2.5, segment_tuning=SegmentTuning.PER_SEGMENT, end_modes_rad_s=END
    )
    c = get_profile("versine", 6.0, 45.0, v_max=6.0, modes_rad_s=START, rho=2.5, segment_tuning="mirrored", end_modes_rad_s=END)
    assert a.duration == b.duration and a.kind == "versine"
    assert c.duration == pytest.approx(versine(6.0, 45.0, START, 6.0, rho=2.5).duration, rel=1e-12)
    with pytest.raises(InputError, match="segment_tuning must be one of mirrored, per-segment"):
        segment_tuning("both")


def test_per_segment_spectrum_is_the_quadrature_of_both_segments():
    p = versine_per_segment(6.0, 45.0, START, END, 6.0, rho=2.5)
    w = np.array([3.0, 14.0])
    spec = profile_spectrum(p, w)
    t = np.linspace(0.0, p.duration, 200001)
    direct = np.trapezoid(p.at(t).acceleration[None, :] * np.exp(-1j * np.outer(w, t)), t, axis=1)
    np.testing.assert_allclose(spec, direct, atol=1e-6)


def test_table_4_2_actuation_within_2_5_percent_in_both_forms():
    """Table 4.2 (v_max 6 rad/s, Sec. 4.4.1): both tunings stay within 2.5 %; per-segment is the closer."""
    mirrored_err, per_err = [], []
    for row in thesis.thesis_optima("versine"):
        m = versine(6.0, row.a_max, START, 6.0, rho=row.rho).duration
        p = versine_per_segment(6.0, row.a_max, START, END, 6.0, rho=row.rho).duration
        np.testing.assert_allclose([m, p], row.actuation_time, rtol=0.025)
        mirrored_err.append(abs(m / row.actuation_time - 1))
        per_err.append(abs(p / row.actuation_time - 1))
    assert np.mean(per_err) < np.mean(mirrored_err)


def test_profile_json_on_the_arm_lists_each_segment(capsys):
    import json

    from conftest import run_cli

    code, out, _ = run_cli(capsys, "profile", "--basis", "versine", "--a-max", "45", "--rho", "2.5", "--v-max", "6", "--json")
    assert code == 0
    segs = json.loads(out)["segments"]
    assert [s["kind"] for s in segs] == ["accelerate", "coast", "decelerate"]
    assert segs[0]["modes_rad_s"] == pytest.approx(START, rel=1e-4) and segs[2]["modes_rad_s"] == pytest.approx(END, rel=1e-4)
    assert sum(s["duration"] for s in segs) == pytest.approx(1.9363, abs=1e-4)


def test_cruise_velocity_search_solves_each_velocity_once(monkeypatch):
    """At a_max 30, rho 4 the segments at v_max overshoot the move: the search asks for some v_c again, each solved once."""
    from flexshape.shaping import segments

    solve = segments._shape
    calls = []

    def counted(problem, t_s, *args, **kwargs):
        calls.append((problem.modes_rad_s.tobytes(), t_s))
        return solve(problem, t_s, *args, **kwargs)

    monkeypatch.setattr(segments, "_shape", counted)
    p = versine_per_segment(6.0, 30.0, START, END, 6.0, rho=4.0)
    assert len(calls) > 2 and len(set(calls)) == len(calls)  # a search, and no solve repeated
    monkeypatch.setattr(segments, "_shape", solve)
    again = versine_per_segment(6.0, 30.0, START, END, 6.0, rho=4.0)
    assert again.duration == p.duration and again.info.cruise_velocity == p.info.cruise_velocity


def test_an_overshoot_that_jumps_with_the_cruise_velocity_ends_within_v_max(monkeypatch):
    """The overshoot steps from 1.1 to 1.3 at v_c = 4.8: ``overshoot * v_c`` passes v_max = 6 there without a root.

    The search must settle on the jump's lower side, where the peak (1.1 v_c) is within v_max.
    """
    from flexshape.shaping import segments

    solve, speeds = segments._shape, {}
    jump, a, vm = 4.8, 45.0, 6.0  # Brent alone ends at 4.8 + 3e-14: a peak of 6.24 rad/s

    def recorded(problem, t_s, *args, **kwargs):
        seg = solve(problem, t_s, *args, **kwargs)
        speeds[id(seg.coefficients)] = t_s * a  # a versine segment's T_s is v_c / a_max
        return seg

    def stepped(problem, seg):
        return 1.1 if speeds[id(seg.coefficients)] < jump else 1.3

    monkeypatch.setattr(segments, "_shape", recorded)
    monkeypatch.setattr(segments, "_overshoot", stepped)
    p = versine_per_segment(6.0, a, START, END, vm, rho=2.5)
    v_c = p.info.cruise_velocity
    assert jump * (1 - 2e-12) <= v_c < jump
    assert 1.1 * v_c <= vm
