"""The fast schema check (replication.core.schemacheck) says "valid" exactly when jsonschema does: on a
real results file, on hundreds of corrupted copies of it, and on small schemas that exercise each
compiled keyword's edge cases; a keyword it does not compile is refused, never guessed."""
import copy

import jsonschema
import numpy as np
import pytest

from replication.study import results
from replication.core.schemacheck import TYPES, Unsupported, _samples, compile_check

@pytest.fixture(scope="module")
def res(tiny_run):
    return copy.deepcopy(tiny_run)  # the session's short run (conftest), this module's own copy


def _jsonschema_ok(schema, doc) -> bool:
    return not list(jsonschema.Draft202012Validator(schema).iter_errors(doc))


def _paths(doc, prefix=()):
    """Every (path, value) in ``doc``, containers included."""
    yield prefix, doc
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from _paths(v, prefix + (i,))


REPLACEMENTS = (None, True, False, 0, 1.0, -1, -0.5, 100, 101, 150.5, "x", "border", [], [None], [[1.0]],
                {}, {"per_seed": []}, float("nan"), 2**70)


def test_a_valid_results_file_passes_both(res):
    check = compile_check(results.schema())
    assert check(res) and _jsonschema_ok(results.schema(), res)
    results.validate(res)


@pytest.mark.slow  # seconds: outside the fast loop, still in CI
def test_corrupted_results_get_the_same_verdict_as_jsonschema(res):
    """Each copy has one leaf or container replaced by a value of another kind, one key removed,
    or one key added, at random places (seeded); both checkers must agree on every copy, and
    most copies must be invalid (so the test exercises rejections)."""
    schema = results.schema()
    check = compile_check(schema)
    # one element per array (else the numbers inside the per-seed arrays are nearly every path)
    paths = [p for p, _ in _paths(res) if p and not any(type(k) is int and k > 0 for k in p)]
    rng = np.random.default_rng(2012)
    verdicts = []
    for _ in range(200):
        bad = copy.deepcopy(res)
        path = paths[int(rng.integers(len(paths)))]
        parent = bad
        for k in path[:-1]:
            parent = parent[k]
        action = int(rng.integers(3))
        if action == 0:
            parent[path[-1]] = copy.deepcopy(REPLACEMENTS[int(rng.integers(len(REPLACEMENTS)))])
        elif action == 1 and isinstance(parent, dict):
            del parent[path[-1]]
        elif isinstance(parent, dict):
            parent["not_a_key"] = 1
        else:
            parent.append("x")
        fast, slow = check(bad), _jsonschema_ok(schema, bad)
        assert fast == slow, (path, action)
        verdicts.append(fast)
    assert 0.1 * len(verdicts) < sum(verdicts) < 0.75 * len(verdicts), sum(verdicts)


def test_validate_still_names_the_first_problem(res):
    bad = copy.deepcopy(res)
    bad["exp1"]["border_estimate_cm"]["per_seed"][0] = "far"
    with pytest.raises(results.ResultsError, match="key exp1/border_estimate_cm/per_seed: "):
        results.validate(bad)


SMALL = {
    "$defs": {"nums": {"anyOf": [{"type": "number"}, {"type": "null"},
                                 {"type": "array", "items": {"$ref": "#/$defs/nums"}}]}},
    "type": "object", "additionalProperties": False, "required": ["n", "k"],
    "properties": {"n": {"type": "integer", "minimum": 0, "maximum": 10},
                   "k": {"enum": ["a", "b"]}, "c": {"const": "v"},
                   "x": {"$ref": "#/$defs/nums", "description": "with a sibling annotation"},
                   "o": {"type": ["object", "null"], "properties": {"p": {"type": "boolean"}}}},
}
DOCS = [{"n": 1, "k": "a"}, {"n": 1.0, "k": "a"}, {"n": 1.5, "k": "a"}, {"n": True, "k": "a"},
        {"n": -1, "k": "a"}, {"n": 11, "k": "b"}, {"n": 10, "k": "b"}, {"n": float("nan"), "k": "a"},
        {"n": 1}, {"n": 1, "k": "c"}, {"n": 1, "k": 1}, {"n": 1, "k": "a", "c": "v"},
        {"n": 1, "k": "a", "c": "w"}, {"n": 1, "k": "a", "z": 0}, {"n": 1, "k": "a", "x": [1, [2, None]]},
        {"n": 1, "k": "a", "x": [1, ["2"]]}, {"n": 1, "k": "a", "x": True}, {"n": 1, "k": "a", "o": None},
        {"n": 1, "k": "a", "o": {"p": 1}}, {"n": 1, "k": "a", "o": {"p": False, "q": 0}}, [], "s", None,
        {"n": np.int64(3), "k": "a"}, {"n": np.float64(2.0), "k": "a"}, {"n": 1, "k": "a", "x": np.float32(1)}]


@pytest.mark.parametrize("i", range(len(DOCS)))
def test_each_compiled_keyword_agrees_with_jsonschema(i):
    assert compile_check(SMALL)(DOCS[i]) == _jsonschema_ok(SMALL, DOCS[i])


def test_the_plain_type_predicates_are_jsonschemas():
    tc = jsonschema.Draft202012Validator.TYPE_CHECKER
    for name, pred in TYPES.items():
        for x in _samples():
            assert pred(x) == tc.is_type(x, name), (name, x)


@pytest.mark.parametrize("schema", [{"pattern": "a"}, {"oneOf": [{}]}, {"items": [{}]}, {"enum": [1]},
                                    {"$ref": "http://example.org/s"}, {"$ref": "#/$defs/missing"},
                                    {"$schema": "http://json-schema.org/draft-07/schema#"},
                                    {"type": "decimal"}, {"properties": {"a": {"$id": "x", "type": "null"}}},
                                    {"items": {"$defs": {"n": {}}}},
                                    # a percent-encoded name: jsonschema reads "a%25" as "a%", a literal
                                    # reading would check {"x": "s"} against the wrong definition
                                    {"$defs": {"a%25": {"type": "string"}, "a%": {"type": "integer"}},
                                     "properties": {"x": {"$ref": "#/$defs/a%25"}}}])
def test_a_keyword_it_does_not_reproduce_is_refused(schema):
    with pytest.raises(Unsupported):
        compile_check(schema)
