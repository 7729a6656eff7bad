"""The study runs on any Plant: a sweep and a family comparison on a one-mode machine.

The machine is a rigid axis that follows the reference exactly, carrying a
payload on a lightly damped spring (one mode).  Its vibrating output is the
payload's acceleration; it is simulated by exact zero-order-hold
discretization.  Nothing in it is the thesis's arm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pytest
from scipy.linalg import expm

from flexshape.plants.base import BatchPlant, Modes, Plant, PlantVariation, Response
from flexshape.plants.evaluate import simulate_move
from flexshape.plants.metrics import ResidualMetric
from flexshape.study.compare import compare_families
from flexshape.study.sweep.grid import thesis_spec
from flexshape.study.sweep.optima import find_optima
from flexshape.study.sweep.runner import run_sweep
from flexshape.study.sweep.store import read_results


@dataclass(frozen=True)
class OneModeAxis:
    """Payload on a spring of ``omega`` rad/s and damping ``zeta`` on an axis moving ``distance`` m."""

    omega: float = 2 * math.pi * 1.3
    zeta: float = 0.05
    distance: float = 0.5
    rate_hz: float = 500.0
    hold_s: float = 20.0
    metric: ResidualMetric = ResidualMetric(threshold=0.05, unit="m/s^2")
    name: str = "one-mode axis"

    def modes(self, configuration=None) -> Modes:
        return Modes(np.array([self.omega * math.sqrt(1 - self.zeta**2)]), np.array([self.zeta]))

    def simulate(self, profile, *, hold_s=None) -> Response:
        dt = 1.0 / self.rate_hz
        t = np.arange(math.ceil((profile.duration + (self.hold_s if hold_s is None else hold_s)) * self.rate_hz) + 1) * dt
        m = int(np.searchsorted(t, profile.duration, side="right"))
        u = np.zeros(t.size)
        u[:m] = -profile.at(t[:m]).acceleration  # the base accelerates the spring's free end
        a = np.array([[0.0, 1.0, 0.0], [-(self.omega**2), -2 * self.zeta * self.omega, 1.0], [0.0, 0.0, 0.0]])
        step = expm(a * dt)
        x = np.zeros((t.size, 2))
        for k in range(t.size - 1):
            x[k + 1] = step[:2, :2] @ x[k] + step[:2, 2] * u[k]
        out = np.abs(self.omega**2 * x[:, 0] + 2 * self.zeta * self.omega * x[:, 1])  # |payload acceleration|
        return Response(t, out, x, float(profile.duration), ("deflection", "deflection_rate"), False, float(abs(x[-1, 0])))

    def identity(self) -> str:
        return f"one-mode:{self.omega!r}:{self.zeta!r}:{self.distance!r}:{self.rate_hz!r}:{self.hold_s!r}:{self.metric!r}"

    def variations(self) -> list[PlantVariation]:
        return [PlantVariation("nominal", self), PlantVariation("stiffness +10%", replace(self, omega=self.omega * math.sqrt(1.1)))]


PLANT = OneModeAxis()
A_MAX = (2.0, 3.0)


def test_the_one_mode_axis_is_a_plant_but_not_a_batch_plant():
    assert isinstance(PLANT, Plant) and not isinstance(PLANT, BatchPlant)


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    store = tmp_path_factory.mktemp("agnostic") / "sweep.sqlite"
    spec = thesis_spec(a_max=A_MAX, rho=(0.1, 0.4, 1.0, 2.5), plant=PLANT)
    return spec, run_sweep(spec, store, workers=1), store


def test_sweep_on_the_one_mode_axis_stores_every_point_and_finds_optima(swept):
    spec, result, store = swept
    assert spec.distance == PLANT.distance and spec.threshold == PLANT.metric.threshold and spec.plant_id == PLANT.identity()
    assert result.points_done == result.points_total == spec.size == 2 * 2 * 4
    results = read_results(store)
    assert len(results) == spec.size and sum(r.status == "ok" for r in results) >= spec.size - result.points_failed
    optima = find_optima(results)
    assert {(o.basis, o.a_max) for o in optima} == {(b, a) for b in ("ramped-sinusoid", "versine") for a in A_MAX}
    for o in optima:
        assert math.isfinite(o.total_move_time) and o.total_move_time == pytest.approx(o.actuation_time + o.settling_time)


def test_compare_families_on_the_one_mode_axis(swept):
    _, _, store = swept
    comp = compare_families(PLANT, (2.0,), ("bang-bang", "zv", "ramped-sinusoid", "versine"), store=store)
    rows = {r.family: r for r in comp.results}
    assert comp.variations == ["nominal", "stiffness +10%"] and set(rows) == {"bang-bang", "zv", "ramped-sinusoid", "versine"}
    bang = simulate_move(PLANT, comp.profiles[("bang-bang", 2.0)]).metrics
    assert bang.settled and bang.peak_residual_acceleration > 10 * PLANT.metric.threshold
    assert rows["bang-bang"].total_move_time == bang.total_move_time
    for name in ("zv", "ramped-sinusoid", "versine"):
        assert rows[name].settling_time < 0.5 * rows["bang-bang"].settling_time
        assert rows[name].total_move_time < rows["bang-bang"].total_move_time
    optimum = {(o.basis, o.a_max): o.rho for o in find_optima(read_results(store))}
    assert rows["ramped-sinusoid"].rho == optimum[("ramped-sinusoid", 2.0)]
    (verdict,) = comp.verdicts()
    assert verdict["thesis_family"] in ("ramped-sinusoid", "versine")
    assert verdict["best_worst_case_total_move_time"] <= verdict["thesis_worst_case_total_move_time"]
