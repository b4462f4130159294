"""The reaching skill: move the palm point to a commanded target.

Damped-least-squares inverse kinematics over the five arm joints (ShoulderPitch, ShoulderRoll,
ElbowYaw, ElbowRoll, WristYaw) with the documented joint limits, then position control of those
joints over simulated time.  A target beyond the arm converges to the arm's closest pose, so a
ball at 23 or 26 cm is missed because the arm is 21.9 cm long, not because of a rule.  The error
that is always recorded is the palm point's distance to the ball centre at the end of the motion;
success is that error below the run's ``protocol.success_tolerance_cm`` (judged only when the
caller gives it: the skill itself knows no tolerance).  Self-collision is on in the world; any contact between the arm
and the rest of the body at the end is recorded.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import body
from .sim import TIME_STEP, World, quiet_native_output

REACH_SECONDS = 1.5


@dataclass
class ReachResult:
    target: np.ndarray
    palm: np.ndarray
    hand_error_cm: float  # palm to the commanded target (the ball centre when reaching for it)
    success: bool | None  # error < the caller's tolerance; None when no tolerance was given
    horizontal_reach_cm: float  # palm ahead of the shoulder at the end
    self_contact: bool
    joint_angles_deg: dict


#: The IK's start: a forward, slightly bent arm (left side; degrees), so the damped iteration stays
#: on the natural branch.
IK_START_DEG = (0.0, 5.0, 0.0, -30.0, 0.0)


def solve_ik(world: World, target: np.ndarray, side: str = "L", iterations: int = 200,
             damping: float = 0.02, start_deg=IK_START_DEG) -> dict[str, float]:
    """Joint angles that bring the palm point closest to ``target`` within the joint limits
    (damped least squares from ``start_deg``, left-side signs; a local search)."""
    p = world.p
    names = [f"{side}{j}" for j in body.ARM_JOINTS]
    idx = [world.joint[n][0] for n in names]
    lo = np.array([world.joint[n][1] for n in names])
    hi = np.array([world.joint[n][2] for n in names])
    mirror = np.array([1, 1, 1, 1, 1]) if side == "L" else np.array([1, -1, -1, -1, -1])
    q = np.clip(np.radians(np.asarray(start_deg, float)) * mirror, lo, hi)
    n_dof = sum(1 for j in range(p.getNumJoints(world.robot, physicsClientId=world.cid))
                if p.getJointInfo(world.robot, j, physicsClientId=world.cid)[2] != p.JOINT_FIXED)
    movable = [j for j in range(p.getNumJoints(world.robot, physicsClientId=world.cid))
               if p.getJointInfo(world.robot, j, physicsClientId=world.cid)[2] != p.JOINT_FIXED]
    saved = {j: p.getJointState(world.robot, j, physicsClientId=world.cid)[0] for j in idx}
    palm = world.link["%sPalm" % side]
    for _ in range(iterations):
        for j, qi in zip(idx, q):
            p.resetJointState(world.robot, j, float(qi), physicsClientId=world.cid)
        pos = np.array(p.getLinkState(world.robot, palm, computeForwardKinematics=True,
                                      physicsClientId=world.cid)[4])
        err = target - pos
        if np.linalg.norm(err) < 1e-5:
            break
        qs = [p.getJointState(world.robot, j, physicsClientId=world.cid)[0] for j in movable]
        with quiet_native_output():  # Bullet warns (C-level) about the 45-degree hip axis
            jac_t, _ = p.calculateJacobian(world.robot, palm, [0, 0, 0], qs, [0.0] * n_dof,
                                           [0.0] * n_dof, physicsClientId=world.cid)
        J = np.array(jac_t)
        base = J.shape[1] - n_dof  # a floating base adds 6 leading columns
        J = J[:, [base + movable.index(j) for j in idx]]
        dq = J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(3), err)
        q = np.clip(q + np.clip(dq, -0.2, 0.2), lo, hi)
    for j, qi in saved.items():
        p.resetJointState(world.robot, j, qi, physicsClientId=world.cid)
    return dict(zip(names, q.tolist()))


def reach(world: World, target, side: str = "L", seconds: float = REACH_SECONDS,
          success_tolerance_cm: float | None = None, dynamics: bool = True,
          start_deg=IK_START_DEG) -> ReachResult:
    """Reach for ``target`` (world coordinates, m) and report where the palm ended up.

    ``dynamics=True`` executes the IK solution under position control for ``seconds`` of simulated
    time (torque-limited motors, gravity, a free base reacting); ``dynamics=False`` sets the IK
    solution directly and reads the palm by forward kinematics -- on a fixed base the two agree
    (tested on a grid of distances: within 0.05 cm; measured ~0.0001 cm), at a fraction of the
    cost.  On a free base the torso sways while the arm moves, so walking trials keep dynamics.
    ``start_deg`` is the IK's start (:func:`solve_ik`).  ``success`` is the error below
    ``success_tolerance_cm`` (pass the run's ``protocol.success_tolerance_cm``); without a
    tolerance it is ``None`` -- the error is always there.
    """
    target = np.asarray(target, float)
    angles = solve_ik(world, target, side, start_deg=start_deg)
    p = world.p
    world.set_joints(angles, reset=not dynamics)
    if dynamics:
        world.step(int(round(seconds / TIME_STEP)))
    else:
        # No step is taken, so contacts are computed for the posed robot explicitly.
        p.performCollisionDetection(physicsClientId=world.cid)
    palm = world.link_position(f"{side}Palm")
    sh = world.shoulder_position(side)
    err = float(np.linalg.norm(palm - target))
    arm_links = {world.link[f"{side}{n}"] for n in ("Bicep", "ForeArm", "Hand")}
    contact = any(c[3] in arm_links or c[4] in arm_links
                  for c in p.getContactPoints(world.robot, world.robot, physicsClientId=world.cid)) \
        or world.arm_touches_torso(side)
    got = world.joint_angles(list(angles))
    success = None if success_tolerance_cm is None else bool(100 * err < success_tolerance_cm)
    return ReachResult(target, palm, 100 * err, success, 100 * float(palm[0] - sh[0]),
                       bool(contact), {n: math.degrees(a) for n, a in zip(angles, got)})
