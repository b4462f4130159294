"""The multiverse's typed view (``replication.study.views.multiverse``): it reads a record as the
pipeline writes it, key for key, refuses a stale or mistyped one, and the readers that take it give
what they give on the dictionary."""
from __future__ import annotations

import functools
import json

import numpy as np
import pytest

from replication.study.multiverse.space import declaration, sample
from replication.study.multiverse.stats import CLAIMS, summarise
from replication.study.views import NoSuchField, ViewError
from replication.study.views._read import _dump
from replication.study.views.multiverse import Multiverse, as_multiverse

VERDICTS = ("replicated", "partially", "not replicated")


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


def test_the_readers_give_the_same_on_the_view_and_on_the_dictionary():
    from replication.publish.report import multiverse_tables as mt
    from replication.publish.report.scorecard import multiverse_facts
    from replication.publish.explorer import multiverse_data

    d = _record()
    mv = as_multiverse(d)
    labels = {c: c for c in CLAIMS}
    for table in (mt.shares_table, mt.decided_table, mt.errata_table):
        assert table(d, labels).equals(table(mv, labels))
    assert mt.world_table(d).equals(mt.world_table(mv))
    assert mt.multiverse_sentence(d) == mt.multiverse_sentence(mv) and "160 readings" in mt.multiverse_sentence(mv)
    assert multiverse_facts(d) == multiverse_facts(mv)
    assert multiverse_data(d, labels) == multiverse_data(mv, labels)
    # and what they say is the record's: the border's replicated share, in the shares table
    share = d["claims"]["border"]["shares"]["by_verdict"]["replicated"]["share"]
    assert mt.shares_table(mv, labels).iloc[0, 1].startswith(f"{100 * share:.1f} ")
