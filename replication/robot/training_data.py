"""The robot's training data: the simulated NAO run over many ball distances (the paper's "real
data collected with the use of our robot").

:func:`collect` records per trial the true distance, the familiar-size estimate and the reach for
the ball centre (hand error, palm ahead of the shoulder), and probes the reach border;
:func:`walk_then_reach` measures every (walk, reach) command on the free robot
(:mod:`.command_outcomes`); :func:`measured_body` joins the two into the training body.  Both are
cached by a content hash of what determines them (the data config, the seed, the robot's code:
:func:`replication.core.cache.robot_code_version`), errors only: success is derived after loading
at the run's ``protocol.success_tolerance_cm`` (:func:`with_success`).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..core import paper
from ..core.config import BodyStandIn, ReplicationConfig, RobotSetup
from ..model.bodies import MeasuredBody
from . import command_outcomes, perception, reach as reach_mod, walk as walk_mod
from .sim import World



_SETUP = RobotSetup()


@dataclass(frozen=True)
class RobotDataConfig:
    """What the robot trials measure.  Trials, jitter and ball height are the run's (:meth:`for_run`:
    ``robot.*``; the defaults are the configuration's).  The trials cover the paper's input range
    (the camera-tested 13-142 cm) whatever input coding a variant gives the networks: they measure
    the body, not the model."""

    n_trials: int = _SETUP.training_trials  # trials over the whole input range
    distance_low_cm: float = paper.INPUT_RANGE_CM[0]
    distance_high_cm: float = paper.INPUT_RANGE_CM[1]
    lateral_jitter_cm: float = _SETUP.lateral_jitter_cm  # ball placed up to this far left/right of the line (seeded)
    ball_below_shoulder_cm: float = _SETUP.ball_below_shoulder_cm
    reach_up_to_cm: float = 34.0  # reaches are executed for balls up to here (beyond: the arm
    # ends at its border whatever the target, as the probes below show)
    border_probe_cm: tuple = (20.0, 21.0, 22.0, 23.0, 24.0, 26.0, 30.0)
    step_length_cm: float = BodyStandIn().step_length_cm  # the walking probe's: NAO doc's MaxStepX default
    walk_probe_steps: int = 3
    # These fixed-base trials evaluate each reach kinematically (IK solution set, palm by forward
    # kinematics): identical to the dynamic reach within 0.05 cm (test); True runs the dynamics.
    reach_dynamics: bool = False

    def __post_init__(self):
        if self.n_trials < 8:
            raise ValueError(f"n_trials = {self.n_trials}: need at least 8 trials")
        lo, hi = paper.INPUT_RANGE_CM
        if not (lo <= self.distance_low_cm < self.distance_high_cm <= hi):
            raise ValueError(f"distance range {self.distance_low_cm}-{self.distance_high_cm} cm must "
                             f"lie within the camera-tested {lo:g}-{hi:g} cm")

    @classmethod
    def for_run(cls, cfg: ReplicationConfig) -> "RobotDataConfig":
        """The trials a run's body is measured with: its ``robot.*`` set-up."""
        return cls(n_trials=cfg.robot.training_trials, lateral_jitter_cm=cfg.robot.lateral_jitter_cm,
                   ball_below_shoulder_cm=cfg.robot.ball_below_shoulder_cm)


def present_ball(w: World, distance_cm: float, lateral_cm: float = 0.0, reach: bool = True,
                 dynamics: bool = False) -> dict:
    """One trial: arms at rest, ball placed, camera estimate, and (optionally) a reach for it
    (its hand error; success is the caller's, at its tolerance)."""
    from . import body

    w.set_joints({**body.rest_arm_angles("L"), **body.rest_arm_angles("R")})
    w.place_ball(distance_cm / 100, lateral_m=lateral_cm / 100)
    est = perception.estimate_depth(w)
    out = {"estimate_cm": est.estimate_cm, "camera": est.camera}
    if reach:
        r = reach_mod.reach(w, w.ball.position, dynamics=dynamics)
        out.update(hand_error_cm=r.hand_error_cm, palm_ahead_cm=r.horizontal_reach_cm)
    return out


def _present_chunk(items: list, dynamics: bool, ball_below_cm: float | None) -> list[dict]:
    """:func:`present_ball` for each ``(distance_cm, lateral_cm, reach)`` in one freshly built
    fixed-base world, in order."""
    with World(fixed_base=True, ball_below_cm=ball_below_cm) as w:
        return [present_ball(w, d, y, reach=r, dynamics=dynamics) for d, y, r in items]


def present_many(items, dynamics: bool = False, workers: int | None = None, progress: bool = False,
                 desc: str = "robot trials", ball_below_cm: float | None = None) -> list[dict]:
    """:func:`present_ball` for each ``(distance_cm, lateral_cm, reach)`` on the fixed base, the
    items split over up to ``workers`` processes (:func:`.command_outcomes.default_workers`), each
    part in its own freshly built world.  Every trial sets the arms and places the ball anew, and
    the kinematic reach sets the pose rather than stepping, so a trial does not depend on the
    trials before it: the results are those of one world doing them all (a test checks it).  (A
    dynamic reach steps the world from where the last trial left it: with ``dynamics`` the items
    stay in one world.)"""
    items = [(float(d), float(y), bool(r)) for d, y, r in items]
    n = 1 if dynamics else command_outcomes.default_workers(workers)
    parts = [items[i * len(items) // n:(i + 1) * len(items) // n] for i in range(n)] if items else []
    parts = [p for p in parts if p]
    done = command_outcomes.run_in_processes(_present_chunk, [(p, dynamics, ball_below_cm) for p in parts], n,
                                             progress, desc)
    return [t for part in done for t in part]


def measure_presentations(distances_cm, lateral_cm, progress: bool = False, workers: int | None = None,
                          ball_below_cm: float | None = None) -> dict:
    """The test presentations as measured (fixed base): for distance ``distances_cm[i]`` and
    sideways offset ``lateral_cm[i][j]``, the camera estimate, the reach's hand error and how far
    ahead of the shoulder the palm ended, as lists ``[i][j]`` (split over the machine's cores,
    :func:`present_many`)."""
    d = [float(x) for x in distances_cm]
    lat = [[float(y) for y in row] for row in lateral_cm]
    T = len(lat[0]) if lat else 0
    est, err, ahead = (np.zeros((len(d), T)) for _ in range(3))
    cells = [(i, j) for i in range(len(d)) for j in range(T)]
    done = present_many([(d[i], lat[i][j], True) for i, j in cells], workers=workers, progress=progress,
                        desc="test presentations", ball_below_cm=ball_below_cm)
    for (i, j), t in zip(cells, done):
        est[i, j], err[i, j], ahead[i, j] = t["estimate_cm"], t["hand_error_cm"], t["palm_ahead_cm"]
    return {"estimate_cm": est.tolist(), "hand_error_cm": err.tolist(), "palm_ahead_cm": ahead.tolist()}


def collect(cfg: RobotDataConfig, rng: np.random.Generator, progress: bool = False,
            workers: int | None = None) -> dict:
    """Run the simulator; every random draw (distances, jitter) comes from ``rng``.  The trials and
    border probes are split over the machine's cores (:func:`present_many`: the same results as
    one process)."""
    u = rng.random((cfg.n_trials, 2))
    # Stratified over the range so that a few trials cover it evenly; jitter within strata.
    edges = np.linspace(cfg.distance_low_cm, cfg.distance_high_cm, cfg.n_trials + 1)
    true_cm = edges[:-1] + (edges[1:] - edges[:-1]) * u[:, 0]
    lateral_cm = cfg.lateral_jitter_cm * (2 * u[:, 1] - 1)
    rec = {k: [] for k in ("true_cm", "lateral_cm", "estimate_cm", "camera", "reached",
                           "hand_error_cm", "palm_ahead_cm", "residual_cm")}
    reached_all = [bool(true_cm[i] <= cfg.reach_up_to_cm) for i in range(cfg.n_trials)]
    items = [(float(true_cm[i]), float(lateral_cm[i]), reached_all[i]) for i in range(cfg.n_trials)]
    items += [(float(d), 0.0, True) for d in cfg.border_probe_cm]
    done = present_many(items, dynamics=cfg.reach_dynamics, workers=workers, progress=progress,
                        ball_below_cm=cfg.ball_below_shoulder_cm)
    for i in range(cfg.n_trials):
        reached, t = reached_all[i], done[i]
        rec["true_cm"].append(float(true_cm[i]))
        rec["lateral_cm"].append(float(lateral_cm[i]))
        rec["estimate_cm"].append(t["estimate_cm"])
        rec["camera"].append(t["camera"])
        if reached:
            rec["reached"].append(True)
            for k in ("hand_error_cm", "palm_ahead_cm"):
                rec[k].append(t[k])
            rec["residual_cm"].append(t["palm_ahead_cm"] - float(true_cm[i]))
        else:
            for k, v in (("reached", False), ("hand_error_cm", None),
                         ("palm_ahead_cm", None), ("residual_cm", None)):
                rec[k].append(v)
    probes = [{"target_cm": d, "palm_ahead_cm": t["palm_ahead_cm"], "hand_error_cm": t["hand_error_cm"]}
              for d, t in zip(cfg.border_probe_cm, done[cfg.n_trials:])]
    with World(fixed_base=False, ball_below_cm=cfg.ball_below_shoulder_cm) as w:
        walk_mod.settle_standing(w)
        wr = walk_mod.walk(w, cfg.walk_probe_steps, cfg.step_length_cm / 100)
    border = max(pr["palm_ahead_cm"] for pr in probes)
    return {
        "trials": rec,
        "border_probes": probes,
        "reach_border_cm": float(border),
        "walk": {"n_steps": wr.n_steps, "commanded_step_cm": wr.commanded_step_cm,
                 "advance_cm": wr.advance_cm, "achieved_step_cm": wr.achieved_step_cm,
                 "drift_cm": wr.drift_cm, "heading_change_deg": wr.heading_change_deg, "fell": wr.fell},
    }


def with_success(data: dict, success_tolerance_cm: float) -> dict:
    """The robot data with success derived at ``success_tolerance_cm`` (the run's
    ``protocol.success_tolerance_cm``): per trial (``trials.success``; trials not reached are
    failures), per border probe, the largest successful probe, and the tolerance used."""
    tol = float(success_tolerance_cm)
    if not tol > 0:
        raise ValueError(f"success tolerance {success_tolerance_cm} cm: give a tolerance > 0")
    t = data["trials"]
    success = [bool(r and e < tol) for r, e in zip(t["reached"], t["hand_error_cm"])]
    probes = [{**pr, "success": bool(pr["hand_error_cm"] < tol)} for pr in data["border_probes"]]
    ok = [pr["target_cm"] for pr in probes if pr["success"]]
    return {**data, "trials": {**t, "success": success}, "border_probes": probes,
            "largest_successful_probe_cm": float(max(ok)) if ok else None,
            "success_tolerance_cm": tol}


def load_or_collect(cfg: RobotDataConfig, seed: int, cache_dir: Path | None = None,
                    progress: bool = False, *, success_tolerance_cm: float) -> dict:
    """The robot data for ``(cfg, seed)``: from the cache if its content hash matches, else
    simulated; success derived at ``success_tolerance_cm`` after loading (:func:`with_success`)."""
    from ..core.cache import cached_json

    def compute():
        data = collect(cfg, np.random.default_rng(seed), progress=progress)
        return {**data, "config": asdict(cfg), "seed": seed}

    raw = cached_json("robot-trials", [asdict(cfg), seed], compute, cache_dir)
    return with_success(raw, success_tolerance_cm)


def walk_then_reach(step_length_cm: float, n_steps_max: int, targets_cm, cache_dir=None,
                    progress: bool = False, *, lateral_jitter_cm: float, ball_below_cm: float,
                    lateral_points: int = command_outcomes.LATERAL_GRID_POINTS) -> dict:
    """The free robot's walk-then-reach table (:func:`.command_outcomes.measure_walk_then_reach`)
    on the lateral grid spanning the presentations' sideways jitter (``lateral_jitter_cm``, the
    run's ``robot.lateral_jitter_cm``: one body for training and test), the ball centre
    ``ball_below_cm`` below the shoulder (``robot.ball_below_shoulder_cm``).

    Cached row by row (one entry per step count, :func:`walk_then_reach_row_key`), the rows not
    cached measured together: tables that differ only in the step length share their standing row,
    and a table with more step counts reuses the rows of one with fewer."""
    from ..core.cache import cached_json_many

    if n_steps_max < 0:
        raise ValueError(f"n_steps_max = {n_steps_max}: give a step count >= 0")
    targets = [float(t) for t in targets_cm]
    grid = command_outcomes.lateral_grid(lateral_jitter_cm, lateral_points)
    counts = list(range(int(n_steps_max) + 1))

    def compute(missing):
        return command_outcomes.measure_walk_then_reach_rows([counts[i] for i in missing], step_length_cm,
                                                             targets, grid, progress, ball_below_cm=ball_below_cm)

    rows = cached_json_many("walk-then-reach-row",
                            [walk_then_reach_row_key(step_length_cm, n, targets, grid, ball_below_cm) for n in counts],
                            compute, cache_dir)
    table = command_outcomes.walk_then_reach_table(rows, step_length_cm, targets, grid, ball_below_cm)
    return {**table, "lateral_jitter_cm": float(lateral_jitter_cm)}


def walk_then_reach_row_key(step_length_cm: float, n_steps: int, targets_cm, grid, ball_below_cm: float) -> list:
    """The key parts of one row of the walk-then-reach table: the step length (``None`` for the
    standing row, which takes no step), the step count, the reach targets, the lateral grid and
    the ball height."""
    step = float(step_length_cm) if n_steps > 0 else None
    return [step, int(n_steps), [float(t) for t in targets_cm], [float(y) for y in grid], float(ball_below_cm)]


def _body_has_lateral_axis() -> bool:
    import dataclasses

    return "lateral_cm" in {f.name for f in dataclasses.fields(MeasuredBody)}


def palm_table(walk_table: dict) -> tuple[np.ndarray, np.ndarray]:
    """The table's lateral grid (L,) and palms (n_steps, K, L, 3); a table measured before the
    lateral axis existed (palms (n_steps, K, 3)) is the grid ``(0,)``."""
    palms = np.array(walk_table["palm_rel_initial_shoulder_cm"], float)
    if palms.ndim == 3:
        palms = palms[:, :, None, :]
    grid = np.array(walk_table.get("lateral_cm", [0.0]), float)
    if palms.shape[2] != len(grid):
        raise ValueError(f"walk-then-reach table: {palms.shape[2]} lateral columns for the grid {grid.tolist()}")
    return grid, palms


def measured_body(data: dict, walk_table: dict, success_tolerance_cm: float,
                  estimate_calibration: float = 0.0) -> MeasuredBody:
    """The body the networks train on: the robot's estimates (times 1 + ``estimate_calibration``),
    its measured reach commands on the table's lateral grid, the sideways jitter the test
    presentations have (the table's ``lateral_jitter_cm``), and the measured advance of each step
    count (see :class:`~replication.model.bodies.MeasuredBody`).

    With a ``MeasuredBody`` that has no lateral axis yet, the body gets the palms on the shoulder
    line (offset 0, interpolated linearly in the grid if 0 is not a grid point)."""
    t = data["trials"]
    w = walk_table
    est = np.array(t["estimate_cm"]) * (1.0 + estimate_calibration)
    grid, palms = palm_table(w)
    common = dict(true_cm=np.array(t["true_cm"]), estimate_cm=est, targets_cm=np.array(w["targets_cm"]),
                  below_cm=w["ball_below_shoulder_cm"], advance_cm=np.array(w["advance_cm"]),
                  success_tolerance_cm=success_tolerance_cm)
    if _body_has_lateral_axis():
        return MeasuredBody(palm_cm=palms, lateral_cm=tuple(grid.tolist()),
                            lateral_jitter_cm=float(w.get("lateral_jitter_cm", 0.0)), **common)
    return MeasuredBody(palm_cm=interpolate_lateral(grid, palms, 0.0), **common)


def interpolate_lateral(grid: np.ndarray, palms: np.ndarray, lateral_cm) -> np.ndarray:
    """Palms (n_steps, K, L, 3) interpolated linearly in the sideways offset to ``lateral_cm``
    (scalar: (n_steps, K, 3)); offsets outside the grid are refused."""
    y = float(lateral_cm)
    if len(grid) == 1:
        if abs(y - grid[0]) > 1e-9:
            raise ValueError(f"offset {y} cm: the table was measured at {grid[0]} cm only")
        return palms[:, :, 0]
    if y < grid[0] - 1e-9 or y > grid[-1] + 1e-9:
        raise ValueError(f"offset {y} cm lies outside the measured lateral grid {grid[0]:g}..{grid[-1]:g} cm")
    i = int(np.clip(np.searchsorted(grid, y) - 1, 0, len(grid) - 2))
    f = (y - grid[i]) / (grid[i + 1] - grid[i])
    return (1 - f) * palms[:, :, i] + f * palms[:, :, i + 1]
