"""The thesis evaluator's wiring: the plant's modes, the family table and batch scoring.

A small stand-in :class:`~flexshape.plants.base.BatchPlant` records the
batches it scores; the profile builder is replaced by one that fails for
rho > 0.35, so the test can check that :func:`evaluate_chunk` batches the
buildable points, records the others as failed, and passes the thesis's
options.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
import pytest

from flexshape.plants.base import Modes, MoveMetrics
from flexshape.plants.metrics import ResidualMetric
from flexshape.study.sweep import evaluate as sweep_eval
from flexshape.study.sweep.grid import GridPoint, thesis_spec
from flexshape.study.sweep.runner import run_sweep
from flexshape.study.sweep.store import read_results
from flexshape.validate import InputError


@dataclass(frozen=True, eq=False)
class BatchCountingPlant:
    """Two modes at 20 and 60 rad/s; every move settles 0.05 s after it ends."""

    batches: list = field(default_factory=list)
    distance: float = 6.0
    metric: ResidualMetric = ResidualMetric(threshold=0.3)
    name: str = "counting"

    def modes(self, configuration=None) -> Modes:
        return Modes(np.array([20.0, 60.0]), np.array([0.01, 0.02]))

    def simulate(self, profile, *, hold_s=None):  # pragma: no cover - the evaluator uses evaluate_many
        raise AssertionError("the sweep must score a batch")

    def evaluate_many(self, profiles, *, hold_s=None) -> list[MoveMetrics]:
        assert self.metric.threshold == 0.3
        self.batches.append(len(profiles))
        return [MoveMetrics(p.duration, 0.05, p.duration + 0.05, 0.4, 1e-4, False, True) for p in profiles]

    def identity(self) -> str:
        return "counting-plant"

    def variations(self):
        return []


class FakeProfile:
    def __init__(self, name, a_max, rho, v_max, options):
        self.duration = 1.8 + rho / 10 + 1 / a_max
        self.info = SimpleNamespace(gamma=self.duration / 1.5, solver_status="optimal")
        self.args = (name, a_max, rho, v_max, options)


@pytest.fixture
def plant(monkeypatch):
    """A counting plant, and a profile builder that has no solution for rho > 0.35."""

    def get_profile(name, distance, a_max, *, v_max=None, modes_rad_s=None, rho=None, **options):
        assert distance == 6.0 and len(modes_rad_s) == 2
        if rho > 0.35:
            raise InputError(f"no solution for rho={rho:g}")
        return FakeProfile(name, a_max, rho, v_max, options)

    monkeypatch.setattr(sweep_eval, "get_profile", get_profile)
    monkeypatch.setattr(sweep_eval, "average_magnitude", lambda profile, freqs: float(len(freqs)) / 2)
    return BatchCountingPlant()


def test_evaluate_chunk_batches_and_records_failures(plant):
    spec = thesis_spec(a_max=(30.0, 40.0), rho=(0.1, 0.2, 0.4), plant=plant)
    assert spec.plant_id == "counting-plant" and spec.distance == 6.0 and spec.threshold == 0.3
    points = list(spec.points())
    results = sweep_eval.evaluate_chunk(spec, points)
    assert [r.point for r in results] == points
    assert plant.batches == [sum(p.rho < 0.35 for p in points)]  # one batch for the buildable ones
    by_point = {r.point: r for r in results}
    bad = by_point[GridPoint("versine", 30.0, 0.4)]
    assert bad.status == "failed" and bad.error == "InputError: no solution for rho=0.4"
    ok = by_point[GridPoint("versine", 30.0, 0.1)]
    assert ok.status == "ok" and ok.solver_status == "optimal" and ok.settled is True
    assert ok.average_magnitude == 11.0 and ok.gamma == pytest.approx(ok.actuation_time / 1.5)
    assert ok.total_move_time == pytest.approx(ok.actuation_time + 0.05)


def test_profile_options_follow_the_thesis(plant, monkeypatch):
    seen = []
    fake = sweep_eval.get_profile
    monkeypatch.setattr(sweep_eval, "get_profile", lambda *a, **k: seen.append((a, k)) or fake(*a, **k))
    spec = thesis_spec(a_max=(30.0,), rho=(0.1,), plant=plant)
    sweep_eval.evaluate_chunk(spec, list(spec.points()))
    kw = {a[0]: k for a, k in seen}
    assert kw["ramped-sinusoid"]["v_max"] is None and kw["ramped-sinusoid"]["band"] == 0.10
    assert kw["versine"]["v_max"] == 6.0 and kw["versine"]["band"] == 0.05
    assert all(k["points"] == 11 for k in kw.values())
    assert all(list(k["modes_rad_s"]) == [20.0, 60.0] for k in kw.values())


def test_a_spec_threshold_rescores_the_plant(plant):
    spec = thesis_spec(a_max=(30.0,), rho=(0.1,), plant=plant)
    assert sweep_eval.spec_plant(spec) is plant
    looser = type(spec)(spec.bases, spec.a_max, spec.distance, spec.plant_id, 0.5, spec.evaluator, plant)
    assert sweep_eval.spec_plant(looser).metric.threshold == 0.5


def test_run_sweep_with_the_thesis_evaluator(plant, tmp_path):
    spec = thesis_spec(a_max=(30.0, 35.0), rho=(0.1, 0.2, 0.3, 0.4), plant=plant)
    result = run_sweep(spec, tmp_path / "s.sqlite", workers=1, chunk_size=8)
    assert (result.points_done, result.points_failed) == (16, 4)
    assert all(math.isfinite(r.total_move_time) for r in read_results(tmp_path / "s.sqlite") if r.status == "ok")


def test_preflight_refuses_a_missing_family(plant, monkeypatch, tmp_path):
    monkeypatch.setattr(sweep_eval, "family_names", lambda: ["bang-bang", "versine"])
    spec = thesis_spec(a_max=(30.0,), rho=(0.1,), plant=plant)
    with pytest.raises(InputError, match="profile family ramped-sinusoid not available"):
        run_sweep(spec, tmp_path / "s.sqlite", workers=1)
    assert not (tmp_path / "s.sqlite").exists()


def test_thesis_points_equal_their_slow_paths(monkeypatch):
    """On the arm, four thesis points give the same stored numbers through the replaced paths.

    The slow paths: the reference sampled through the Chebyshev kernel and
    shifted as first written, the basis shapes in numpy, the per-segment
    versine's spectrum by quadrature.  Every field is bit for bit the same but
    three.  The average magnitude differs by the quadrature's own error (panels
    across the segment joins), at most 1e-6.  The peak residual and the final
    link error move with the reference's rounding (angle addition against the
    kernel, both within 2e-14 of the scale), measured at most 5.1e-14: 1e-12
    here, while the settling times, which a sample either passes or not, stay
    equal.
    """
    import dataclasses

    from flexshape.plants.arm import simulator
    from flexshape.shaping import builders, spectra
    from flexshape.shaping.info import SegmentTuning
    from flexshape.study.sweep.runner import build_spec

    spec = build_spec(a_max=(45.0, 70.0), rho=(0.435, 2.5))
    points = [GridPoint(b, a, r) for b in ("ramped-sinusoid", "versine") for a, r in ((45.0, 0.435), (70.0, 2.5))]
    fast = sweep_eval.evaluate_chunk(spec, points)
    monkeypatch.setattr(simulator, "reference_from_profiles", simulator.reference_from_profiles_reference)
    monkeypatch.setattr(builders, "_shapes", lambda basis, engine: basis.shapes)
    exact = spectra.profile_spectrum

    def spectrum(p, om):  # the per-segment versine by quadrature, as before its closed form
        if getattr(p.info, "tuning", None) is not SegmentTuning.PER_SEGMENT:
            return exact(p, om)
        return spectra._quadrature_transform(p, 0.0, p.duration, np.atleast_1d(om), 4000.0)

    monkeypatch.setattr(spectra, "profile_spectrum", spectrum)
    slow = sweep_eval.evaluate_chunk(spec, points)
    rounded = {"average_magnitude": 0.0, "peak_residual_acceleration": 0.0, "final_link_error": 0.0}
    for f, s in zip(fast, slow, strict=True):
        assert f.status == s.status == "ok"
        assert dataclasses.replace(f, **rounded) == dataclasses.replace(s, **rounded)
        assert f.average_magnitude == pytest.approx(s.average_magnitude, rel=1e-6)
        assert f.peak_residual_acceleration == pytest.approx(s.peak_residual_acceleration, rel=1e-12)
        assert f.final_link_error == pytest.approx(s.final_link_error, rel=1e-12)
    assert fast[2].average_magnitude != slow[2].average_magnitude  # the versine's did go through the quadrature
