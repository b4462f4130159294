"""The multiverse's typed view (``replication.study.views.multiverse``): it reads a record as the
pipeline writes it, key for key, refuses a stale or mistyped one, and the readers that take it give
what they give on the dictionary."""
from __future__ import annotations

import functools
import json

from pathlib import Path

import numpy as np
import pytest

from replication.study.multiverse.space import declaration, sample
from replication.study.multiverse.stats import CLAIMS, summarise
from replication.study.views import NoSuchField, ViewError
from replication.study.views._read import _dump
from replication.study.views.multiverse import Multiverse, as_multiverse

VERDICTS = ("replicated", "partially", "not replicated")
pytestmark = pytest.mark.slow  # the synthetic record fits 120 logistic models (a few seconds)


@functools.lru_cache(maxsize=1)
def _record_text(n: int = 160, seed: int = 4) -> str:
    """A multiverse record of ``n`` sampled readings with seeded verdicts that depend on one choice
    (so the logistic model is estimated and one choice decides), shaped as ``multiverse.run`` writes it."""
    rng = np.random.default_rng(seed)
    decl = declaration()
    readings = sample(decl, n)
    table = []
    for i, r in enumerate(readings):
        tilt = 0.8 if r["protocol.threshold_fraction"] is None else 0.2
        verdicts = {c: VERDICTS[0] if rng.random() < tilt else VERDICTS[1 + int(rng.random() < 0.5)] for c in CLAIMS}
        table.append({"reading": i, "choices": r, "verdicts": verdicts,
                      "values": {"border_offset_cm": float(rng.normal()), "exp1_border_true_cm": None}})
    primary = {c: "replicated" for c in CLAIMS}
    out = summarise(decl, table, primary=primary)
    out.update({"sampler_seed": 1, "readings_requested": n, "dropped": [], "seeds": [0, 1], "seeds_per_reading": 2,
                "fast_training": True, "defaults_reading": {"verdicts": primary, "values": {}},
                "errata": [{"field": "reach.reward_reading", "value": "as_printed", "reason": "rises again",
                            "verdicts": primary, "values": {}}], "table": table})
    return json.dumps(out)


def _record() -> dict:
    return json.loads(_record_text())  # a fresh copy, as read back from the file


def test_the_view_reads_every_key_and_writes_the_record_back():
    d = _record()
    mv = as_multiverse(d)
    assert isinstance(mv, Multiverse) and as_multiverse(mv) is mv
    assert json.dumps(_dump(mv), sort_keys=True) == json.dumps(d, sort_keys=True)
    border = mv.claims["border"]
    assert mv.n_readings == 160 == border.shares.readings
    assert border.shares.by_verdict["replicated"].share == d["claims"]["border"]["shares"]["by_verdict"]["replicated"]["share"]
    assert border.logistic.choices and border.logistic.choices[0].choice == d["claims"]["border"]["logistic"]["choices"][0]["choice"]
    assert "protocol.threshold_fraction" in {v.choice for v in border.decided_by}
    assert mv.errata[0].field == "reach.reward_reading" and mv.table[3].choices == d["table"][3]["choices"]


def test_a_mistyped_name_a_missing_key_and_a_stale_key_are_errors():
    mv = as_multiverse(_record())
    with pytest.raises(NoSuchField, match="shares, primary_verdict"):
        mv.claims["border"].sharez  # noqa: B018 - the access is the test
    d = _record()
    del d["claims"]["border"]["logistic"]["status"]
    with pytest.raises(ViewError, match=r"claims\.border\.logistic\.status: missing"):
        as_multiverse(d)
    d = _record()
    d["stability"]["all_within_2se"] = True  # a key of an older record
    with pytest.raises(ViewError, match="stability.all_within_2se: not read"):
        as_multiverse(d)
    d = _record()
    d["table"] = {"0": d["table"][0]}
    with pytest.raises(ViewError, match="key table: expected a list"):
        as_multiverse(d)


GOLDEN = Path(__file__).resolve().parent / "data" / "multiverse_golden"


def _outputs(mv) -> dict:
    """What the multiverse's readers make of a record (the same calls as the golden file's)."""
    from replication.publish.explorer import multiverse_data
    from replication.publish.report import multiverse_tables as mt
    from replication.publish.report.scorecard import multiverse_facts

    labels = {c: c for c in CLAIMS}
    robot = [{"verdict": "replicated"}, {"verdict": "partially"}, {"verdict": "untestable"}]
    out = {"shares": mt.shares_table(mv, labels).to_csv(), "decided": mt.decided_table(mv, labels).to_csv(),
           "world": mt.world_table(mv).to_csv(), "errata": mt.errata_table(mv, labels).to_csv(),
           "deciding": mt.deciding_choices(mv), "sentence": mt.multiverse_sentence(mv),
           "opening": mt.opening(robot, [{"verdict": "untestable"}], mv,
                                 {"anchor": "printed", "counts": {"replicated": 2, "partially": 1}}),
           "share_text": {c: mt.claim_share_text(mv, c) for c in CLAIMS},
           "facts": multiverse_facts(mv), "explorer": multiverse_data(mv, labels)}
    return json.loads(json.dumps(out))


@pytest.mark.parametrize("record", ["quick", "synthetic"])
def test_the_readers_give_what_the_dictionary_code_gave_before_the_view(record):
    """Every multiverse reader, given the view, makes what the dictionary-reading code of commit
    74041f1 made of the same record (``tests/data/multiverse_golden``: a quick run's record, whose
    logistic models are not estimable, and the synthetic one above, whose are).  This can fail: a
    field read from the wrong key, a lost ``None`` or a reordered list changes an output."""
    golden = json.loads((GOLDEN / "golden.json").read_text())[record]
    d = json.loads((GOLDEN / "multiverse.json").read_text()) if record == "quick" else _record()
    assert _outputs(as_multiverse(d)) == golden
    assert _outputs(d) == golden  # the book's callers may pass the dictionary
