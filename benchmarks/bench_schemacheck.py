"""CPU time of checking results files against their schema: ``jsonschema`` alone vs the compiled
exact check that :func:`replication.study.results.validate` asks first (:mod:`replication.core.schemacheck`).

Every cache hit of a results file is checked, and a book chapter that loads the sensitivity sweep
(38 readings) and the robustness design (64) checks 100 of them in its own kernel.  Reads the
results files given (e.g. ``.cache/results/*.json`` cache entries, or results.json files), or
makes one quick analytic run.  Prints ``ms per file`` for each and ``ratio jsonschema/fast : N x``
(process CPU time, so it holds on a loaded machine), and the verdicts (both must say valid).
Run: ``PYTHONPATH=. .venv/bin/python benchmarks/bench_schemacheck.py [FILES...]``
"""
import json
import sys
import time
from pathlib import Path


def documents(paths):
    if not paths:
        from replication.core.config import ReplicationConfig, override
        from replication.study.experiments import RunSpec, run
        import tempfile

        cfg = override(ReplicationConfig(), **{"training.reach_steps": 1000, "training.exp2_steps": 1000,
                                              "reach.temperature_decay_steps": 1000,
                                              "walk.temperature_decay_steps": 500})
        with tempfile.TemporaryDirectory() as d:
            return [run(cfg, RunSpec(seeds=tuple(range(20)), body="analytic"), cache_dir=d)]
    out = []
    for p in paths:
        doc = json.loads(Path(p).read_text())
        out.append(doc["value"] if isinstance(doc, dict) and doc.get("kind") == "results" else doc)
    return out


def main(argv):
    import jsonschema

    from replication.study import results
    from replication.core.schemacheck import compile_check

    docs = documents(argv)
    check = compile_check(results.schema())
    validator = jsonschema.Draft202012Validator(results.schema())
    reps = max(1, 20 // len(docs))
    t = time.process_time()
    fast = [check(d) for _ in range(reps) for d in docs]
    t_fast = (time.process_time() - t) / (reps * len(docs))
    t = time.process_time()
    slow = [not list(validator.iter_errors(d)) for d in docs]
    t_slow = (time.process_time() - t) / len(docs)
    print(f"files            : {len(docs)} (valid: fast {all(fast)}, jsonschema {all(slow)})")
    print(f"jsonschema       : {1000 * t_slow:.1f} ms per file")
    print(f"compiled check   : {1000 * t_fast:.2f} ms per file")
    print(f"ratio jsonschema/fast : {t_slow / t_fast:.0f} x")
    return 0 if all(fast) and all(slow) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
