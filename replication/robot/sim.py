"""PyBullet world for the simulated NAO: DIRECT mode, fixed time step, explicit stepping.

Nothing here draws random numbers; callers pass what varies (ball distance, jitter drawn from their
own Generator).  Two worlds built with the same arguments evolve identically.
"""
from __future__ import annotations

import contextlib
import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.config import RobotSetup
from . import body, stance
from .mesh import BALL_MESH_SUBDIVISIONS, icosphere_obj  # noqa: F401 (the ball's mesh)

TIME_STEP = 1.0 / 240.0
BALL_RADIUS = 0.03  # m; the paper's photographed ball is a few cm across (OPEN)
#: The ball centre's height below the shoulder joint (cm) when a caller gives none: the run's
#: ``robot.ball_below_shoulder_cm`` default (the pipeline passes the run's own value).
DEFAULT_BALL_BELOW_CM = RobotSetup().ball_below_shoulder_cm


def resolve_ball_below_cm(given: float | None = None) -> float:
    """The ball height (cm below the shoulder) a measurement uses: the caller's, else the default."""
    return DEFAULT_BALL_BELOW_CM if given is None else float(given)

BALL_RGBA = (0.85, 0.08, 0.08, 1.0)
DOWEL_RGBA = (0.55, 0.42, 0.28, 1.0)


@contextlib.contextmanager
def quiet_native_output():
    """Silence C-level stdout/stderr while Bullet talks.

    pybullet prints its build time at import and warnings from native code; executed notebooks
    treat any stderr as a failure, so fds 1 and 2 are redirected for the duration.
    """
    import sys

    for s in (sys.stdout, sys.stderr):
        try:
            s.flush()
        except Exception:  # noqa: BLE001 - a closed stream has nothing to flush
            pass
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    try:
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)




def import_pybullet():
    with quiet_native_output():
        import pybullet
        import pybullet_data
    return pybullet, pybullet_data


class LoadMonitor:
    """The largest applied torque (N m) and joint speed (rad/s) each joint reached while attached
    (``world.load_monitor = LoadMonitor()``): checks that no motion exceeds NAO's actuators."""

    def __init__(self):
        self.torque: dict[str, float] = {}
        self.speed: dict[str, float] = {}

    def record(self, world: "World") -> None:
        for name, (j, _, _) in world.joint.items():
            _, v, _, tau = world.p.getJointState(world.robot, j, physicsClientId=world.cid)
            self.torque[name] = max(self.torque.get(name, 0.0), abs(tau))
            self.speed[name] = max(self.speed.get(name, 0.0), abs(v))

    def excess(self, world: "World", tol: float = 1e-6) -> list[str]:
        """Joints whose recorded torque or speed went past the URDF's limit (empty if none)."""
        out = []
        for name, (effort, velocity) in world.actuator.items():
            if self.torque.get(name, 0.0) > effort + tol:
                out.append(f"{name}: torque {self.torque[name]:.3f} > {effort} N m")
            if self.speed.get(name, 0.0) > velocity + tol:
                out.append(f"{name}: speed {self.speed[name]:.3f} > {velocity} rad/s")
        return out


@dataclass
class Ball:
    body_id: int
    dowel_id: int
    position: np.ndarray


class World:
    """One DIRECT-mode PyBullet world with the NAO standing on a floor.

    ``fixed_base=True`` bolts the torso in place (reaching trials: the robot does not lean or
    step); ``False`` leaves it free on its feet (walking).  ``effort_scale`` multiplies every
    motor's torque cap (1: NAO's published limits; other values only for counterfactual checks of
    what the caps do, :mod:`.actuators`).
    """

    def __init__(self, fixed_base: bool = True, urdf_dir: str | Path | None = None,
                 effort_scale: float = 1.0, ball_below_cm: float | None = None):
        if not effort_scale > 0:
            raise ValueError(f"effort_scale = {effort_scale}: give a positive multiple of the torque caps")
        self.ball_below_m = resolve_ball_below_cm(ball_below_cm) / 100
        self.effort_scale = float(effort_scale)
        p, pd = import_pybullet()
        self.p = p
        self.fixed_base = fixed_base
        with quiet_native_output():
            self.cid = p.connect(p.DIRECT)
        p.resetSimulation(physicsClientId=self.cid)
        p.setTimeStep(TIME_STEP, physicsClientId=self.cid)
        p.setGravity(0, 0, -9.81, physicsClientId=self.cid)
        p.setPhysicsEngineParameter(deterministicOverlappingPairs=1, numSolverIterations=100,
                                    physicsClientId=self.cid)
        self._tmp = None
        if urdf_dir is None:
            self._tmp = tempfile.TemporaryDirectory(prefix="nao-urdf-")
            urdf_dir = self._tmp.name
        urdf = body.write_urdf(Path(urdf_dir))
        self._ball_mesh = Path(urdf_dir) / "ball_icosphere.obj"
        self._ball_mesh.write_text(icosphere_obj())
        self.floor = p.loadURDF(os.path.join(pd.getDataPath(), "plane.urdf"), physicsClientId=self.cid)
        p.changeDynamics(self.floor, -1, lateralFriction=1.0, physicsClientId=self.cid)
        # Self-collision except between a link and any of its ancestors (so the capsules meeting at
        # an elbow or a hip do not fight).  The torso's box sits on its own massless child link
        # (``body.TORSO_SHELL``), an ancestor of no other link, so arm-torso, hand-head and
        # leg-torso contacts are solid in the dynamics, not only detected.
        flags = p.URDF_USE_SELF_COLLISION | p.URDF_USE_SELF_COLLISION_EXCLUDE_ALL_PARENTS
        with quiet_native_output():
            self.robot = p.loadURDF(str(urdf), basePosition=(0, 0, stance.standing_height()),
                                    useFixedBase=fixed_base, flags=flags, physicsClientId=self.cid)
        self.joint = {}
        self.actuator = {}
        self.link = {}
        for j in range(p.getNumJoints(self.robot, physicsClientId=self.cid)):
            info = p.getJointInfo(self.robot, j, physicsClientId=self.cid)
            self.link[info[12].decode()] = j
            if info[2] == p.JOINT_REVOLUTE:
                self.joint[info[1].decode()] = (j, info[8], info[9])
                # (torque limit N m, velocity limit rad/s) as the URDF states them
                self.actuator[info[1].decode()] = (info[10], info[11])
        for name in ("LFoot", "RFoot"):
            p.changeDynamics(self.robot, self.link[name], lateralFriction=1.0, physicsClientId=self.cid)
        self.ball: Ball | None = None
        # The stance (knees slightly bent) with the torso at its standing height: the soles rest on
        # the floor, also when the base is bolted in place.
        self.set_joints({**body.rest_arm_angles("L"), **body.rest_arm_angles("R"), **stance.stance_angles()})

    def close(self):
        if self.cid is not None:
            self.p.disconnect(physicsClientId=self.cid)
            self.cid = None
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- state ---------------------------------------------------------------------------
    def set_joints(self, angles: dict[str, float], *, reset: bool = True):
        """Command joint angles (radians) under position control; ``reset`` also puts the joints
        there at once.  Every motor is capped at its joint's published torque limit and moves at
        ``body.COMMAND_SPEED_RAD_S`` at most (below every published velocity limit)."""
        p = self.p
        for name, q in angles.items():
            j, lo, hi = self.joint[name]
            if not (lo - 1e-6 <= q <= hi + 1e-6):
                raise ValueError(f"joint {name} = {math.degrees(q):.2f} deg is outside its limits "
                                 f"[{math.degrees(lo):.2f}, {math.degrees(hi):.2f}] deg")
            q = min(max(q, lo), hi)  # only the URDF's 6-decimal rounding of the limit itself
            if reset:
                p.resetJointState(self.robot, j, q, physicsClientId=self.cid)
            effort, velocity = self.actuator[name]
            p.setJointMotorControl2(self.robot, j, p.POSITION_CONTROL, targetPosition=q,
                                    force=self.effort_scale * effort,
                                    maxVelocity=min(body.COMMAND_SPEED_RAD_S, velocity),
                                    physicsClientId=self.cid)

    def joint_angles(self, names) -> np.ndarray:
        return np.array([self.p.getJointState(self.robot, self.joint[n][0], physicsClientId=self.cid)[0]
                         for n in names])

    def link_position(self, name: str) -> np.ndarray:
        if name == "torso":
            # PyBullet reports the base's centre of mass; the torso frame sits at the URDF origin.
            com, orn = self.p.getBasePositionAndOrientation(self.robot, physicsClientId=self.cid)
            local = self.p.getDynamicsInfo(self.robot, -1, physicsClientId=self.cid)[3]
            rot = np.array(self.p.getMatrixFromQuaternion(orn)).reshape(3, 3)
            return np.array(com) - rot @ np.array(local)
        s = self.p.getLinkState(self.robot, self.link[name], computeForwardKinematics=True,
                                physicsClientId=self.cid)
        return np.array(s[4])

    def link_pose(self, name: str):
        s = self.p.getLinkState(self.robot, self.link[name], computeForwardKinematics=True,
                                physicsClientId=self.cid)
        return np.array(s[4]), np.array(s[5])

    def shoulder_position(self, side: str = "L") -> np.ndarray:
        return self.link_position(f"{side}Shoulder")

    #: The links an arm can run into: the chest, the head, the other arm, the legs.
    BODY_LINKS = (body.TORSO_SHELL, "Head", "LBicep", "LForeArm", "LHand", "RBicep", "RForeArm", "RHand",
                  "LThigh", "RThigh")

    def arm_penetration_m(self, side: str = "L") -> float:
        """How deep (m, >= 0) the ``side`` arm's upper arm, forearm or hand reaches into the chest,
        the head, the other arm or a thigh (0 when they are apart or only touch)."""
        deepest = 0.0
        own = [self.link[f"{side}{n}"] for n in ("Bicep", "ForeArm", "Hand")]
        others = [self.link[n] for n in self.BODY_LINKS if self.link[n] not in own]
        for a in own:
            for b in others:
                for c in self.p.getClosestPoints(self.robot, self.robot, 0.0, linkIndexA=a, linkIndexB=b,
                                                 physicsClientId=self.cid):
                    deepest = max(deepest, -c[8])
        return deepest

    def arm_touches_torso(self, side: str = "L") -> bool:
        """True if the forearm or hand of ``side`` touches or penetrates the torso (closest points)."""
        shell = self.link[body.TORSO_SHELL]
        for name in ("ForeArm", "Hand"):
            if self.p.getClosestPoints(self.robot, self.robot, 0.0, linkIndexA=shell,
                                       linkIndexB=self.link[f"{side}{name}"], physicsClientId=self.cid):
                return True
        return False

    def snapshot(self) -> int:
        """Save the whole simulation state (in memory); :meth:`restore` returns to it."""
        return self.p.saveState(physicsClientId=self.cid)

    def restore(self, state: int) -> None:
        self.p.restoreState(state, physicsClientId=self.cid)

    def step(self, n: int = 1):
        for _ in range(n):
            self.p.stepSimulation(physicsClientId=self.cid)
            if self.load_monitor is not None:
                self.load_monitor.record(self)

    #: Set to a :class:`LoadMonitor` to record every joint's torque and speed after each step.
    load_monitor = None

    def total_mass(self) -> float:
        """The robot's mass; a fixed base has mass 0 in PyBullet, so the torso's URDF mass is used."""
        p = self.p
        m = p.getDynamicsInfo(self.robot, -1, physicsClientId=self.cid)[0] if not self.fixed_base \
            else body.MASS["torso"]
        for j in range(p.getNumJoints(self.robot, physicsClientId=self.cid)):
            m += p.getDynamicsInfo(self.robot, j, physicsClientId=self.cid)[0]
        return m

    # -- scene ---------------------------------------------------------------------------
    def ball_point(self, distance_cm: float, lateral_cm: float = 0.0, side: str = "L",
                   shoulder=None) -> np.ndarray:
        """The one place a ball (or a reach target) point is defined: ``distance_cm`` straight
        ahead of the shoulder (the current one, or ``shoulder`` given), ``lateral_cm`` sideways,
        the world's ball height (``ball_below_m``) below it (world coordinates, m)."""
        sh = self.shoulder_position(side) if shoulder is None else np.asarray(shoulder, float)
        return np.array([sh[0] + distance_cm / 100, sh[1] + lateral_cm / 100, sh[2] - self.ball_below_m])

    def place_ball(self, distance_m: float, side: str = "L", lateral_m: float = 0.0) -> Ball:
        """Put the ball on its dowel ``distance_m`` straight ahead (horizontally) of the shoulder.

        The reference point is the reaching shoulder's joint centre; the ball centre is the world's
        ball height (``ball_below_m``) below it.  Ball and dowel do not collide with the robot: success
        is judged geometrically (palm point to ball centre), and a knocked ball would hide it.
        """
        p = self.p
        if self.ball is not None:
            p.removeBody(self.ball.body_id, physicsClientId=self.cid)
            p.removeBody(self.ball.dowel_id, physicsClientId=self.cid)
        pos = self.ball_point(100 * distance_m, 100 * lateral_m, side)
        vs = p.createVisualShape(p.GEOM_MESH, fileName=str(self._ball_mesh), meshScale=[BALL_RADIUS] * 3,
                                 rgbaColor=BALL_RGBA, physicsClientId=self.cid)
        ball = p.createMultiBody(baseMass=0, baseVisualShapeIndex=vs, basePosition=pos.tolist(),
                                 physicsClientId=self.cid)
        h = pos[2] - BALL_RADIUS
        dv = p.createVisualShape(p.GEOM_CYLINDER, radius=0.004, length=h, rgbaColor=DOWEL_RGBA,
                                 physicsClientId=self.cid)
        dowel = p.createMultiBody(baseMass=0, baseVisualShapeIndex=dv,
                                  basePosition=[pos[0], pos[1], h / 2], physicsClientId=self.cid)
        self.ball = Ball(ball, dowel, pos)
        return self.ball

    # -- cameras -------------------------------------------------------------------------
    def camera_image(self, camera: str = "CameraTop", width: int = 320, height: int = 240):
        """RGB image (H, W, 3) from a head camera with the NAO V4 optics, plus its intrinsics."""
        p = self.p
        pos, orn = self.link_pose(camera)
        rot = np.array(p.getMatrixFromQuaternion(orn.tolist())).reshape(3, 3)
        fwd, up = rot[:, 0], rot[:, 2]
        view = p.computeViewMatrix(pos.tolist(), (pos + fwd).tolist(), up.tolist())
        proj = p.computeProjectionMatrixFOV(fov=body.CAMERA_VFOV_DEG, aspect=width / height,
                                            nearVal=0.01, farVal=5.0)
        _, _, rgb, _, _ = p.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER,
                                           shadow=0, flags=p.ER_NO_SEGMENTATION_MASK,
                                           physicsClientId=self.cid)
        rgb = np.asarray(rgb, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]
        f_px = (height / 2) / math.tan(math.radians(body.CAMERA_VFOV_DEG) / 2)
        return rgb, {"position": pos, "rotation": rot, "f_px": f_px, "width": width, "height": height}

    def external_image(self, target, distance=0.9, yaw=-60, pitch=-20, width=480, height=360):
        p = self.p
        view = p.computeViewMatrixFromYawPitchRoll(list(target), distance, yaw, pitch, 0, 2)
        proj = p.computeProjectionMatrixFOV(fov=40, aspect=width / height, nearVal=0.01, farVal=10)
        _, _, rgb, _, _ = p.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER,
                                           flags=p.ER_NO_SEGMENTATION_MASK, physicsClientId=self.cid)
        return np.asarray(rgb, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]
