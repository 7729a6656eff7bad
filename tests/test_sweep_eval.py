"""The thesis evaluator's wiring to the agreed profile/robot API, with stand-in modules.

The real ``families`` rows, ``metrics``, ``modes``, ``robot``, ``shaping`` and
``spectra`` modules are built elsewhere; here small stand-ins with the agreed
signatures check that :func:`flexshape.sweep_eval.evaluate_chunk` calls them
as agreed, batches the simulation, and records a profile that cannot be built
as a failed point.
"""

from __future__ import annotations

import math
import sys
import types
from dataclasses import dataclass

import numpy as np
import pytest

from flexshape.study.sweep import evaluate as sweep_eval
from flexshape.study.sweep.runner import run_sweep
from flexshape.study.sweep.store import read_results
from flexshape.study.sweep.grid import GridPoint, thesis_spec
from flexshape.validate import InputError


@dataclass(frozen=True)
class FakeRobot:
    k: float = 2.848


@dataclass(frozen=True)
class FakeMetrics:
    actuation_time: float
    settling_time: float
    total_move_time: float
    peak_residual_acceleration: float
    final_link_error: float
    torque_saturated: bool
    settled: bool


class FakeProfile:
    def __init__(self, name, a_max, rho, v_max, options):
        self.duration = 1.8 + rho / 10 + 1 / a_max
        self.info = types.SimpleNamespace(gamma=self.duration / 1.5, solver_status="optimal")
        self.args = (name, a_max, rho, v_max, options)


@pytest.fixture
def agreed_api(monkeypatch):
    """Install stand-ins for the agreed modules; return the list of batch sizes simulated."""
    batches = []

    def get_profile(name, distance, a_max, *, v_max=None, modes_rad_s=None, rho=None, **options):
        assert distance == 6.0 and len(modes_rad_s) == 2
        if rho > 0.35:
            raise InputError(f"no solution for rho={rho:g}")
        return FakeProfile(name, a_max, rho, v_max, options)

    def evaluate_profiles(profiles, robot=None, *, threshold=0.3):
        assert isinstance(robot, FakeRobot) and threshold == 0.3
        batches.append(len(profiles))
        return [FakeMetrics(p.duration, 0.05, p.duration + 0.05, 0.4, 1e-4, False, True) for p in profiles]

    stand_ins = {
        "plants.arm.metrics": {"evaluate_profiles": evaluate_profiles},
        "plants.arm.modes": {"default_modes_rad_s": lambda robot: np.array([20.0, 60.0])},
        "plants.arm.model": {"load_robot": lambda path=None: FakeRobot()},
        "shaping.objective": {"frequency_points": lambda modes, band, points: np.linspace(1 - band, 1 + band, points)},
        "shaping.spectra": {"average_magnitude": lambda profile, freqs: float(len(freqs))},
    }
    for name, attrs in stand_ins.items():
        module = types.ModuleType(f"flexshape.{name}")
        module.__dict__.update(attrs)
        monkeypatch.setitem(sys.modules, f"flexshape.{name}", module)
    import flexshape.families.table

    monkeypatch.setattr(flexshape.families.table, "get_profile", get_profile)
    monkeypatch.setattr(flexshape.families.table, "family_names", lambda: ["bang-bang", "ramped-sinusoid", "versine"])
    return batches


def test_evaluate_chunk_batches_and_records_failures(agreed_api):
    choice = sweep_eval.load_robot_choice()
    spec = thesis_spec(a_max=(30.0, 40.0), rho=(0.1, 0.2, 0.4), robot=choice.robot, robot_id=choice.robot_hash)
    points = list(spec.points())
    results = sweep_eval.evaluate_chunk(spec, points)
    assert [r.point for r in results] == points
    assert agreed_api == [sum(p.rho < 0.35 for p in points)]  # one batch for the buildable ones
    by_point = {r.point: r for r in results}
    bad = by_point[GridPoint("versine", 30.0, 0.4)]
    assert bad.status == "failed" and bad.error == "InputError: no solution for rho=0.4"
    ok = by_point[GridPoint("versine", 30.0, 0.1)]
    assert ok.status == "ok" and ok.solver_status == "optimal" and ok.settled is True
    assert ok.average_magnitude == 11.0 and ok.gamma == pytest.approx(ok.actuation_time / 1.5)
    assert ok.total_move_time == pytest.approx(ok.actuation_time + 0.05)


def test_profile_options_follow_the_thesis(agreed_api, monkeypatch):
    seen = []
    import flexshape.families.table

    real = flexshape.families.table.get_profile
    monkeypatch.setattr(flexshape.families.table, "get_profile", lambda *a, **k: seen.append((a, k)) or real(*a, **k))
    spec = thesis_spec(a_max=(30.0,), rho=(0.1,), robot=FakeRobot(), robot_id="r")
    sweep_eval.evaluate_chunk(spec, list(spec.points()))
    kw = {a[0]: k for a, k in seen}
    assert kw["ramped-sinusoid"]["v_max"] is None and kw["ramped-sinusoid"]["band"] == 0.10
    assert kw["versine"]["v_max"] == 6.0 and kw["versine"]["band"] == 0.05
    assert all(k["points"] == 11 for k in kw.values())


def test_run_sweep_with_the_thesis_evaluator(agreed_api, tmp_path):
    choice = sweep_eval.load_robot_choice()
    spec = thesis_spec(a_max=(30.0, 35.0), rho=(0.1, 0.2, 0.3, 0.4), robot=choice.robot, robot_id=choice.robot_hash)
    result = run_sweep(spec, tmp_path / "s.sqlite", workers=1, chunk_size=8)
    assert (result.points_done, result.points_failed) == (16, 4)
    assert all(math.isfinite(r.total_move_time) for r in read_results(tmp_path / "s.sqlite") if r.status == "ok")


def test_preflight_refuses_a_missing_family(agreed_api, monkeypatch, tmp_path):
    import flexshape.families.table

    monkeypatch.setattr(flexshape.families.table, "family_names", lambda: ["bang-bang", "versine"])
    spec = thesis_spec(a_max=(30.0,), rho=(0.1,), robot=FakeRobot(), robot_id="r")
    with pytest.raises(InputError, match="profile family ramped-sinusoid not available"):
        run_sweep(spec, tmp_path / "s.sqlite", workers=1)
    assert not (tmp_path / "s.sqlite").exists()


def test_preflight_refuses_a_missing_module(agreed_api, monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "flexshape.shaping.spectra", None)  # makes the import fail
    spec = thesis_spec(a_max=(30.0,), rho=(0.1,), robot=FakeRobot(), robot_id="r")
    with pytest.raises(InputError, match="needs flexshape.shaping.spectra"):
        run_sweep(spec, tmp_path / "s.sqlite", workers=1)
