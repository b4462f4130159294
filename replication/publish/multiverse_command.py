"""``python -m replication multiverse``: sample, run and write the multiverse
(``multiverse.json``, ``multiverse.csv``), and print its checks and shares."""
from __future__ import annotations

import argparse
import sys

MAX_READINGS = 100_000  # a multiverse's readings: bounds the run's memory (about 2 kB a reading summarised)


def readings_arg(text: str) -> int:
    import re

    t = str(text).strip()
    if not re.fullmatch(r"[0-9]{1,30}", t) or not 1 <= int(t) <= MAX_READINGS:
        raise argparse.ArgumentTypeError(f"--readings = {text!r}: give a whole number from 1 to {MAX_READINGS:,} "
                                         "(400 gives every share a Monte-Carlo SE of at most 2.5 points)")
    return int(t)


def sampler_seed_arg(text: str) -> int:
    import re

    t = str(text).strip()
    if not re.fullmatch(r"[0-9]{1,18}", t):
        raise argparse.ArgumentTypeError(f"--sampler-seed = {text!r}: give a whole number written in digits")
    return int(t)



def on_scheduler(scheduler, work):
    """``(work(), None)``; or, when a dask cluster was given (``--scheduler``) and ``work`` raises an
    OSError (the cluster could not be reached, or went away), ``(None, 2)`` after one line naming the
    address.  Without a scheduler an OSError is not the cluster's and propagates."""
    try:
        return work(), None
    except OSError as exc:
        if scheduler is None:
            raise
        print(f"error: --scheduler {scheduler}: {exc}", file=sys.stderr)
        return None, 2


def multiverse_command(ctx, args, scheduler) -> int:
    import dataclasses

    from ..study import multiverse as mv
    from .outputs import output_folder
    from .reproduce import MULTIVERSE_NAMES, write_multiverse

    n = args.readings or (mv.QUICK_READINGS if args.quick else mv.READINGS)
    seeds = args.seeds or (mv.QUICK_SEEDS_PER_READING if args.quick else mv.SEEDS_PER_READING)
    spec = dataclasses.replace(ctx.spec, body=args.body)
    seed = mv.SAMPLER_SEED if args.sampler_seed is None else args.sampler_seed
    print(f"multiverse: {n:,} readings x {seeds} seeds, sampler seed {seed}", file=sys.stderr)
    with output_folder(args.out, MULTIVERSE_NAMES, MULTIVERSE_NAMES):
        out, status = on_scheduler(scheduler, lambda: mv.run(
            ctx.cfg, spec, n_readings=n, n_seeds=seeds, seed=seed, cache_dir=ctx.cache_dir,
            progress=ctx.progress, scheduler=scheduler))
        if status:
            return status
        write_multiverse(args.out, out)
    st = out["stability"]
    worst = max(st["shares"].items(), key=lambda kv: abs(kv[1]["difference"]) / kv[1]["mc_se"])
    print(f"shares over the first {st['half_readings']} readings vs all {st['readings']}: "
          + (f"every one within {st['z']:.2f} Monte-Carlo SE (Bonferroni)" if st["all_within"]
             else f"NOT all within {st['z']:.2f} Monte-Carlo SE (Bonferroni)")
          + f" (largest: {worst[0]}, {100 * worst[1]['difference']:+.1f} points, SE {100 * worst[1]['mc_se']:.1f})")
    p = min(u["p"] for u in out["uniformity"].values())
    print(f"sampler uniformity (chi-square per choice): smallest p = {p:.3g} over {len(out['uniformity'])} choices")
    for c in mv.CLAIMS:
        sh = out["claims"][c]["shares"]["by_verdict"]
        print(f"{c:24s} " + ", ".join(f"{o} {100 * v['share']:.0f} % [{100 * v['ci95'][0]:.0f}, "
                                      f"{100 * v['ci95'][1]:.0f}]" for o, v in sh.items()))
    print(f"wrote {args.out / 'multiverse.json'} and multiverse.csv ({len(out['table'])} readings, "
          f"{len(out['dropped'])} dropped by the stated rule)")
    return 0
