"""The NAO H25 (V4/V5) body: one documented parameter table and the URDF generated from it.

Sources (``shared/paper/facts.md`` §4, Aldebaran's "links", "joints" and "masses" pages):
link lengths, arm and head joint limits and link masses are the published values; the leg joint
limits are Aldebaran's published V4 values as recalled (they are not in the fact sheet: marked
``approx`` below); the collision shapes (boxes, capsules, spheres) are this replication's own
primitives -- SoftBank's meshes are licensed and are not used.

Frames follow Aldebaran's convention: x forward, y left, z up, the torso frame at the robot's
trunk origin; all joint angles zero is the "arms straight forward" zero pose of the documentation.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

# --- link lengths, metres (Aldebaran "links" page, H25 V3.3 = V4 = V5) ----------------------
NECK_OFFSET_Z = 0.1265
SHOULDER_OFFSET_Y = 0.098
SHOULDER_OFFSET_Z = 0.100
ELBOW_OFFSET_Y = 0.015
UPPER_ARM_LENGTH = 0.105
LOWER_ARM_LENGTH = 0.05595
HAND_OFFSET_X = 0.05775
HAND_OFFSET_Z = 0.01231
HIP_OFFSET_Y = 0.050
HIP_OFFSET_Z = 0.085
THIGH_LENGTH = 0.100
TIBIA_LENGTH = 0.1029
FOOT_HEIGHT = 0.04519

#: Shoulder joint -> palm point along the straight arm, x component (218.7 mm).
ARM_LENGTH_X = UPPER_ARM_LENGTH + LOWER_ARM_LENGTH + HAND_OFFSET_X

# --- cameras (Aldebaran "video" page, V4 heads) -------------------------------------------
CAMERA_TOP_XYZ = (0.05871, 0.0, 0.06364)  # from the HeadPitch joint
CAMERA_TOP_PITCH_DEG = 1.2
CAMERA_BOTTOM_XYZ = (0.05071, 0.0, 0.01774)
CAMERA_BOTTOM_PITCH_DEG = 39.7
CAMERA_HFOV_DEG = 60.9
CAMERA_VFOV_DEG = 47.6
CAMERA_RESOLUTION = (640, 480)

# --- masses, kg, per robot version ----------------------------------------------------------
#: The NAO version whose link masses the model carries: a named choice (OPEN -- the paper does not
#: say which NAO it used).  V4 is the NAO sold from December 2011, so the version a 2012 study most
#: likely used (a V3.3 is the other candidate, 4.996 kg); V5 (2014) is the robot SoftBank's model
#: in qibullet describes.  Lengths, joint limits, centres of mass and actuators are the same table
#: for both here (the cross-check, ``tools/crosscheck_nao_urdf.py``, prints every difference).
ROBOT_VERSION = "V4"
MASS_TABLES = {
    "V4": {"torso": 1.0496, "neck": 0.064, "head": 0.605,
           "shoulder": 0.075, "biceps": 0.158, "elbow": 0.065, "forearm": 0.078, "hand": 0.185,
           "pelvis": 0.071, "hip": 0.131, "thigh": 0.390, "tibia": 0.292, "ankle": 0.134, "foot": 0.162},
    "V5": {"torso": 1.04956, "neck": 0.07842, "head": 0.60533,
           "shoulder": 0.09304, "biceps": 0.15777, "elbow": 0.06483, "forearm": 0.07761, "hand": 0.18533,
           "pelvis": 0.06981, "hip": 0.14053, "thigh": 0.38968, "tibia": 0.30142, "ankle": 0.13416,
           "foot": 0.17184},
}
MASS_SOURCES = {
    "V4": "Aldebaran's 'masses' page for the NAO H25 V4 (doc.aldebaran.com, robots/masses_robot_v4)",
    "V5": "SoftBank's NAO model as qibullet 1.4.6 ships it (nao.urdf <inertial><mass>)",
}
MASS = MASS_TABLES[ROBOT_VERSION]
MASS_SOURCE = MASS_SOURCES[ROBOT_VERSION]

# --- centres of mass, m, in each link's own frame (left side; the right side mirrors y) --------
# Aldebaran's published table as SoftBank's NAO model carries it (qibullet 1.4.6 ``nao.urdf``,
# read as XML by ``tools/crosscheck_nao_urdf.py``); the torso and shoulder entries were checked
# against Aldebaran's V4 "masses" page (doc.aldebaran.com/2-4/family/robots/masses_robot_v4.html):
# identical.  Each link frame sits on the joint that moves it, as in Aldebaran's convention.
COM = {
    "torso": (-0.00413, 0.0, 0.04342), "neck": (-0.00001, 0.0, -0.02742), "head": (-0.00112, 0.0, 0.05258),
    "shoulder": (-0.00165, -0.02663, 0.00014), "biceps": (0.02455, 0.00563, 0.0033),
    "elbow": (-0.02744, 0.0, -0.00014), "forearm": (0.02556, 0.00281, 0.00076),
    "hand": (0.03434, -0.00088, 0.00308),
    "pelvis": (-0.00781, -0.01114, 0.02661), "hip": (-0.01549, 0.00029, -0.00515),
    "thigh": (0.00138, 0.00221, -0.05373), "tibia": (0.00453, 0.00225, -0.04936),
    "ankle": (0.00045, 0.00029, 0.00685), "foot": (0.02542, 0.0033, -0.03239),
}
COM_SOURCE = ("Aldebaran's published CoM table (as in SoftBank's nao.urdf, qibullet 1.4.6; torso and "
              "shoulder checked against the V4 masses page)")

# --- actuators: joint torque limit (N m) and velocity limit (rad/s), per joint kind ------------
# SoftBank's NAO model (qibullet 1.4.6 ``nao.urdf`` <limit effort velocity>, NAO's motor and
# reduction tables).  Every motor in the simulation is capped at these values.
ACTUATORS = {
    "HeadYaw": (1.547, 8.26797), "HeadPitch": (1.532, 7.19407),
    "ShoulderPitch": (1.329, 8.26797), "ShoulderRoll": (1.7835, 7.19407),
    "ElbowYaw": (1.547, 8.26797), "ElbowRoll": (1.532, 7.19407), "WristYaw": (0.4075, 24.6229),
    "HipYawPitch": (3.348, 4.16174), "HipRoll": (3.348, 4.16174), "HipPitch": (3.023, 6.40239),
    "KneePitch": (3.023, 6.40239), "AnklePitch": (3.023, 6.40239), "AnkleRoll": (3.348, 4.16174),
}
ACTUATOR_SOURCE = "SoftBank's NAO model (qibullet 1.4.6 nao.urdf, <limit effort velocity>)"
#: The speed every position-controlled motion is commanded at (rad/s): below every joint's limit,
#: as ALMotion's ``fractionMaxSpeed`` keeps NAO's motions below the motors' maximum.
COMMAND_SPEED_RAD_S = 3.0


def joint_kind(name: str) -> str:
    """``"LShoulderPitch"`` -> ``"ShoulderPitch"``; head joints have no side prefix."""
    return name if name.startswith("Head") else name[1:]


def actuator(name: str) -> tuple[float, float]:
    """(torque limit N m, velocity limit rad/s) of joint ``name``."""
    return ACTUATORS[joint_kind(name)]


def actuator_summary() -> str:
    """The actuator table in one line (arm and leg torque ranges, velocity range)."""
    def span(values, fmt):
        return f"{fmt.format(min(values))}-{fmt.format(max(values))}"

    arm = [ACTUATORS[k][0] for k in ARM_JOINTS]
    leg = [ACTUATORS[k][0] for k in LEG_JOINTS]
    vel = [v for _, v in ACTUATORS.values()]
    return f"arm {span(arm, '{:.2f}')} N m, legs {span(leg, '{:.2f}')} N m; {span(vel, '{:.1f}')} rad/s"


# --- joint limits, degrees: (lower, upper), left side; right side mirrored for roll/yaw ------
ARM_LIMITS_DEG = {  # Aldebaran doc (fact sheet §4)
    "ShoulderPitch": (-119.5, 119.5), "ShoulderRoll": (-18.0, 76.0),
    "ElbowYaw": (-119.5, 119.5), "ElbowRoll": (-88.5, -2.0), "WristYaw": (-104.5, 104.5),
}
HEAD_LIMITS_DEG = {"HeadYaw": (-119.5, 119.5), "HeadPitch": (-38.5, 29.5)}
LEG_LIMITS_DEG = {  # approx: Aldebaran V4 values, not in the fact sheet
    "HipYawPitch": (-65.62, 42.44), "HipRoll": (-21.74, 45.29), "HipPitch": (-88.0, 27.73),
    "KneePitch": (-5.29, 121.04), "AnklePitch": (-68.15, 52.86), "AnkleRoll": (-22.79, 44.06),
}

# --- primitive collision/visual shapes (this replication's own) -----------------------------
TORSO_SHELL = "TorsoShell"  # the massless link that carries the torso's box (see urdf_text)
TORSO_BOX = ((0.08, 0.11, 0.17), (-0.005, 0.0, 0.03))  # size, centre in the torso frame
HEAD_SPHERE = (0.055, (0.0, 0.0, 0.05))  # radius, centre from the HeadPitch joint
UPPER_ARM_RADIUS = 0.02
FOREARM_RADIUS = 0.018
HAND_BOX = (0.05, 0.03, 0.02)
THIGH_RADIUS = 0.025
TIBIA_RADIUS = 0.022
FOOT_BOX = ((0.16, 0.088, 0.015), (0.02, 0.0, -FOOT_HEIGHT + 0.0075))  # size, centre from ankle

# Arms down beside the body (close to NAO's "Stand" posture), so they do not occlude the ball.
REST_ARM_DEG = {"ShoulderPitch": 85.0, "ShoulderRoll": 10.0, "ElbowYaw": -60.0, "ElbowRoll": -30.0,
                "WristYaw": 0.0}


def rest_arm_angles(side: str) -> dict[str, float]:
    """The rest posture of one arm, radians, NAO joint names (right side mirrored)."""
    sign = {"ShoulderRoll": -1, "ElbowYaw": -1, "ElbowRoll": -1, "WristYaw": -1} if side == "R" else {}
    return {f"{side}{k}": math.radians(v) * sign.get(k, 1) for k, v in REST_ARM_DEG.items()}


ARM_JOINTS = ("ShoulderPitch", "ShoulderRoll", "ElbowYaw", "ElbowRoll", "WristYaw")
LEG_JOINTS = ("HipYawPitch", "HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")

PARAMETER_TABLE = [
    # (quantity, value, unit, source) -- shown in the "simulated NAO" chapter
    ("NeckOffsetZ", NECK_OFFSET_Z * 1000, "mm", "Aldebaran doc"),
    ("ShoulderOffsetY", SHOULDER_OFFSET_Y * 1000, "mm", "Aldebaran doc"),
    ("ShoulderOffsetZ", SHOULDER_OFFSET_Z * 1000, "mm", "Aldebaran doc"),
    ("ElbowOffsetY", ELBOW_OFFSET_Y * 1000, "mm", "Aldebaran doc"),
    ("UpperArmLength", UPPER_ARM_LENGTH * 1000, "mm", "Aldebaran doc"),
    ("LowerArmLength", LOWER_ARM_LENGTH * 1000, "mm", "Aldebaran doc"),
    ("HandOffsetX", HAND_OFFSET_X * 1000, "mm", "Aldebaran doc"),
    ("HandOffsetZ", HAND_OFFSET_Z * 1000, "mm", "Aldebaran doc"),
    ("HipOffsetY", HIP_OFFSET_Y * 1000, "mm", "Aldebaran doc"),
    ("HipOffsetZ", HIP_OFFSET_Z * 1000, "mm", "Aldebaran doc"),
    ("ThighLength", THIGH_LENGTH * 1000, "mm", "Aldebaran doc"),
    ("TibiaLength", TIBIA_LENGTH * 1000, "mm", "Aldebaran doc"),
    ("FootHeight", FOOT_HEIGHT * 1000, "mm", "Aldebaran doc"),
    ("Camera FOV (V4)", f"{CAMERA_HFOV_DEG} x {CAMERA_VFOV_DEG}", "deg", "Aldebaran doc"),
    ("CameraTop pose", "(58.71, 0, 63.64) mm, 1.2 deg down", "", "Aldebaran doc"),
    ("CameraBottom pose", "(50.71, 0, 17.74) mm, 39.7 deg down", "", "Aldebaran doc"),
    ("Arm joint limits", "ShoulderPitch +-119.5, ShoulderRoll -18..76, ElbowYaw +-119.5, "
     "ElbowRoll -88.5..-2, WristYaw +-104.5", "deg", "Aldebaran doc"),
    ("Leg joint limits", "V4 table", "deg", "approx. (recalled Aldebaran values, not in fact sheet)"),
    ("Link masses", "V4 table, total %.3f kg" % 0.0, "kg", "Aldebaran doc"),
    ("Centres of mass", "published per-link table", "mm", COM_SOURCE),
    ("Actuator limits", actuator_summary(), "", ACTUATOR_SOURCE),
    ("Collision shapes", "boxes, capsules, spheres", "", "this replication (meshes are licensed)"),
]


def total_mass() -> float:
    m = MASS
    arm = m["shoulder"] + m["biceps"] + m["elbow"] + m["forearm"] + m["hand"]
    leg = m["pelvis"] + m["hip"] + m["thigh"] + m["tibia"] + m["ankle"] + m["foot"]
    return m["torso"] + m["neck"] + m["head"] + 2 * arm + 2 * leg


PARAMETER_TABLE[-4] = ("Link masses", f"{ROBOT_VERSION} table, total {total_mass():.3f} kg", "kg", MASS_SOURCE)


# --- URDF generation -------------------------------------------------------------------------
def _inertia_box(m, sx, sy, sz):
    return (m * (sy**2 + sz**2) / 12, m * (sx**2 + sz**2) / 12, m * (sx**2 + sy**2) / 12)


def _inertia_cyl(m, r, length, axis: str = "z"):
    """Principal moments (ixx, iyy, izz) in the link frame of a solid cylinder whose axis is the
    link's ``axis`` (the arm segments run along x, the leg segments along z)."""
    across = m * (3 * r**2 + length**2) / 12
    along = m * r**2 / 2
    return {"x": (along, across, across), "y": (across, along, across), "z": (across, across, along)}[axis]


def _inertia_sphere(m, r):
    i = 2 * m * r**2 / 5
    return (i, i, i)


@dataclass
class _Link:
    name: str
    mass: float
    inertia: tuple
    com: tuple = (0.0, 0.0, 0.0)
    shape: str | None = None  # "box" | "capsule" | "sphere"
    size: tuple = ()
    origin: tuple = (0.0, 0.0, 0.0)
    rpy: tuple = (0.0, 0.0, 0.0)
    colour: str = "0.85 0.85 0.9 1"


def _geom(link: _Link) -> str:
    if link.shape == "box":
        return f'<box size="{link.size[0]} {link.size[1]} {link.size[2]}"/>'
    if link.shape == "capsule":
        return f'<capsule radius="{link.size[0]}" length="{link.size[1]}"/>'
    if link.shape == "sphere":
        return f'<sphere radius="{link.size[0]}"/>'
    raise ValueError(link.shape)


def _link_xml(link: _Link) -> str:
    ixx, iyy, izz = link.inertia
    out = [f'  <link name="{link.name}">',
           f'    <inertial><origin xyz="{_v(link.com)}"/><mass value="{link.mass}"/>'
           f'<inertia ixx="{ixx:.3e}" ixy="0" ixz="0" iyy="{iyy:.3e}" iyz="0" izz="{izz:.3e}"/></inertial>']
    if link.shape:
        o = f'<origin xyz="{_v(link.origin)}" rpy="{_v(link.rpy)}"/>'
        out.append(f'    <visual>{o}<geometry>{_geom(link)}</geometry>'
                   f'<material name="m_{link.name}"><color rgba="{link.colour}"/></material></visual>')
        out.append(f'    <collision>{o}<geometry>{_geom(link)}</geometry></collision>')
    out.append("  </link>")
    return "\n".join(out)


def _v(t) -> str:
    return " ".join(f"{x:.10g}" for x in t)


def _joint_xml(name, parent, child, xyz, axis, limits_deg=None, rpy=(0, 0, 0)) -> str:
    if limits_deg is None:
        return (f'  <joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{child}"/>'
                f'<origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/></joint>')
    lo, hi = (math.radians(a) for a in limits_deg)
    effort, velocity = actuator(name)
    return (f'  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/><axis xyz="{_v(axis)}"/>'
            f'<limit lower="{lo:.6f}" upper="{hi:.6f}" effort="{effort}" velocity="{velocity}"/>'
            f'<dynamics damping="0.05"/></joint>')


def _com(kind: str, side: str = "L") -> tuple:
    x, y, z = COM[kind]
    return (x, y if side == "L" else -y, z)


def _mirror(limits, side):
    # Roll and yaw joints change sign on the right side; pitch joints do not.
    lo, hi = limits
    return (lo, hi) if side == "L" else (-hi, -lo)


def urdf_text() -> str:
    """The complete URDF of the simulated NAO, generated from the tables above."""
    links: list[_Link] = []
    joints: list[str] = []
    m = MASS
    (tx, ty, tz), tc = TORSO_BOX
    links.append(_Link("torso", m["torso"], _inertia_box(m["torso"], tx, ty, tz), com=_com("torso")))
    # The torso's box sits on a massless child link: PyBullet's self-collision (all ancestors
    # excluded, so the capsules meeting at a joint do not fight) would otherwise never let the
    # arms or the head touch the torso, which is every link's ancestor.  On its own link the chest
    # is solid for the arms, the head and the legs (see sim.World).
    links.append(_Link(TORSO_SHELL, 1e-4, (1e-8, 1e-8, 1e-8), shape="box", size=(tx, ty, tz), origin=tc,
                       colour="0.95 0.95 0.95 1"))
    joints.append(_joint_xml(f"{TORSO_SHELL}Fixed", "torso", TORSO_SHELL, (0, 0, 0), None))
    links.append(_Link("Neck", m["neck"], _inertia_sphere(m["neck"], 0.02), com=_com("neck")))
    hr, hc = HEAD_SPHERE
    links.append(_Link("Head", m["head"], _inertia_sphere(m["head"], hr), com=_com("head"), shape="sphere",
                       size=(hr,), origin=hc, colour="0.95 0.95 0.95 1"))
    joints.append(_joint_xml("HeadYaw", "torso", "Neck", (0, 0, NECK_OFFSET_Z), (0, 0, 1),
                             HEAD_LIMITS_DEG["HeadYaw"]))
    joints.append(_joint_xml("HeadPitch", "Neck", "Head", (0, 0, 0), (0, 1, 0),
                             HEAD_LIMITS_DEG["HeadPitch"]))
    for cam, xyz, pitch in (("CameraTop", CAMERA_TOP_XYZ, CAMERA_TOP_PITCH_DEG),
                            ("CameraBottom", CAMERA_BOTTOM_XYZ, CAMERA_BOTTOM_PITCH_DEG)):
        links.append(_Link(cam, 1e-4, (1e-8, 1e-8, 1e-8)))
        joints.append(_joint_xml(f"{cam}Fixed", "Head", cam, xyz, None, rpy=(0, math.radians(pitch), 0)))
    for side, sy in (("L", 1.0), ("R", -1.0)):
        p = side
        links += [
            _Link(f"{p}Shoulder", m["shoulder"], _inertia_sphere(m["shoulder"], 0.02), com=_com("shoulder", p)),
            _Link(f"{p}Bicep", m["biceps"], _inertia_cyl(m["biceps"], UPPER_ARM_RADIUS, UPPER_ARM_LENGTH, "x"),
                  com=_com("biceps", p), shape="capsule",
                  size=(UPPER_ARM_RADIUS, UPPER_ARM_LENGTH - 2 * UPPER_ARM_RADIUS),
                  origin=(UPPER_ARM_LENGTH / 2, 0, 0), rpy=(0, math.pi / 2, 0)),
            _Link(f"{p}Elbow", m["elbow"], _inertia_sphere(m["elbow"], 0.015), com=_com("elbow", p)),
            _Link(f"{p}ForeArm", m["forearm"], _inertia_cyl(m["forearm"], FOREARM_RADIUS, LOWER_ARM_LENGTH, "x"),
                  com=_com("forearm", p), shape="capsule",
                  size=(FOREARM_RADIUS, LOWER_ARM_LENGTH - 2 * FOREARM_RADIUS + 0.01),
                  origin=(LOWER_ARM_LENGTH / 2, 0, 0), rpy=(0, math.pi / 2, 0)),
            _Link(f"{p}Hand", m["hand"], _inertia_box(m["hand"], *HAND_BOX),
                  com=_com("hand", p), shape="box", size=HAND_BOX,
                  origin=(HAND_OFFSET_X * 0.55, 0, -HAND_OFFSET_Z / 2), colour="0.3 0.3 0.35 1"),
            _Link(f"{p}Palm", 1e-4, (1e-8, 1e-8, 1e-8)),
        ]
        lim = {k: _mirror(v, side) if k in ("ShoulderRoll", "ElbowYaw", "ElbowRoll", "WristYaw") else v
               for k, v in ARM_LIMITS_DEG.items()}
        joints += [
            _joint_xml(f"{p}ShoulderPitch", "torso", f"{p}Shoulder", (0, sy * SHOULDER_OFFSET_Y, SHOULDER_OFFSET_Z),
                       (0, 1, 0), lim["ShoulderPitch"]),
            _joint_xml(f"{p}ShoulderRoll", f"{p}Shoulder", f"{p}Bicep", (0, 0, 0), (0, 0, 1), lim["ShoulderRoll"]),
            _joint_xml(f"{p}ElbowYaw", f"{p}Bicep", f"{p}Elbow", (UPPER_ARM_LENGTH, sy * ELBOW_OFFSET_Y, 0),
                       (1, 0, 0), lim["ElbowYaw"]),
            _joint_xml(f"{p}ElbowRoll", f"{p}Elbow", f"{p}ForeArm", (0, 0, 0), (0, 0, 1), lim["ElbowRoll"]),
            _joint_xml(f"{p}WristYaw", f"{p}ForeArm", f"{p}Hand", (LOWER_ARM_LENGTH, 0, 0), (1, 0, 0), lim["WristYaw"]),
            _joint_xml(f"{p}PalmFixed", f"{p}Hand", f"{p}Palm", (HAND_OFFSET_X, 0, -HAND_OFFSET_Z), None),
        ]
        (fx, fy, fz), fc = FOOT_BOX
        links += [
            _Link(f"{p}Pelvis", m["pelvis"], _inertia_sphere(m["pelvis"], 0.02), com=_com("pelvis", p)),
            _Link(f"{p}Hip", m["hip"], _inertia_sphere(m["hip"], 0.025), com=_com("hip", p)),
            _Link(f"{p}Thigh", m["thigh"], _inertia_cyl(m["thigh"], THIGH_RADIUS, THIGH_LENGTH),
                  com=_com("thigh", p), shape="capsule",
                  size=(THIGH_RADIUS, THIGH_LENGTH - 2 * THIGH_RADIUS), origin=(0, 0, -THIGH_LENGTH / 2)),
            _Link(f"{p}Tibia", m["tibia"], _inertia_cyl(m["tibia"], TIBIA_RADIUS, TIBIA_LENGTH),
                  com=_com("tibia", p), shape="capsule",
                  size=(TIBIA_RADIUS, TIBIA_LENGTH - 2 * TIBIA_RADIUS), origin=(0, 0, -TIBIA_LENGTH / 2)),
            _Link(f"{p}Ankle", m["ankle"], _inertia_sphere(m["ankle"], 0.02), com=_com("ankle", p)),
            _Link(f"{p}Foot", m["foot"], _inertia_box(m["foot"], fx, fy, fz), com=_com("foot", p), shape="box",
                  size=(fx, fy, fz), origin=fc, colour="0.95 0.95 0.95 1"),
        ]
        leg = {k: _mirror(v, side) if k in ("HipRoll", "AnkleRoll") else v for k, v in LEG_LIMITS_DEG.items()}
        yp_axis = (0, math.sqrt(0.5), -sy * math.sqrt(0.5))
        joints += [
            _joint_xml(f"{p}HipYawPitch", "torso", f"{p}Pelvis", (0, sy * HIP_OFFSET_Y, -HIP_OFFSET_Z), yp_axis,
                       leg["HipYawPitch"]),
            _joint_xml(f"{p}HipRoll", f"{p}Pelvis", f"{p}Hip", (0, 0, 0), (1, 0, 0), leg["HipRoll"]),
            _joint_xml(f"{p}HipPitch", f"{p}Hip", f"{p}Thigh", (0, 0, 0), (0, 1, 0), leg["HipPitch"]),
            _joint_xml(f"{p}KneePitch", f"{p}Thigh", f"{p}Tibia", (0, 0, -THIGH_LENGTH), (0, 1, 0),
                       leg["KneePitch"]),
            _joint_xml(f"{p}AnklePitch", f"{p}Tibia", f"{p}Ankle", (0, 0, -TIBIA_LENGTH), (0, 1, 0),
                       leg["AnklePitch"]),
            _joint_xml(f"{p}AnkleRoll", f"{p}Ankle", f"{p}Foot", (0, 0, 0), (1, 0, 0), leg["AnkleRoll"]),
        ]
    body = "\n".join([_link_xml(link) for link in links] + joints)
    return f'<?xml version="1.0"?>\n<robot name="nao_h25_replication">\n{body}\n</robot>\n'


def write_urdf(directory: Path) -> Path:
    """Write the URDF into ``directory`` (atomically) and return its path."""
    from ..core.io import atomic_write_text

    path = Path(directory) / "nao_h25.urdf"
    atomic_write_text(path, urdf_text())
    return path
