"""What the simulated NAO does for every command the networks can issue ("one body"): a reach
to a target ``t`` cm ahead of the shoulder (every reach action, far past the border too) after a
walk of ``n`` steps (every walk action), aimed at the ball's own sideways offset.

:func:`measure_walk_then_reach` settles the free robot, walks each step count, measures the
advance and, from the walked pose, executes every reach command at every offset of a lateral
grid, recording the palm relative to the shoulder *before* walking (where the ball was placed):
the hand error for any ball is then geometry, and training and test balls stand at the grid's
offsets, so no palm is interpolated.  That table is the training body
(:class:`replication.model.bodies.MeasuredBody`).  :func:`execute_commands` executes given
commands afresh (the presentations' reach for the ball at its own distance, which no cell
holds).  Both are pure measurements, cached by content hash by their callers.
"""
from __future__ import annotations

import numpy as np

from ..model.bodies import palm_to_ball_cm
from .sim import World, resolve_ball_below_cm as _below


#: Points of the walk-then-reach table's lateral grid (a numerical choice, not the paper's): the
#: sideways offsets a jittered ball can stand at (-1, 0 and 1 cm for the default 1 cm jitter).
#: Balls stand at these offsets rather than between them because no interpolation is accurate
#: enough at the border, where success turns on thousandths of a centimetre
#: (``benchmarks/check_border_interpolation.py``: 3 interpolated points missed the executed hand
#: error by +0.004 cm on average); 2 points would put no ball on the shoulder line.
LATERAL_GRID_POINTS = 3


def lateral_grid(jitter_cm: float, n_points: int = LATERAL_GRID_POINTS) -> list[float]:
    """The sideways offsets (cm) at which the walk-then-reach table is measured: ``n_points``
    evenly from ``-jitter_cm`` to ``+jitter_cm`` (one point, 0, without jitter)."""
    if jitter_cm < 0:
        raise ValueError(f"lateral jitter {jitter_cm} cm: give a jitter >= 0")
    if jitter_cm == 0 or n_points == 1:
        return [0.0]
    if n_points < 2:
        raise ValueError(f"n_points = {n_points}: give at least 2 lateral grid points (or a jitter of 0)")
    return [float(x) for x in np.round(np.linspace(-jitter_cm, jitter_cm, n_points), 9)]


def _restore(w: World, state: int) -> None:
    """Restore a snapshot *and* the arms' motor targets: saveState does not hold motor targets, so
    without this the next walk would drive the arm towards the previous reach's pose."""
    from . import body

    w.restore(state)
    w.set_joints({**body.rest_arm_angles("L"), **body.rest_arm_angles("R")})


def reach_target(w: World, target_cm: float, lateral_cm: float, shoulder_before_walk: np.ndarray) -> np.ndarray:
    """The point a reach command aims at (world, m): ``target_cm`` ahead of the shoulder as it
    stands now (the command's distance), at the ball height below it, and sideways at the ball's
    own offset ``lateral_cm`` from the shoulder before walking (where the ball was placed)."""
    sh = w.shoulder_position("L")
    lateral_now = lateral_cm + 100 * (float(shoulder_before_walk[1]) - float(sh[1]))
    return w.ball_point(target_cm, lateral_now)


def _palm_after_reach(w: World, target_cm: float, lateral_cm: float, shoulder_ref: np.ndarray) -> list[float]:
    from .reach import reach

    r = reach(w, reach_target(w, target_cm, lateral_cm, shoulder_ref))
    return (100 * (r.palm - shoulder_ref)).tolist()


def _walk_then_reach_job(n: int, step_length_cm: float, commands: list, ball_below_cm: float) -> dict:
    """One job: a fresh free robot settles, walks ``n`` steps, then executes each (target,
    lateral) reach command (restoring the walked state before each reach), the ball centre
    ``ball_below_cm`` below the shoulder."""
    from . import walk as walk_mod

    with World(fixed_base=False, ball_below_cm=ball_below_cm) as w:
        walk_mod.settle_standing(w)
        sh0 = w.shoulder_position("L")
        wr = walk_mod.walk(w, n, step_length_cm / 100)
        walked = w.snapshot()
        palms = []
        for t, y in commands:
            _restore(w, walked)
            palms.append(_palm_after_reach(w, float(t), float(y), sh0))
    return {"advance_cm": float(wr.advance_cm), "drift_cm": float(wr.drift_cm), "fell": bool(wr.fell),
            "palms": palms}


#: Set in the processes :func:`run_in_processes` starts: their own work runs in one process (no
#: pool inside a pool's worker, which would put more processes than cores to work).
CHILD_ENV = "REPLICATION_POOL_CHILD"


def _mark_child() -> None:
    import os

    os.environ[CHILD_ENV] = "1"


def default_workers(workers: int | None = None) -> int:
    """How many processes the robot's measurements and the readings use: ``workers``, or the
    machine's cores (at most 2); 1 inside a daemonic process (e.g. a dask worker), which may not
    have children, and inside a worker of :func:`run_in_processes`."""
    import multiprocessing as mp
    import os

    workers = min(2, os.cpu_count() or 1) if workers is None else workers
    return 1 if mp.current_process().daemon or os.environ.get(CHILD_ENV) == "1" else workers


def run_in_processes(fn, calls: list, workers: int | None = None, progress: bool = False, desc: str = "") -> list:
    """``[fn(*args) for args in calls]``, the calls spread over up to ``workers`` processes
    (:func:`default_workers`); each call must not depend on which process runs it (each starts
    from a freshly built world), so the results are those of one process, in order."""
    workers = default_workers(workers)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(calls), desc=desc, leave=False)
    done: list = [None] * len(calls)
    if workers <= 1 or len(calls) <= 1:
        for i, args in enumerate(calls):
            done[i] = fn(*args)
            if bar is not None:
                bar.update()
    else:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed

        # fork, not spawn: spawn re-runs the caller's __main__, which breaks plain scripts that
        # call the pipeline without an `if __name__ == "__main__"` guard.
        ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_mark_child) as ex:
            futs = {ex.submit(fn, *args): i for i, args in enumerate(calls)}
            for f in as_completed(futs):
                done[futs[f]] = f.result()
                if bar is not None:
                    bar.update()
    if bar is not None:
        bar.close()
    return done


def _run_jobs(jobs: list, step_length_cm: float, workers: int | None, progress: bool, desc: str,
              ball_below_cm: float) -> dict:
    """Run ``(key, n, commands)`` jobs in up to ``workers`` processes (default: the machine's cores,
    at most 2); each job starts from a freshly settled robot, so results do not depend on the split."""
    out = run_in_processes(_walk_then_reach_job, [(n, step_length_cm, cmds, ball_below_cm) for _key, n, cmds in jobs],
                           workers, progress, desc)
    return {key: value for (key, _n, _c), value in zip(jobs, out)}


def _halves(items: list) -> list[list]:
    half = (len(items) + 1) // 2
    return [p for p in (items[:half], items[half:]) if p]


def measure_walk_then_reach(n_steps_max: int, step_length_cm: float, targets_cm, lateral_cm=(0.0,),
                            progress: bool = False, workers: int | None = None,
                            ball_below_cm: float | None = None) -> dict:
    """For n = 0..n_steps_max: walk n steps, then reach each target at each lateral offset.

    Palms are reported relative to the shoulder position before walking, as
    ``palm_rel_initial_shoulder_cm[n][k][l]`` for step count ``n``, target ``targets_cm[k]`` and
    offset ``lateral_cm[l]``, so that the error for a ball placed ``d`` cm ahead of and ``y`` cm
    sideways of the initial shoulder is ``|palm - (d, y, -below)|``.  Each step count's commands are
    split into two jobs, run in up to ``workers`` processes; each job starts from a freshly settled
    robot, so the table does not depend on how the jobs are split (a test checks it against one
    process), and it is :func:`walk_then_reach_table` of its rows
    (:func:`measure_walk_then_reach_rows`, measured apart or together).
    """
    if n_steps_max < 0:
        raise ValueError(f"n_steps_max = {n_steps_max}: give a step count >= 0")
    rows = measure_walk_then_reach_rows(range(n_steps_max + 1), step_length_cm, targets_cm, lateral_cm,
                                        progress, workers, ball_below_cm)
    return walk_then_reach_table(rows, step_length_cm, targets_cm, lateral_cm, ball_below_cm)


def _check_grid(targets_cm, lateral_cm):
    targets = [float(t) for t in targets_cm]
    laterals = [float(y) for y in lateral_cm]
    if not laterals or np.any(np.diff(laterals) <= 0):
        raise ValueError(f"lateral grid {laterals}: give increasing sideways offsets (cm)")
    return targets, laterals


def measure_walk_then_reach_rows(step_counts, step_length_cm: float, targets_cm, lateral_cm=(0.0,),
                                 progress: bool = False, workers: int | None = None,
                                 ball_below_cm: float | None = None) -> list[dict]:
    """One row of the walk-then-reach table per step count in ``step_counts``: the advance,
    sideways drift and fall of the walk, and the palms ``[k][l]`` (target ``k``, offset ``l``).

    A row depends only on its own step count (every job starts from a freshly settled robot), and
    the row of 0 steps (standing) does not depend on the step length: no step is taken (a test
    checks both)."""
    counts = [int(n) for n in step_counts]
    if any(n < 0 for n in counts):
        raise ValueError(f"step counts {counts}: give step counts >= 0")
    targets, laterals = _check_grid(targets_cm, lateral_cm)
    pairs = [(t, y) for t in targets for y in laterals]  # target-major: index k * L + l
    jobs = [((n, i), n, part) for n in counts for i, part in enumerate(_halves(pairs))]
    done = _run_jobs(jobs, step_length_cm, workers, progress, "walk then reach", _below(ball_below_cm))
    L = len(laterals)
    rows = []
    for n in counts:
        first = done[(n, 0)]
        flat = [p for i in range(2) if (n, i) in done for p in done[(n, i)]["palms"]]
        rows.append({"n_steps": n, "advance_cm": first["advance_cm"], "drift_cm": first["drift_cm"],
                     "fell": first["fell"], "palms": [flat[k * L:(k + 1) * L] for k in range(len(targets))]})
    return rows


def walk_then_reach_table(rows: list[dict], step_length_cm: float, targets_cm, lateral_cm=(0.0,),
                          ball_below_cm: float | None = None) -> dict:
    """The walk-then-reach table (see :func:`measure_walk_then_reach`) of its rows for 0, 1, ...
    steps, in order."""
    targets, laterals = _check_grid(targets_cm, lateral_cm)
    if [r["n_steps"] for r in rows] != list(range(len(rows))):
        raise ValueError(f"rows for step counts {[r['n_steps'] for r in rows]}: give the rows for 0, 1, ... steps")
    return {"n_steps": [r["n_steps"] for r in rows], "targets_cm": targets, "lateral_cm": laterals,
            "commanded_step_cm": float(step_length_cm), "advance_cm": [r["advance_cm"] for r in rows],
            "drift_cm": [r["drift_cm"] for r in rows], "fell": [r["fell"] for r in rows],
            "palm_rel_initial_shoulder_cm": [r["palms"] for r in rows],
            "ball_below_shoulder_cm": _below(ball_below_cm)}


def execute_commands(step_length_cm: float, commands, progress: bool = False,
                     workers: int | None = None, ball_below_cm: float | None = None) -> dict:
    """Execute each ``(n_steps, target_cm, lateral_cm)`` command in PyBullet: a freshly settled free
    robot walks ``n_steps``, then reaches ``target_cm`` ahead aimed at the offset ``lateral_cm``.

    Returns the palm (cm, relative to the shoulder before walking) per command, in the order given,
    and each step count's measured advance.  Commands with the same step count share one walk (the
    walked state is restored before each reach, which reproduces a fresh walk exactly: the
    table's split test).
    """
    cmds = [(int(n), float(t), float(y)) for n, t, y in commands]
    by_n: dict[int, list] = {}
    for i, (n, t, y) in enumerate(cmds):
        if n < 0:
            raise ValueError(f"walk of {n} steps: give a step count >= 0")
        by_n.setdefault(n, []).append((i, t, y))
    jobs = []
    for n, items in sorted(by_n.items()):
        for j, part in enumerate(_halves(items)):
            jobs.append(((n, j), n, [(t, y) for _i, t, y in part]))
    done = _run_jobs(jobs, step_length_cm, workers, progress, "executed commands", _below(ball_below_cm))
    palms: list = [None] * len(cmds)
    for n, items in by_n.items():
        flat_idx = [i for part in _halves(items) for i, _t, _y in part]
        flat = [p for j in range(2) if (n, j) in done for p in done[(n, j)]["palms"]]
        for i, p in zip(flat_idx, flat):
            palms[i] = p
    return {"commands": [list(c) for c in cmds], "palm_rel_initial_shoulder_cm": palms,
            "advance_cm": {str(n): done[(n, 0)]["advance_cm"] for n in by_n},
            "fell": {str(n): done[(n, 0)]["fell"] for n in by_n},
            "ball_below_shoulder_cm": _below(ball_below_cm)}


def command_palms(step_length_cm: float, commands, progress: bool = False,
                  ball_below_cm: float | None = None) -> list[dict]:
    """:func:`execute_commands`, one entry per command (the value the walking-enabled test caches
    per command): its palm, its step count's advance and fall, and the ball height."""
    ran = execute_commands(step_length_cm, commands, progress, ball_below_cm=ball_below_cm)
    return [{"palm_rel_initial_shoulder_cm": palm, "advance_cm": ran["advance_cm"][str(n)],
             "fell": ran["fell"][str(n)], "ball_below_shoulder_cm": ran["ball_below_shoulder_cm"]}
            for (n, _t, _y), palm in zip(ran["commands"], ran["palm_rel_initial_shoulder_cm"])]


def hand_error_cm(palm_cm: np.ndarray, ball_cm, below_cm: float, lateral_cm=0.0) -> np.ndarray:
    """Distance (cm) from palm points (..., 3) to balls ``ball_cm`` ahead of and ``lateral_cm``
    sideways of the shoulder, ``below_cm`` below it (...): the training body's own geometry
    (:func:`replication.model.bodies.palm_to_ball_cm`), so table and execution are judged alike."""
    return palm_to_ball_cm(palm_cm, ball_cm, lateral_cm, below_cm)
