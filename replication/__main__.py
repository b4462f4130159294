"""Command line: ``python -m replication {reproduce,figure,results,infants,sweep,multiverse,config,list}``."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .core.settings import DEFAULT_SEEDS, QUICK_ROBOT_TRIALS, QUICK_SEEDS


SWEEP_CONFIRM_RUNS = 500  # a larger sweep needs --yes (it is told its size first)
#: The names of the files ``sweep`` writes into its ``--out`` (the only ones it replaces there).
SWEEP_NAMES = ("sweep.csv", "sweep.json", "sweep.png")


def _parser() -> argparse.ArgumentParser:
    from .publish.multiverse_command import readings_arg, sampler_seed_arg
    from .publish.reproduce import FIGURES

    ids = "\n".join(f"  {k:22s} {v[0]}" for k, v in FIGURES.items())
    p = argparse.ArgumentParser(
        prog="python -m replication",
        description="Reference replication of Grzyb, Castelló & del Pobil, 'Reachable by walking'.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=f"figure ids:\n{ids}")
    sub = p.add_subparsers(dest="command", required=True)

    def common(sp):
        sp.add_argument("--out", default="out", help="output folder (default: out/; not /, your home "
                        "folder or the repository root)")
        sp.add_argument("--seeds", type=_positive, default=None,
                        help=f"independently trained seeds (default {DEFAULT_SEEDS}; {QUICK_SEEDS} with --quick)")
        sp.add_argument("--quick", action="store_true",
                        help=f"10x shorter training and {QUICK_ROBOT_TRIALS} robot trials (smoke run; default {QUICK_SEEDS} seeds)")
        sp.add_argument("--no-progress", action="store_true", help="no progress bars")
        variant(sp)

    def variant(sp):
        sp.add_argument("--config", type=Path, default=None, metavar="FILE.toml",
                        help="config file: [section] tables with fields as in ReplicationConfig")
        sp.add_argument("--set", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                        help="override one config field (repeatable), e.g. --set reach.hidden_units=5")

    r = sub.add_parser("reproduce", help="every figure (PNG and its data as CSV), results.json and manifest.json")
    common(r)
    f = sub.add_parser("figure", help="one figure by id, PNG and CSV (see the list below)",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog=f"figure ids:\n{ids}")
    f.add_argument("id", choices=list(FIGURES), metavar="ID", help="figure id, e.g. fig1, fig4a, fig4b")
    common(f)
    res = sub.add_parser("results", help="only the results file")
    common(res)
    inf = sub.add_parser("infants", help="infant data: analyse a lab's file, or regenerate the reconstruction")
    isub = inf.add_subparsers(dest="infants_command", required=True)
    an = isub.add_parser("analyse", help="run every pre-declared infant test on a file or folder")
    an.add_argument("path", type=Path, help="a CSV in the Table Schema data/infants/trials.schema.json, or a "
                    "folder with study1.csv and/or study2.csv")
    an.add_argument("--json", action="store_true", help="print the result as JSON")
    an.add_argument("--coder", metavar="ID", default=None,
                    help="the coder_id whose rows are analysed (default: '1' if any row has it, else the "
                    "file's only coder); the other coders' rows give Cohen's kappa")
    isub.add_parser("reconstruct", help="regenerate the reconstructed infant data files (and SHA256SUMS)")
    sw = sub.add_parser("sweep", help="your own sweep: every combination of --set values, "
                        "a table of verdicts and a figure")
    sw.add_argument("--out", default="sweep", help="output folder (default: sweep/)")
    sw.add_argument("--seeds", type=_positive, default=None, help=f"seeds (default {DEFAULT_SEEDS}; {QUICK_SEEDS} with --quick)")
    sw.add_argument("--quick", action="store_true", help="10x shorter training (smoke run)")
    sw.add_argument("--no-progress", action="store_true", help="no progress bars")
    sw.add_argument("--config", type=Path, default=None, metavar="FILE.toml", help="base config file")
    sw.add_argument("--set", action="append", default=[], required=True, metavar="SECTION.FIELD=V1,V2",
                    help="a field and its values (repeatable; the grid is every combination)")
    sw.add_argument("--yes", action="store_true",
                    help=f"run a sweep larger than {SWEEP_CONFIRM_RUNS} trained runs (seeds x configurations)")
    sw.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="run the readings on an existing dask.distributed cluster, e.g. "
                         "tcp://127.0.0.1:8786 (default: in this process, batched)")
    mv = sub.add_parser("multiverse", help="random readings of the paper's open choices: the share of every "
                        "verdict per claim, and the choices that decide it")
    mv.add_argument("--out", default="multiverse", help="output folder (default: multiverse/)")
    mv.add_argument("--readings", type=readings_arg, default=None,
                    help="readings drawn from the declared space (default 400; 24 with --quick)")
    mv.add_argument("--seeds", type=_positive, default=None,
                    help="seeds per reading (default 10; 3 with --quick)")
    mv.add_argument("--sampler-seed", type=sampler_seed_arg, default=None, metavar="N",
                    help="the sampler's seed (default: the book's, fixed before any run)")
    mv.add_argument("--quick", action="store_true", help="10x shorter training (smoke run)")
    mv.add_argument("--body", choices=["robot", "analytic"], default="robot",
                    help="the simulated NAO (default) or the analytic stand-in (fast, for trying things)")
    mv.add_argument("--no-progress", action="store_true", help="no progress bars")
    mv.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="run the readings on an existing dask.distributed cluster, e.g. tcp://127.0.0.1:8786")
    variant(mv)
    cf = sub.add_parser("config", help="show the configuration, or what differs from the defaults")
    cf.add_argument("what", choices=["show", "diff"])
    variant(cf)
    sub.add_parser("list", help="list figure ids")
    return p


def _positive(text: str) -> int:
    from .core.settings import SettingsError, parse_seeds

    try:
        return parse_seeds(text)
    except SettingsError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def main(argv=None) -> int:
    """The command line; every user error exits 2 with one line on stderr, Ctrl-C 130."""
    try:
        return _main(argv)
    except KeyboardInterrupt:
        print("interrupted: stopped (files are written whole or not at all; rerun to finish)", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `... | head`
        return 0
    except MemoryError:
        print("error: out of memory: use fewer seeds, a smaller --set value or a smaller data file",
              file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - the package's own user errors, named here
        from .core.errors import user_error

        msg = user_error(exc)
        if msg is None:
            raise
        print(f"error: {msg}", file=sys.stderr)
        return 2


def _main(argv=None) -> int:
    args = _parser().parse_args(argv)
    from .publish.context import Context
    from .publish.reproduce import FIGURES, reproduce

    if args.command == "list":
        for k, v in FIGURES.items():
            print(f"{k:22s} {v[0]}")
        return 0
    if args.command == "infants":
        return _infants(args)
    from .core.overrides import build_config, config_rows
    from .core.settings import cache_dir_from_env, infant_data_from_env, writable_dir

    # every setting is checked before anything is computed (errors: exit 2, see main)
    cfg = build_config(args.config, args.set if args.command != "sweep" else ())
    if args.command == "config":
        for r in config_rows(cfg, only_changed=args.what == "diff"):
            print(f"{r['field']:42s} {str(r['value']):24s} default {str(r['default']):16s} {r['source']}")
        return 0
    args.out = writable_dir(args.out, "--out")
    cache_dir_from_env()
    _check_infant_data(infant_data_from_env(), both=args.command in ("reproduce", "results"))
    ctx = Context(n_seeds=args.seeds, quick=args.quick, progress=not args.no_progress, cfg=cfg)
    if args.command == "sweep":
        return _sweep(ctx, args)
    if args.command == "multiverse":
        from .publish.multiverse_command import multiverse_command

        return multiverse_command(ctx, args, _scheduler(args.scheduler))
    if args.command == "reproduce":
        out = reproduce(args.out, ctx)
    elif args.command == "figure":
        out = reproduce(args.out, ctx, only=[args.id], with_results=False)
    else:  # results
        out = reproduce(args.out, ctx, only=[])
    print(f"wrote {len(out['written'])}, unchanged {len(out['skipped'])}; manifest: {out['manifest']}")
    return 0


def _check_infant_data(path, both: bool) -> None:
    """``REPLICATION_INFANT_DATA``, loaded and validated before any work (the loader keeps it):
    a bad file is an :class:`InfantDataError` naming file, row and column; ``both``: the command
    needs both studies."""
    if path is None:
        return
    from .infants.data import ENV_VAR, InfantDataError, load_path

    studies = load_path(path)
    from .infants.claims_analysis import check_design_size

    check_design_size(studies)
    missing = [s for s in (1, 2) if studies[s] is None]
    if both and missing:
        raise InfantDataError(f"{ENV_VAR} = {str(path)!r}: no Study {missing[0]} rows; this command needs "
                              "both studies (`python -m replication infants analyse` takes either), or unset "
                              f"{ENV_VAR} for the reconstruction")


def _sweep(ctx, args) -> int:
    from .core.overrides import sweep_grid, sweep_size
    from .publish.outputs import output_folder
    from .core.settings import SettingsError

    grid = sweep_grid(args.set, base=ctx.cfg)  # every combination validated before any run
    size = sweep_size(grid, ctx.cfg, len(ctx.spec.seeds))
    scheduler = _scheduler(args.scheduler)
    print(f"sweep: {size['configs']} configurations (the base included) x {len(ctx.spec.seeds)} seeds = "
          f"{size['runs']:,} trained runs, {size['training_steps']:,} training steps", file=sys.stderr)
    if size["runs"] > SWEEP_CONFIRM_RUNS and not args.yes:
        raise SettingsError(f"sweep of {size['runs']:,} trained runs is past {SWEEP_CONFIRM_RUNS}: pass --yes to "
                            "run it, or sweep fewer values or seeds")
    with output_folder(args.out, SWEEP_NAMES, SWEEP_NAMES):
        return _sweep_locked(ctx, args, grid, scheduler)


def _sweep_locked(ctx, args, grid, scheduler) -> int:
    import csv
    import io
    import json

    from .core.io import atomic_write_bytes, atomic_write_json, atomic_write_text
    from .publish.multiverse_command import on_scheduler
    from .publish.outputs import render_png
    from .study.sensitivity import sensitivity

    table, status = on_scheduler(scheduler, lambda: sensitivity(
        ctx.cfg, ctx.spec, [("sweep", grid)], cache_dir=ctx.cache_dir, progress=ctx.progress,
        scheduler=scheduler))
    if status:
        return status
    rows = table["rows"]
    flat = [{"variant": r["value"], **{f"verdict: {c}": r["verdicts"][c] for c in table["claims"]},
             "exp1_border_true_cm": r["exp1_border_true_cm"],
             **{f"exp2 blocked {d} cm (%)": v for d, v in r["exp2_reach_percent"].items()}} for r in rows]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(flat[0]))
    w.writeheader()
    w.writerows(flat)
    atomic_write_text(args.out / "sweep.csv", buf.getvalue())
    atomic_write_json(args.out / "sweep.json", {"grid": grid, "base_config": ctx.cfg.to_dict(),
                                                "seeds": list(ctx.spec.seeds), "quick": ctx.quick,
                                                "rows": json.loads(json.dumps(rows, default=str))})
    from .publish.figures import fig_sensitivity

    atomic_write_bytes(args.out / "sweep.png", render_png(fig_sensitivity(table)))
    print(f"wrote {args.out / 'sweep.csv'}, sweep.json, sweep.png ({len(rows)} rows incl. the base)")
    return 0


def _scheduler(address):
    """``--scheduler``: a dask.distributed address, checked (scheme and port) before any work."""
    if address is None:
        return None
    from .core.settings import SettingsError

    import re

    if not re.fullmatch(r"(tcp|tls|inproc|ucx)://[^\s:/]+:\d{1,5}", address):
        raise SettingsError(f"--scheduler {address!r}: give a dask scheduler address such as "
                            "tcp://127.0.0.1:8786 (start one with `dask scheduler`)")
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise SettingsError("--scheduler needs the 'distributed' package (in environment.lock)") from None
    return address


def _infants(args) -> int:
    if args.infants_command == "reconstruct":
        from .infants.reconstruct import write_reconstructed

        for name, h in write_reconstructed().items():
            print(f"{h}  {name}")
        return 0
    import json

    from .infants.claims_analysis import PIPELINE_CHECK, analyse, check_design_size, json_safe
    from .infants.data import load_path

    studies = load_path(args.path, coder=args.coder)  # InfantDataError: exit 2 (see main)
    check_design_size(studies)  # before any test runs
    rows = analyse(studies)
    info = {}
    for s, d in studies.items():
        if d is None:
            continue
        info[f"study{s}"] = {"provenance": d.provenance, "rows_analysed": len(d),
                             "infants": len(set(d["infant_id"].tolist())), "coder": d.coder,
                             "coders": d.coders, "rows_excluded": d.n_excluded, "loader_notes": list(d.notes),
                             "reliability": d.reliability}
    if args.json:
        keys = ("id", "estimand", "test", "rule", "verdict", "rule_outcome", "evidence", "estimate", "ci95", "p",
                "p_values", "n", "smallest_p", "reason", "exclusions")
        from .infants.data import claims_document

        print(json.dumps(json_safe({"data": info, "alpha": claims_document()["alpha"], "claims": [{k: r.get(k) for k in keys} for r in rows]}),
                         indent=2, allow_nan=False))
        return 0

    from .core.formatting import value_text

    def num(v, fmt):
        return value_text(v, fmt, none="-", pair=" ", sep=", ")

    for s, d in info.items():
        print(f"{s}: {d['provenance']}")
        print(f"  {d['infants']} infants, {d['rows_analysed']} trials analysed, coder {d['coder']!r} "
              f"(coders in the file: {d['coders']}; --coder chooses), {d['rows_excluded']} row(s) excluded")
        rel = d["reliability"]
        if rel:
            print(f"  inter-rater reliability on {rel['n_double_coded']} double-coded trials: Cohen's kappa "
                  + ", ".join(f"{k[6:]} {v:.2f}" for k, v in rel.items() if k.startswith("kappa_")))
        else:
            print("  inter-rater reliability: no second coder's rows in the file")
        for n in d["loader_notes"]:
            print(f"  note: {n}")
    if any(r["verdict"] == PIPELINE_CHECK for r in rows):
        print("Reconstructed data (generated to follow the claims): each claim's result below is a pipeline "
              "check -- the test and its rule run -- not evidence about infants; only a lab's own file gets verdicts.")
    for r in rows:
        shown = f"{r['verdict']} (rule gives: {r['rule_outcome']})" if r["verdict"] == PIPELINE_CHECK else r["verdict"]
        print(f"{r['id']:22s} {shown:15s} estimate {num(r['estimate'], '.1f')}")
        print(f"{'':22s} n: {num(r.get('n') or None, 'd')}; p: {num(r.get('p_values') or r['p'], '.3g')}")
        print(f"{'':22s} test: {r['test']}")
        if r.get("reason"):
            print(f"{'':22s} untestable: {r['reason']}")
        for e in r.get("exclusions") or ():
            print(f"{'':22s} note: {e}")
    print("Each claim is judged at its own alpha = 0.05 (no correction across the six claims; see claims.json).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
