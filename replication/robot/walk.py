"""Walking: a slow, position-controlled, quasi-static "step-to" gait with legs that really step.

One step advances the robot by ``step_length`` (default NAO's MaxStepX, 4 cm): the body sways over
the right foot, the left foot is lifted, carried forward and put down; the body sways over the
left foot and moves forward; the right foot is brought level with it; the body returns to the
middle.  Each phase is a smooth interpolation of the torso and foot positions, turned into joint
angles by an analytic leg inverse kinematics (torso upright, feet flat), executed by position
control while the base is free on the floor.  Novice walkers' step-to gait is the model here;
NAO's own built-in walk (a linear-inverted-pendulum controller) is faster and not reproduced.

The achieved advance, lateral drift and heading are measured from the simulation, never assumed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .sim import TIME_STEP, World
from .stance import stance_angles, standing_height

SWAY = 0.045  # lateral torso shift over the stance foot (the hip offset is 0.05 m)
LIFT = 0.02  # NAO's StepHeight 0.02 m
PHASE_SECONDS = 0.5


def n_phases(n_steps: int) -> int:
    """How many interpolated phases ``walk`` executes for ``n_steps`` steps."""
    return len(_keyframes(n_steps, 0.0)) - 1


def _keyframes(n_steps: int, step: float):
    """(torso x, torso y, left foot (x, dy, lift), right foot (x, dy, lift)) at each phase end."""
    tx, ty, lx, rx = 0.0, 0.0, 0.0, 0.0
    frames = [((tx, ty), (lx, 0, 0), (rx, 0, 0))]
    for _ in range(n_steps):
        frames.append(((tx, -SWAY), (lx, 0, 0), (rx, 0, 0)))  # sway over the right foot
        frames.append(((tx, -SWAY), (lx, 0, LIFT), (rx, 0, 0)))  # lift left
        frames.append(((tx, -SWAY), (lx + step, 0, LIFT), (rx, 0, 0)))  # carry it forward
        lx += step
        frames.append(((tx, -SWAY), (lx, 0, 0), (rx, 0, 0)))  # put it down
        tx += step
        frames.append(((tx, SWAY), (lx, 0, 0), (rx, 0, 0)))  # sway over the left foot, forward
        frames.append(((tx, SWAY), (lx, 0, 0), (rx, 0, LIFT)))  # lift right
        frames.append(((tx, SWAY), (lx, 0, 0), (rx + step, 0, LIFT)))  # bring it level
        rx += step
        frames.append(((tx, SWAY), (lx, 0, 0), (rx, 0, 0)))  # put it down
        frames.append(((tx, 0.0), (lx, 0, 0), (rx, 0, 0)))  # back to the middle
    return frames


@dataclass
class WalkResult:
    n_steps: int
    commanded_step_cm: float
    advance_cm: float  # torso displacement along the initial heading
    drift_cm: float  # sideways displacement
    heading_change_deg: float
    fell: bool
    trace: np.ndarray  # (n, 3) torso positions sampled every phase

    @property
    def achieved_step_cm(self) -> float:
        return self.advance_cm / self.n_steps if self.n_steps else 0.0


def settle_standing(world: World, seconds: float = 0.5):
    """Put the free robot into the stance pose on the floor and let it settle."""
    p = world.p
    p.resetBasePositionAndOrientation(world.robot, [0, 0, standing_height() + 0.002], [0, 0, 0, 1],
                                      physicsClientId=world.cid)
    world.set_joints(stance_angles())
    world.step(int(seconds / TIME_STEP))


def walk(world: World, n_steps: int, step_length_m: float = 0.04,
         phase_seconds: float = PHASE_SECONDS, on_phase=None) -> WalkResult:
    """Walk ``n_steps`` step-to steps forward under physics; report what was achieved.

    ``on_phase(world, i)`` is called before each of the gait's phases (e.g. to take snapshots).
    """
    if n_steps < 0:
        raise ValueError(f"n_steps = {n_steps}: a number of steps is >= 0")
    p = world.p
    start, orn0 = p.getBasePositionAndOrientation(world.robot, physicsClientId=world.cid)
    start = np.array(start)
    yaw0 = p.getEulerFromQuaternion(orn0)[2]
    frames = _keyframes(n_steps, step_length_m)
    ticks = max(1, int(round(phase_seconds / TIME_STEP)))
    trace = [start]
    for k, (a, b) in enumerate(zip(frames[:-1], frames[1:])):
        if on_phase is not None:
            on_phase(world, k)
        for i in range(1, ticks + 1):
            s = 0.5 - 0.5 * math.cos(math.pi * i / ticks)
            lerp = lambda u, v: tuple(ui + s * (vi - ui) for ui, vi in zip(u, v))  # noqa: E731
            world.set_joints(stance_angles(lerp(a[0], b[0]), lerp(a[1], b[1]), lerp(a[2], b[2])),
                             reset=False)
            world.step()
        trace.append(np.array(p.getBasePositionAndOrientation(world.robot, physicsClientId=world.cid)[0]))
    world.step(int(0.3 / TIME_STEP))
    pos, orn = p.getBasePositionAndOrientation(world.robot, physicsClientId=world.cid)
    pos = np.array(pos)
    roll, pitch, yaw = p.getEulerFromQuaternion(orn)
    d = pos - start
    fwd = np.array([math.cos(yaw0), math.sin(yaw0)])
    fell = bool(pos[2] < 0.6 * standing_height() or abs(roll) > 0.5 or abs(pitch) > 0.5)
    return WalkResult(n_steps, 100 * step_length_m, 100 * float(d[:2] @ fwd),
                      100 * float(d[0] * -fwd[1] + d[1] * fwd[0]), math.degrees(yaw - yaw0), fell,
                      np.array(trace))

