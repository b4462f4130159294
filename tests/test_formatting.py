"""The one value formatter (:func:`replication.core.formatting.value_text`): each kind of value."""
import numpy as np

from replication.core.formatting import significant, value_text


def test_numbers_by_default_four_significant_digits_and_integers_as_written():
    assert value_text(0.123456) == "0.1235" and value_text(np.float64(12345.6)) == "12,346"
    assert value_text(12345) == "12345" and value_text(np.int64(7)) == "7"
    assert significant(999.94) == "999.9"


def test_a_format_spec_or_a_function_formats_the_numbers():
    assert value_text(1.25, ".1f") == "1.2" and value_text(5, "d") == "5"
    assert value_text(0.0004, lambda p: "< 0.001" if p < 0.001 else f"{p:.2g}") == "< 0.001"


def test_missing_values_intervals_and_dicts():
    assert value_text(None) == "—" and value_text(None, none="-") == "-"
    assert value_text([None, None]) == "—"
    assert value_text([1.5, 2.25]) == "1.5–2.25" and value_text((None, 3.0)) == "–3"
    assert value_text({"a": 1.0, "b": None}, ".1f") == "a: 1.0; b: —"
    assert value_text({"a": 1.0, "b": None}, ".3g", none="-", pair=" ", sep=", ") == "a 1, b -"


def test_booleans_and_text():
    assert value_text(True) == "yes" and value_text(np.bool_(False)) == "no"
    assert value_text("untestable") == "untestable"


def test_the_infant_tables_bracketed_form_is_the_one_formatter_with_brackets():
    """report.format.value_text (the infant claims' table) is formatting.value_text with brackets
    and a dash for a missing end: the forms the statistics page has always shown."""
    from replication.publish.report.format import value_text as infant_cell

    assert infant_cell([60.71, 83.73]) == "[60.7, 83.7]"
    assert infant_cell([None, 1.5]) == "[—, 1.5]"
    assert infant_cell({"far": [1.9, 18.8], "near": None}) == "far: [1.9, 18.8]; near: —"
    assert infant_cell({"difference": 0.0002, "equivalence": 1.0}, pct=True) == "difference: < 0.001; equivalence: 1"
    assert infant_cell({"9m": 8}) == "9m: 8.0"
    assert value_text([1.0, None]) == "1–"  # the default form leaves a missing end empty
