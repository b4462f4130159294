"""The reaching skill: move the palm point to a commanded target.

The pose is the best one the arm has: of all poses of the five arm joints (ShoulderPitch,
ShoulderRoll, ElbowYaw, ElbowRoll, WristYaw) within their documented limits, the one whose palm
point is closest to the target (:func:`.arm.best_pose`: a global grid search, then a bounded local
refinement; the test suite checks it against an independent dense search on a grid of balls at
three heights, 13-30 cm), refusing
poses that put the arm into the chest, the head, the other arm or a thigh.  The chosen joint angles
are then executed under position control over simulated time (torque- and speed-capped motors).
A target beyond the arm gets the arm's closest pose, so a far ball is missed because the arm is too
short, not because of a rule.  The error that is always recorded is the palm point's distance to
the ball centre at the end of the motion; success is that error below the run's
``protocol.success_tolerance_cm`` (judged only when the caller gives it: the skill itself knows no
tolerance).  The chest, head and limbs are solid in the dynamics (see :class:`.sim.World`); any
contact between the arm and the rest of the body at the end is recorded.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import arm, body
from .sim import TIME_STEP, World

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


def torso_pose(world: World) -> tuple[np.ndarray, np.ndarray]:
    """The torso frame's origin (m) and rotation matrix in the world (the base's inertial frame
    has no rotation in the URDF, so the base orientation is the torso frame's)."""
    _pos, orn = world.p.getBasePositionAndOrientation(world.robot, physicsClientId=world.cid)
    return world.link_position("torso"), np.array(world.p.getMatrixFromQuaternion(orn)).reshape(3, 3)


def arm_is_clear(world: World, side: str, q) -> bool:
    """True if the ``side`` arm at pose ``q`` (rad, ARM_JOINTS order) stays out of the chest, the
    head, the other arm and the legs (closest points; the arm's joints are put back after)."""
    p = world.p
    idx = [world.joint[f"{side}{j}"][0] for j in body.ARM_JOINTS]
    saved = [p.getJointState(world.robot, j, physicsClientId=world.cid)[:2] for j in idx]
    for j, qi in zip(idx, q):
        p.resetJointState(world.robot, j, float(qi), physicsClientId=world.cid)
    clear = world.arm_penetration_m(side) <= 0.0
    for j, (qi, vi) in zip(idx, saved):
        p.resetJointState(world.robot, j, qi, targetVelocity=vi, physicsClientId=world.cid)
    return clear


def solve_ik(world: World, target: np.ndarray, side: str = "L") -> dict[str, float]:
    """Joint angles that bring the palm point closest to ``target`` (world, m) within the joint
    limits, refusing poses that put the arm into the body: :func:`.arm.best_pose` (a global
    search over the arm's five joints, then a bounded local refinement) in the torso frame as it
    stands now."""
    origin, rot = torso_pose(world)
    local = rot.T @ (np.asarray(target, float) - origin)
    q, _err = arm.best_pose(local, side, clear=lambda qq: arm_is_clear(world, side, qq))
    return {f"{side}{j}": float(a) for j, a in zip(body.ARM_JOINTS, q)}


def reach(world: World, target, side: str = "L", seconds: float = REACH_SECONDS,
          success_tolerance_cm: float | None = None, dynamics: bool = True) -> ReachResult:
    """Reach for ``target`` (world coordinates, m) and report where the palm ended up.

    ``dynamics=True`` executes the IK solution under position control for ``seconds`` of simulated
    time (torque-limited motors, gravity, a free base reacting); ``dynamics=False`` sets the IK
    solution directly and reads the palm by forward kinematics -- on a fixed base the two agree
    (the test suite requires less than 0.05 cm on a grid of balls; the robot chapter prints the
    measured difference), at a fraction of the cost.  On a free base the torso sways while the
    arm moves, so walking trials keep dynamics.
    The pose is :func:`solve_ik`'s (the best one, arm out of the body).  ``success`` is the error below
    ``success_tolerance_cm`` (pass the run's ``protocol.success_tolerance_cm``); without a
    tolerance it is ``None`` -- the error is always there.
    """
    target = np.asarray(target, float)
    angles = solve_ik(world, target, side)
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
