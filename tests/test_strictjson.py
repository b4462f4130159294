"""JSON read back from disk trusts nothing (:mod:`replication.core.strictjson`)."""
import json

import pytest

from replication.core.strictjson import MAX_DEPTH, strict_json_loads


def test_plain_json_reads_as_the_standard_parser_reads_it():
    text = '{"a": [1, 2.5, null, true], "b": {"c": "d"}, "e": -0.0}'
    assert strict_json_loads(text) == json.loads(text)


@pytest.mark.parametrize("text, match", [
    ('{"a": 1, "b": 2, "a": 3}', "duplicate key 'a'"),
    ('{"x": {"k": 1, "k": 1}}', "duplicate key 'k'"),
    ('{"a": NaN}', "NaN is not a JSON number"),
    ('[Infinity]', "Infinity is not a JSON number"),
    ('[-Infinity]', "-Infinity is not a JSON number"),
])
def test_what_the_standard_parser_lets_through_is_refused(text, match):
    json.loads(text)  # the standard parser reads it
    with pytest.raises(ValueError, match=match):
        strict_json_loads(text)


def test_nesting_is_refused_just_past_the_limit_and_read_at_it():
    def nested(levels):
        return "[" * levels + "]" * levels

    assert strict_json_loads(nested(MAX_DEPTH + 1)) is not None  # depth MAX_DEPTH below the top
    with pytest.raises(ValueError, match="nested deeper"):
        strict_json_loads(nested(MAX_DEPTH + 2))
    with pytest.raises(ValueError, match="nested deeper"):
        strict_json_loads('{"a":' * 40 + "1" + "}" * 40)
    with pytest.raises(ValueError, match="nested deeper"):
        strict_json_loads(nested(200_000))  # the standard parser's recursion limit, refused in words
    assert strict_json_loads(nested(3), max_depth=2) == [[[]]]
    with pytest.raises(ValueError):
        strict_json_loads(nested(4), max_depth=2)
