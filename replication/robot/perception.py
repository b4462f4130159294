"""Familiar-size depth: the distance of a ball of known size from its apparent size in the image.

The robot knows the ball's real radius R (familiar size).  The ball's image blob (found by colour)
subtends a solid angle Omega, summed over its pixels with each pixel's own solid angle
f / (f^2 + u^2 + v^2)^(3/2) (so off-centre blobs are not over-estimated); a sphere at distance D
subtends a cone of half-angle alpha with Omega = 2 pi (1 - cos alpha) and sin alpha = R / D.
Hence D = R / sin(alpha), along the ray through the blob's centroid.  With its own camera pose
(proprioception) the robot converts that point into a horizontal distance ahead of its shoulder,
the quantity the network's input encodes.

The gaze controller centres the ball in the image before the estimate (as NAO's tracker does):
it searches a fixed list of head poses and cameras, then servos head yaw/pitch on the blob's
centroid.  It never reads the ball's true position.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import body
from .sim import BALL_RADIUS, World

# Search order of (camera, head pitch deg): far balls are seen by the top camera looking ahead,
# near ones by the bottom camera (39.7 deg down) with the head pitched down.
SEARCH_POSES = (("CameraTop", 0.0), ("CameraTop", 20.0), ("CameraBottom", 0.0),
                ("CameraBottom", 25.0))
IMAGE_SIZE = (320, 240)  # half NAO resolution: the estimate's spread is reported at this size
# The search for the ball looks at quarter-size images (a 3 cm ball at 142 cm still covers ~6
# pixels); centring and the estimate itself use IMAGE_SIZE.  Saves ~9 ms per search render.
SEARCH_IMAGE_SIZE = (80, 60)
EDGE_MARGIN_PX = 2


@dataclass
class Blob:
    n_pixels: int
    solid_angle: float
    centroid_px: tuple[float, float]  # (u, v) from the image centre, u right, v down
    touches_edge: bool


def find_ball(rgb: np.ndarray, f_px: float) -> Blob | None:
    """Red-ball pixels by colour; ``None`` if there are none."""
    r, g, b = (rgb[:, :, i].astype(np.int32) for i in range(3))
    mask = (r > 20) & (r > 1.6 * g) & (r > 1.6 * b)  # red hue, shaded rim included
    n = int(mask.sum())
    if n == 0:
        return None
    h, w = mask.shape
    vv, uu = np.nonzero(mask)
    u = uu + 0.5 - w / 2
    v = vv + 0.5 - h / 2
    omega = float(np.sum(f_px / (f_px**2 + u**2 + v**2) ** 1.5))
    edge = bool(uu.min() < EDGE_MARGIN_PX or vv.min() < EDGE_MARGIN_PX
                or uu.max() >= w - EDGE_MARGIN_PX or vv.max() >= h - EDGE_MARGIN_PX)
    return Blob(n, omega, (float(u.mean()), float(v.mean())), edge)


def distance_from_blob(blob: Blob, radius_m: float = BALL_RADIUS) -> float:
    """Camera -> ball-centre distance (m) from the blob's solid angle and the ball's real size."""
    cos_a = 1.0 - blob.solid_angle / (2 * math.pi)
    sin_a = math.sqrt(max(1.0 - cos_a**2, 1e-12))
    return radius_m / sin_a


@dataclass
class DepthEstimate:
    estimate_cm: float  # horizontal distance ahead of the shoulder, from familiar size
    camera: str
    head_pitch_deg: float
    head_yaw_deg: float
    n_pixels: int
    camera_distance_m: float


def _look(world: World, yaw_deg: float, pitch_deg: float):
    lo_y, hi_y = body.HEAD_LIMITS_DEG["HeadYaw"]
    lo_p, hi_p = body.HEAD_LIMITS_DEG["HeadPitch"]
    yaw = min(max(yaw_deg, lo_y), hi_y)
    pitch = min(max(pitch_deg, lo_p), hi_p)
    world.set_joints({"HeadYaw": math.radians(yaw), "HeadPitch": math.radians(pitch)})
    return yaw, pitch


def estimate_depth(world: World, side: str = "L", servo_iterations: int = 3) -> DepthEstimate:
    """Find the ball, centre it, and estimate its distance ahead of the ``side`` shoulder (cm)."""
    if servo_iterations < 1:
        raise ValueError(f"servo_iterations = {servo_iterations}: the estimate needs at least one "
                         "full-size image of the centred ball (give 1 or more)")
    W, H = IMAGE_SIZE
    blob = None
    for cam, pitch0 in SEARCH_POSES:
        for yaw0 in (15.0, 0.0, 30.0):
            yaw, pitch = _look(world, yaw0, pitch0)
            rgb, K = world.camera_image(cam, *SEARCH_IMAGE_SIZE)
            blob = find_ball(rgb, K["f_px"])
            if blob is None:
                continue
            for _ in range(servo_iterations):
                # Small-angle servo: pixel offset / focal length is the angle to turn.
                du, dv = blob.centroid_px
                yaw, pitch = _look(world, yaw - math.degrees(math.atan2(du, K["f_px"])),
                                   pitch + math.degrees(math.atan2(dv, K["f_px"])))
                rgb, K = world.camera_image(cam, W, H)
                blob = find_ball(rgb, K["f_px"])
                if blob is None:
                    break
            if blob is not None and not blob.touches_edge:
                break
            blob = None  # this camera cannot see the whole ball: try the next pose
        if blob is not None:
            break
    if blob is None:
        raise RuntimeError("the ball cannot be seen whole from any search pose: "
                           "is it in front of the robot and within 13-142 cm?")
    dist = distance_from_blob(blob)
    du, dv = blob.centroid_px
    ray_cam = np.array([K["f_px"], -du, -dv])  # camera frame: x forward, y left, z up
    ray = K["rotation"] @ (ray_cam / np.linalg.norm(ray_cam))
    ball = K["position"] + dist * ray
    sh = world.shoulder_position(side)
    return DepthEstimate(100.0 * float(ball[0] - sh[0]), cam, pitch, yaw, blob.n_pixels, dist)


#: The balls (cm) at which the chapter reports where the gaze ends.
GAZE_CHECK_DISTANCES_CM = (13.0, 15.0, 17.0, 19.0, 21.0, 23.0, 26.0, 40.0, 100.0)


def gaze_check(distances_cm=GAZE_CHECK_DISTANCES_CM, ball_below_cm: float | None = None) -> list[dict]:
    """Where the gaze controller leaves the head for balls on the ball line (fixed base, arms at
    rest): camera, head pitch, whether the pitch is at its limit, how far the ball's centroid is
    from the image centre (px at :data:`IMAGE_SIZE`), and the estimate's relative error."""
    from .sim import World

    lo, hi = body.HEAD_LIMITS_DEG["HeadPitch"]
    rows = []
    with World(fixed_base=True, ball_below_cm=ball_below_cm) as w:
        for d in distances_cm:
            w.set_joints({**body.rest_arm_angles("L"), **body.rest_arm_angles("R")})
            w.place_ball(d / 100)
            est = estimate_depth(w)
            rgb, k = w.camera_image(est.camera, *IMAGE_SIZE)
            blob = find_ball(rgb, k["f_px"])
            rows.append({"distance_cm": float(d), "camera": est.camera, "head_pitch_deg": float(est.head_pitch_deg),
                         "pitch_at_limit": bool(min(est.head_pitch_deg - lo, hi - est.head_pitch_deg) < 1e-6),
                         "off_centre_px": float(math.hypot(*blob.centroid_px)),
                         "estimate_error_percent": 100 * (est.estimate_cm / d - 1)})
    return rows


def cached_gaze_check(cache_dir=None, *, ball_below_cm: float) -> list[dict]:
    """:func:`gaze_check` at :data:`GAZE_CHECK_DISTANCES_CM` and the run's ball height, cached on disk."""
    from ..core.cache import cached_json

    below = float(ball_below_cm)
    return cached_json("gaze-check", [list(GAZE_CHECK_DISTANCES_CM), below],
                       lambda: gaze_check(ball_below_cm=below), cache_dir)
