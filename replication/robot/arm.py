"""The arm's kinematics and the reach's search for the best pose.

:func:`palm_in_torso` is the forward kinematics of one arm (ShoulderPitch, ShoulderRoll, ElbowYaw,
ElbowRoll, WristYaw) from :mod:`.body`'s link lengths, in the torso frame, for many poses at once
(it equals PyBullet's forward kinematics of the generated URDF: tested).  :func:`best_pose` finds
the pose within the joint limits that brings the palm point closest to a target: a global search
(the nearest poses of a precomputed grid over the five joints, :data:`SEARCH_GRID_POINTS`) followed
by a bounded local refinement (L-BFGS-B, exact gradient) from each of the :data:`SEARCH_SEEDS`
best grid poses and from the natural pose :data:`PREFERRED_DEG`.  Inside the arm's reach many poses
put the palm on the target; of those within :data:`TIE_CM` of the best the one nearest the natural
pose (in joint space) is returned, so the arm keeps its natural branch.  The grid is computed once
per process; solved targets are memoised by the bytes of the target (a content key).
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from . import body

#: Grid points per arm joint (ARM_JOINTS order) of the global search: evenly over each joint's
#: range, ends included (a numerical choice; the test suite checks the result against an
#: independent dense search).
SEARCH_GRID_POINTS = (13, 9, 13, 9, 7)
#: How many of the nearest grid poses are refined.
SEARCH_SEEDS = 24
#: The natural pose (degrees, left-side signs): a forward, slightly bent arm.  Also refined from,
#: and the tie-break among equally good poses.
PREFERRED_DEG = (0.0, 5.0, 0.0, -30.0, 0.0)
#: Poses whose palm error is within this of the best (cm) count as equally good.
TIE_CM = 1e-4
#: How many grid poses (nearest first) a refused target falls back to.
FALLBACK_POSES = 5000
_MIRROR = np.array([1.0, -1.0, -1.0, -1.0, -1.0])  # right arm: roll and yaw joints change sign


def limits_rad(side: str) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) joint limits (rad) of the ``side`` arm, rounded as the URDF states them."""
    lo, hi = [], []
    for k in body.ARM_JOINTS:
        a, b = body.ARM_LIMITS_DEG[k]
        if side == "R" and k != "ShoulderPitch":
            a, b = -b, -a
        lo.append(round(math.radians(a), 6))
        hi.append(round(math.radians(b), 6))
    return np.array(lo), np.array(hi)


def _rot(axis: str, q: np.ndarray) -> np.ndarray:
    """Rotation matrices (N, 3, 3) about the ``axis`` ("x", "y", "z") by angles ``q`` (N,)."""
    c, s = np.cos(q), np.sin(q)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    r = np.zeros((len(q), 3, 3))
    r[:, 3 - i - j, 3 - i - j] = 1.0
    r[:, i, i] = c
    r[:, j, j] = c
    r[:, i, j] = -s
    r[:, j, i] = s
    return r


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1], a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=-1)


def arm_frames(q, side: str = "L"):
    """Palm position (N, 3) and the Jacobian (N, 3, 5) of the palm w.r.t. the five joints, torso
    frame, for poses ``q`` (N, 5) rad (the URDF's chain: pitch about y, roll about z, elbow yaw
    about x at the elbow offset, elbow roll about z, wrist yaw about x, then the palm offset)."""
    q = np.atleast_2d(np.asarray(q, float))
    sy = 1.0 if side == "L" else -1.0
    shoulder = np.array([0.0, sy * body.SHOULDER_OFFSET_Y, body.SHOULDER_OFFSET_Z])
    r1 = _rot("y", q[:, 0])
    r2 = r1 @ _rot("z", q[:, 1])
    elbow = shoulder + r2 @ np.array([body.UPPER_ARM_LENGTH, sy * body.ELBOW_OFFSET_Y, 0.0])
    r3 = r2 @ _rot("x", q[:, 2])
    r4 = r3 @ _rot("z", q[:, 3])
    wrist = elbow + r4[:, :, 0] * body.LOWER_ARM_LENGTH
    r5 = r4 @ _rot("x", q[:, 4])
    palm = wrist + r5 @ np.array([body.HAND_OFFSET_X, 0.0, -body.HAND_OFFSET_Z])
    axes = (r1[:, :, 1], r2[:, :, 2], r2[:, :, 0], r3[:, :, 2], r4[:, :, 0])
    origins = (shoulder, shoulder, elbow, elbow, wrist)
    jac = np.stack([_cross(a, palm - o) for a, o in zip(axes, origins)], axis=-1)
    return palm, jac


def palm_in_torso(q, side: str = "L") -> np.ndarray:
    """Palm point (N, 3), torso frame (m), for arm poses ``q`` (N, 5) rad."""
    return arm_frames(q, side)[0]


@lru_cache(maxsize=2)
def _grid(side: str) -> tuple[np.ndarray, np.ndarray]:
    """The search grid's poses (N, 5) and palms (N, 3): the shoulder's rotations applied to the
    forearm-and-hand vectors (the same kinematics as :func:`arm_frames`, factored for speed)."""
    lo, hi = limits_rad(side)
    g = [np.linspace(a, b, n) for a, b, n in zip(lo, hi, SEARCH_GRID_POINTS)]
    sy = 1.0 if side == "L" else -1.0
    q3, q4, q5 = (a.ravel() for a in np.meshgrid(g[2], g[3], g[4], indexing="ij"))
    hand = _rot("x", q5) @ np.array([body.HAND_OFFSET_X, 0.0, -body.HAND_OFFSET_Z])
    fore = np.einsum("nij,nj->ni", _rot("z", q4), hand + [body.LOWER_ARM_LENGTH, 0.0, 0.0])
    fore = np.einsum("nij,nj->ni", _rot("x", q3), fore) + [body.UPPER_ARM_LENGTH, sy * body.ELBOW_OFFSET_Y, 0.0]
    q1, q2 = (a.ravel() for a in np.meshgrid(g[0], g[1], indexing="ij"))
    r12 = _rot("y", q1) @ _rot("z", q2)
    palms = np.einsum("aij,bj->abi", r12, fore).reshape(-1, 3)
    palms += [0.0, sy * body.SHOULDER_OFFSET_Y, body.SHOULDER_OFFSET_Z]
    q = np.concatenate([np.repeat(np.stack([q1, q2], 1), len(q3), 0),
                        np.tile(np.stack([q3, q4, q5], 1), (len(q1), 1))], 1)
    return q, palms


def _gradient(q: np.ndarray, target: np.ndarray, side: str):
    p, j = arm_frames(q, side)
    e = p - target
    return 0.5 * np.sum(e * e, axis=1), np.einsum("nki,nk->ni", j, e)


def _refine(q0: np.ndarray, target: np.ndarray, side: str, lo, hi, iterations: int = 40,
            settled: int = 3, min_iterations: int = 10):
    """Minimise 1/2 |palm - target|^2 from each start ``q0`` (K, 5) at once within [lo, hi]:
    projected Newton steps (exact gradient, Hessian by differences of it), Levenberg-damped,
    joints held at a bound the gradient pushes against.  Stops when every start has converged,
    or (after ``min_iterations``) when the best error has moved less than 1e-9 m for ``settled``
    iterations.  Returns poses (K, 5) and errors (K,) m."""
    q = np.clip(np.asarray(q0, float), lo, hi)
    k = len(q)
    mu = np.full(k, 1e-4)
    h = 1e-6
    eye = np.eye(5)
    f, g = _gradient(q, target, side)
    best, still = float(np.min(f)), 0
    for it in range(iterations):
        qs = np.concatenate([q[:, None, :] + h * eye[None], q[:, None, :] - h * eye[None]], 1)
        _fs, gs = _gradient(qs.reshape(-1, 5), target, side)
        gs = gs.reshape(k, 10, 5)
        hess = (gs[:, :5] - gs[:, 5:]) / (2 * h)
        hess = 0.5 * (hess + np.swapaxes(hess, 1, 2))
        active = ((q <= lo + 1e-12) & (g > 0)) | ((q >= hi - 1e-12) & (g < 0))
        free = ~active
        m = free[:, :, None] & free[:, None, :]
        hf = np.where(m, hess, 0.0) + np.where(active[:, :, None], eye, 0.0)
        lam = np.linalg.eigvalsh(hf)[:, 0]
        hf = hf + (np.maximum(0.0, -lam) + mu)[:, None, None] * eye
        step = -np.linalg.solve(hf, np.where(free, g, 0.0)[..., None])[..., 0]
        q_new = np.clip(q + step, lo, hi)
        f_new, g_new = _gradient(q_new, target, side)
        better = f_new < f
        q = np.where(better[:, None], q_new, q)
        f = np.where(better, f_new, f)
        g = np.where(better[:, None], g_new, g)
        mu = np.where(better, np.maximum(mu / 4, 1e-12), mu * 8)
        pg = np.where(((q <= lo + 1e-12) & (g > 0)) | ((q >= hi - 1e-12) & (g < 0)), 0.0, g)
        if np.all((np.abs(pg).max(axis=1) < 1e-14) | (mu > 1e3)):
            break
        e_old, e_new = math.sqrt(2 * best), math.sqrt(2 * float(np.min(f)))
        still = still + 1 if e_old - e_new < 1e-9 else 0
        best = float(np.min(f))
        if it + 1 >= min_iterations and still >= settled:
            break
    return q, np.sqrt(2 * f)


def candidate_poses(target_torso, side: str = "L") -> list[tuple[float, np.ndarray]]:
    """The refined candidates (palm error m, pose rad), best first; among those within
    :data:`TIE_CM` of the best, the one nearest the natural pose comes first."""
    target = np.asarray(target_torso, float)
    lo, hi = limits_rad(side)
    q_grid, p_grid = _grid(side)
    d2 = np.sum((p_grid - target) ** 2, axis=1)
    near = np.argpartition(d2, SEARCH_SEEDS)[:SEARCH_SEEDS]
    near = near[np.lexsort((near, d2[near]))]  # deterministic order: distance, then index
    pref = np.clip(np.radians(PREFERRED_DEG) * (_MIRROR if side == "R" else 1.0), lo, hi)
    qs, errs = _refine(np.vstack([q_grid[near], pref]), target, side, lo, hi)
    out = list(zip(qs, errs.tolist()))
    best = min(errs)
    tie = TIE_CM / 100

    def key(item):
        q, e = item
        return (0 if e <= best + tie else 1, float(np.sum((q - pref) ** 2)) if e <= best + tie else e)

    return [(e, q) for q, e in sorted(out, key=key)]


_MEMO: dict = {}


def best_pose(target_torso, side: str = "L", clear=None) -> tuple[np.ndarray, float]:
    """The arm pose (rad, ARM_JOINTS order) that minimises the palm's distance to
    ``target_torso`` (torso frame, m) within the joint limits, and that distance (m).

    ``clear(q)`` (optional) says whether a pose keeps the arm out of the body; poses that fail it
    are refused (the next candidate is taken, then the nearest clear pose among the
    :data:`FALLBACK_POSES` grid poses nearest the target)."""
    target = np.asarray(target_torso, float)
    key = (side, target.tobytes())
    cands = _MEMO.get(key)
    if cands is None:
        cands = candidate_poses(target, side)
        if len(_MEMO) > 4096:
            _MEMO.clear()
        _MEMO[key] = cands
    for e, q in cands:
        if clear is None or clear(q):
            return q.copy(), e
    q_grid, p_grid = _grid(side)
    d2 = np.sum((p_grid - target) ** 2, axis=1)
    for i in np.argsort(d2, kind="stable")[:FALLBACK_POSES]:
        if clear(q_grid[i]):
            return q_grid[i].copy(), float(math.sqrt(d2[i]))
    raise RuntimeError(f"none of the {FALLBACK_POSES} grid poses nearest the target "
                       f"{np.round(100 * target, 2).tolist()} cm (torso frame) keeps the arm out of the body")
