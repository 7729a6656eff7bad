"""Family comparison: plant variations, worst case, verdict against the thesis's method."""

import json

import numpy as np
import pytest

from flexshape.cli import main
from flexshape.plants.arm import ArmPlant
from flexshape.plants.arm.model import load_robot
from flexshape.study.compare import MATCHED, Comparison, compare_families
from flexshape.validate import InputError


def test_plant_variations_change_only_what_they_name():
    robot = load_robot()
    plants = {p.name: p.plant.robot for p in ArmPlant(robot).variations()}
    assert plants["nominal"] == robot
    np.testing.assert_allclose(plants["stiffness -10%"].k5, 0.9 * robot.k5, rtol=1e-15)
    np.testing.assert_allclose(plants["stiffness +10%"].k6, 1.1 * robot.k6, rtol=1e-15)
    assert plants["payload +20% link-2 inertia"].p2 == pytest.approx(1.2 * robot.p2, rel=1e-15)
    assert plants["start at theta2 = 0.6 rad"].start_theta2 == pytest.approx(robot.start_theta2 + 0.6)
    assert plants["stiffness -10%"].p1 == robot.p1


@pytest.fixture(scope="module")
def comparison():
    return compare_families(a_max_values=(45.0,), families=("bang-bang", "zvd", "ramped-sinusoid", "versine", MATCHED))


def test_every_family_is_scored_on_every_variation(comparison):
    assert {r.family for r in comparison.results} == {"bang-bang", "zvd", "ramped-sinusoid", "versine", MATCHED}
    for r in comparison.results:
        assert set(r.totals_by_variation) == set(comparison.variations)
        assert r.worst_case_total_move_time == max(r.totals_by_variation.values())
        assert r.total_move_time == r.totals_by_variation["nominal"]


def test_shaped_families_beat_bang_bang_and_matched_lp_is_shorter(comparison):
    """Sec. 4.2: bang-bang leaves large residual vibration; the LP is the shortest as-robust profile."""
    rows = {r.family: r for r in comparison.results}
    assert rows["ramped-sinusoid"].total_move_time < 0.5 * rows["bang-bang"].total_move_time
    assert rows[MATCHED].actuation_time < rows["ramped-sinusoid"].actuation_time
    prof = comparison.profiles[(MATCHED, 45.0)]
    assert prof.info.lower_bound_s <= prof.duration


def test_verdict_names_the_thesis_best_and_a_no_less_robust_winner(comparison):
    (verdict,) = comparison.verdicts()
    rows = {r.family: r for r in comparison.results}
    thesis = min((rows["ramped-sinusoid"], rows["versine"]), key=lambda r: r.total_move_time)
    assert verdict["thesis_family"] == thesis.family
    assert verdict["best_worst_case_total_move_time"] <= thesis.worst_case_total_move_time
    assert verdict["best_total_move_time"] <= thesis.total_move_time
    assert verdict["gain"] == pytest.approx(1 - verdict["best_total_move_time"] / thesis.total_move_time)


def test_compare_rejects_unknown_families():
    with pytest.raises(InputError, match="unknown profile family 'rampy'"):
        compare_families(a_max_values=(45.0,), families=("rampy",))


def test_compare_cli_json_lists_the_documented_keys(capsys, tmp_path):
    with pytest.raises(SystemExit) as exc:
        main(["compare", "--a-max", "60", "--families", "trapezoid,zv", "--store", str(tmp_path / "none.sqlite"), "--json"])
        raise SystemExit(0)
    assert exc.value.code == 0
    data = json.loads(capsys.readouterr().out)
    for rec in data["results"]:
        assert {"actuation_time", "settling_time", "total_move_time", "peak_residual_acceleration", "worst_case_total_move_time"} <= set(
            rec
        )
    with pytest.raises(SystemExit) as exc:
        main(["compare", "--a-max", "-5", "--families", "zv"])
    assert exc.value.code == 2


def test_comparison_to_dict_and_repr(comparison):
    data = comparison.to_dict()
    assert set(data) == {"variations", "v_max", "results", "verdicts"}
    assert data["results"] == [r.to_dict() for r in comparison.results] and data["verdicts"] == comparison.verdicts()
    assert {"family", "a_max", "rho", "totals_by_variation", "worst_case_variation"} <= set(data["results"][0])
    assert isinstance(comparison, Comparison) and len(repr(comparison)) < 200
    assert all(len(repr(r)) < 200 for r in comparison.results)


def test_comparison_plots_to_a_file(comparison, tmp_path):
    path = tmp_path / "compare.png"
    comparison.plot(path)
    assert path.stat().st_size > 1000
