"""Comparison-row construction and number formatting (smithpred.thesis.compare)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from smithpred.errors import InvalidParameterError
from smithpred.thesis.compare import (
    claim_row,
    fmt,
    format_poly,
    format_roots,
    number_row,
    poly_json,
    poly_row,
    printed_tolerance,
    roots_json,
)
from smithpred.thesis.result import ComparisonRow, DataTable


def test_printed_tolerance_is_half_a_unit_of_the_last_digit():
    assert printed_tolerance("3.68") == pytest.approx(0.005)
    assert printed_tolerance("−0.4594") == pytest.approx(0.00005)
    assert printed_tolerance("3") == pytest.approx(0.5)


def test_number_row_matches_when_ours_rounds_to_the_printed_value():
    # 2.3.2: b = Q'(0)e + c/e = 3.6834375 (closed form), printed 3.68
    assert number_row("b", "3.68", 3.6834375, why="x").status == "match"
    row = number_row("b", "3.68", 3.6884, why="because")
    assert (row.status, row.note) == ("differs", "because")


def test_number_row_relative_tolerance_and_notes():
    row = number_row("t", "8.46", 8.6, rel_tol=0.03, why="w", note="n", unit=" s")
    assert (row.status, row.note, row.thesis, row.smithpred) == ("match", "n", "8.46 s", "8.6 s")
    assert number_row("t", "8.46", 8.8, rel_tol=0.03, why="w").status == "differs"
    assert number_row("t", "1.0", float("nan"), why="w").status == "differs"


def test_poly_row_compares_every_coefficient_at_its_precision():
    # thesis 2.3.1 (a = 1): C0 numerator 2.2s + 1
    assert poly_row("n", "2.2s + 1", ["2.2", "1"], [2.2, 1.0], why="w").status == "match"
    # 2.3.3's printed factorisation multiplies out to a constant term 3.464, N_T(0) = 3
    row = poly_row("n", "p", ["5.117", "5.336", "8.599", "3.464"], [5.117, 5.356, 8.6, 3.0],
                   why="w")
    assert row.status == "differs"
    assert poly_row("n", "p", ["1", "2"], [1.0, 2.0, 3.0], why="w").status == "differs"


def test_differs_rows_must_say_why_and_status_is_checked():
    with pytest.raises(InvalidParameterError, match="note"):
        ComparisonRow("q", "1", "2", "differs")
    with pytest.raises(InvalidParameterError, match="status"):
        ComparisonRow("q", "1", "2", "maybe", "x")
    assert claim_row("q", "t", "o", False, why="reason").note == "reason"
    assert claim_row("q", "t", "o", True, why="reason", note="ok").note == "ok"


def test_formatting():
    assert format_poly([5.4334375, 6.146875, 2.296875]) == "5.433s² + 6.147s + 2.297"
    assert format_poly([1.0, -1.1834375, -0.459375]) == "s² − 1.183s − 0.4594"
    assert format_poly([1.0, 0.0, 0.0]) == "s²"
    assert fmt(-0.2) == "−0.2"
    assert fmt(float("inf")) == "∞"
    assert format_roots([-1 + 2j, -1 - 2j, -3]) == "−3, −1 ± 2j"


def test_poly_json_is_monic_descending_and_trims_leading_zeros():
    out = poly_json([0.0, 4.0, 2.0], [2.0, 1.0, 0.0])
    assert out == {"num": [2.0, 1.0], "den": [1.0, 0.5, 0.0]}
    assert roots_json([-1 + 1j, -1 - 1j, -2.0]) == [-2.0, [-1.0, -1.0], [-1.0, 1.0]]


@given(st.floats(min_value=-1e5, max_value=1e5, allow_nan=False).filter(lambda x: abs(x) > 1e-3))
def test_fmt_round_trips_to_four_significant_digits(x):
    back = float(fmt(x).replace("−", "-"))
    assert abs(back - x) <= 5e-4 * abs(x) * (1 + 1e-9)


def test_datatable_checks_lengths():
    with pytest.raises(ValueError):
        DataTable.from_columns({"a": [1, 2], "b": [1]})
    assert DataTable.from_columns({"a": np.arange(3)}).nrows == 3
