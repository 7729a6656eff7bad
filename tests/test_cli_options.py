"""Option syntax: one value, a list A,B,C or a range A:B:STEP, names NAME,NAME."""

import pytest

from flexshape.cli.options import parse_list, parse_names, parse_range, parse_values
from flexshape.study.sweep.grid import grid_values
from flexshape.validate import InputError


def test_a_list_keeps_its_order_and_a_single_number_is_a_list_of_one():
    assert parse_list("--modes", "16.7, 3.6") == (16.7, 3.6)
    assert parse_values("--a-max", "45") == (45.0,)


def test_a_range_is_the_sweep_grid_with_an_inclusive_stop():
    assert parse_range("--a-max", "30:75:5") == grid_values("--a-max", 30, 75, 5)
    assert parse_values("--a-max", "30:75:15") == (30.0, 45.0, 60.0, 75.0)
    assert parse_values("--a-max", "30:70:15") == (30.0, 45.0, 60.0)
    assert parse_values("--theta2-range", "-1.57:1.57:0.0523")[:2] == (-1.57, -1.5177)


def test_names_are_split_on_commas():
    assert parse_names("--families", "bang-bang,zv") == ("bang-bang", "zv")


@pytest.mark.parametrize(
    "text, needle",
    [
        ("75:30:5", "--a-max range is reversed"),
        ("30:75:0", "--a-max step must be > 0"),
        ("30:75:-5", "--a-max step must be > 0"),
        ("30:75", "--a-max must look like A:B:STEP"),
        ("30:x:5", "--a-max must look like A:B:STEP"),
        ("30:inf:5", "--a-max range needs finite numbers"),
        ("30,x", "--a-max must look like A,B,C (a list) or A:B:STEP"),
        ("30,,45", "--a-max must look like A,B,C"),
        ("30,45:60:5", "--a-max must look like A,B,C"),
        ("", "--a-max must look like A,B,C"),
    ],
)
def test_bad_values_name_the_option_the_text_and_the_form(text, needle):
    with pytest.raises(InputError) as exc:
        parse_values("--a-max", text)
    message = str(exc.value)
    assert needle in message and repr(text) in message and "\n" not in message


def test_bad_names_and_lists_are_one_line_errors():
    with pytest.raises(InputError, match="--families must look like NAME,NAME"):
        parse_names("--families", "zv,,ei")
    with pytest.raises(InputError, match=r"--modes must look like A,B,C \(a list of numbers\), got '3,x'"):
        parse_list("--modes", "3,x")
