"""The NAO model cross-checked against a reference NAO model (SoftBank's, as qibullet ships it).

Links are matched by role -- the joint that moves them (``LWristYaw`` moves our ``LHand`` and
qibullet's ``l_wrist``), the root, and a short table of fixed frames (:data:`FIXED_ROLES`) -- not
by name.  :func:`crosscheck` compares every revolute joint's origin, axis, limits, effort and
velocity; every mass-carrying link's mass, centre of mass and inertia tensor; and the forward
kinematics of every matched frame at the zero pose and at :data:`RANDOM_POSES` random poses
(seeded); :func:`report` prints each difference with its source.  The reference is a URDF parsed
as XML only (its meshes are never opened) or the numbers extracted from one
(``data/robot/qibullet_nao_reference.json``, see ``data/robot/PROVENANCE.md``).  The command line
is ``tools/crosscheck_nao_urdf.py``.
"""
from __future__ import annotations

import hashlib
import json
import math
import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path

import numpy as np

from . import body

#: Fixed frames matched by hand: our joint name -> the reference's joint name (same frame).
FIXED_ROLES = {"LPalmFixed": "LHand", "RPalmFixed": "RHand", "CameraTopFixed": "CameraTop_sensor_fixedjoint",
               "CameraBottomFixed": "CameraBottom_sensor_fixedjoint"}
#: A link carries mass if it has more than this (kg); frames and sensors carry 1e-4 kg or less.
MASS_CARRYING_KG = 1e-3
RANDOM_POSES = 200
REFERENCE_SOURCE = "SoftBank's NAO model as qibullet 1.4.6 ships it (robot_data/nao.urdf)"


def _vec(text, default="0 0 0"):
    return [float(x) for x in (text or default).split()]


def parse_urdf(root) -> dict:
    """Joints and inertials of a URDF (XML element) as plain numbers."""
    joints, links = {}, {}
    for j in root.findall("joint"):
        o, lim, ax = j.find("origin"), j.find("limit"), j.find("axis")
        get = (lambda k: float(lim.get(k)) if lim is not None and lim.get(k) else None)
        joints[j.get("name")] = {
            "type": j.get("type"), "parent": j.find("parent").get("link"), "child": j.find("child").get("link"),
            "xyz": _vec(o.get("xyz") if o is not None else None), "rpy": _vec(o.get("rpy") if o is not None else None),
            "axis": _vec(ax.get("xyz")) if ax is not None else None,
            "lower": get("lower"), "upper": get("upper"), "effort": get("effort"), "velocity": get("velocity")}
    for link in root.findall("link"):
        inert = link.find("inertial")
        if inert is None:
            continue
        o = inert.find("origin")
        i = {k: float(v) for k, v in inert.find("inertia").attrib.items()}
        links[link.get("name")] = {
            "mass": float(inert.find("mass").get("value")), "com": _vec(o.get("xyz") if o is not None else None),
            "com_rpy": _vec(o.get("rpy") if o is not None else None),
            "inertia": [[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]], [i["ixz"], i["iyz"], i["izz"]]]}
    return {"joints": joints, "links": links}


#: The reference numbers vendored from qibullet 1.4.6's nao.urdf (joints and inertials only).
VENDORED_REFERENCE = Path(__file__).resolve().parent.parent.parent / "data" / "robot" / "qibullet_nao_reference.json"


def load_reference(path=VENDORED_REFERENCE) -> dict:
    """A reference model: a URDF (parsed as XML) or numbers extracted from one (``.json``)."""
    path = Path(path)
    if path.suffix == ".json":
        return json.loads(path.read_text())
    ref = parse_urdf(ET.parse(path).getroot())
    ref["provenance"] = {"file": path.name, "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
                         "source": REFERENCE_SOURCE}
    return ref


@lru_cache(maxsize=None)
def _rot_cached(rpy: tuple) -> np.ndarray:
    return _rot(rpy)


def _rot(rpy):
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _axis_rot(axis, q):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(q) * k + (1 - math.cos(q)) * k @ k


def roles(model: dict, reference: bool) -> dict:
    """Role -> link name: the name of the joint that moves the link (reference names; ours through
    :data:`FIXED_ROLES`), and ``"root:torso"`` for the torso."""
    out = {"root:torso": "torso"}
    for name, j in model["joints"].items():
        role = name if reference else FIXED_ROLES.get(name, name)
        if j["type"] in ("revolute", "continuous") or role in FIXED_ROLES.values():
            out[role] = j["child"]
    return out


def frame_in_torso(model: dict, link: str, q: dict) -> np.ndarray:
    """Position of ``link``'s frame relative to the torso frame, joints at ``q`` (rad, by name)."""
    return frames_in_torso(model, [link], q)[link]


def frames_in_torso(model: dict, links, q: dict) -> dict:
    """Positions of several frames relative to the torso frame, joints at ``q`` (one traversal:
    each link's transform is computed once)."""
    by_child = {j["child"]: (n, j) for n, j in model["joints"].items()}
    memo = {"torso": (np.zeros(3), np.eye(3))}

    def pose(link):
        if link not in memo:
            n, j = by_child[link]
            pos, rot = pose(j["parent"])
            pos = pos + rot @ np.asarray(j["xyz"])
            if any(j["rpy"]):
                rot = rot @ _rot_cached(tuple(j["rpy"]))
            if j["type"] in ("revolute", "continuous"):
                rot = rot @ _axis_rot(j["axis"], q.get(n, 0.0))
            memo[link] = (pos, rot)
        return memo[link]

    return {link: pose(link)[0] for link in links}


def crosscheck(ref: dict, rng=None) -> dict:
    """Every comparison as rows, plus the worst differences (``summary``)."""
    ours = parse_urdf(ET.fromstring(body.urdf_text()))
    rng = np.random.default_rng(0) if rng is None else rng
    r_ours, r_ref = roles(ours, False), roles(ref, True)
    shared = sorted(set(r_ours) & set(r_ref))
    joints = []
    for name in sorted(set(ours["joints"]) & set(ref["joints"])):
        a, b = ours["joints"][name], ref["joints"][name]
        if a["type"] != "revolute":
            continue
        joints.append({"joint": name, "origin_mm": 1000 * float(np.max(np.abs(np.subtract(a["xyz"], b["xyz"])))),
                       "axis_same": bool(np.allclose(a["axis"], b["axis"], atol=1e-3)),
                       "limit_deg": max(abs(math.degrees(a["lower"] - b["lower"])), abs(math.degrees(a["upper"] - b["upper"]))),
                       "effort": (a["effort"], b["effort"]), "velocity": (a["velocity"], b["velocity"])})
    links, unmatched = [], []
    for role in sorted(set(r_ours) | set(r_ref)):
        a = ours["links"].get(r_ours.get(role))
        b = ref["links"].get(r_ref.get(role))
        if max(a["mass"] if a else 0.0, b["mass"] if b else 0.0) <= MASS_CARRYING_KG:
            continue
        if a is None or b is None:
            unmatched.append((role, r_ours.get(role), r_ref.get(role)))
            continue
        ia, ib = np.array(a["inertia"]), np.array(b["inertia"])
        diag = np.diag(ia) / np.diag(ib)
        links.append({"role": role, "ours": r_ours[role], "ref": r_ref[role], "mass": (a["mass"], b["mass"]),
                      "com_mm": 1000 * float(np.linalg.norm(np.subtract(a["com"], b["com"]))),
                      "inertia_diag_ratio": diag.tolist(),
                      "inertia_principal_ratio": (np.linalg.eigvalsh(ia) / np.linalg.eigvalsh(ib)).tolist(),
                      "ref_products_rel": float(np.abs(ib - np.diag(np.diag(ib))).max() / np.diag(ib).max())})
    revolute = [n for n, j in ours["joints"].items() if j["type"] == "revolute" and n in ref["joints"]]
    poses = [{n: 0.0 for n in revolute}]
    for _ in range(RANDOM_POSES):
        poses.append({n: float(rng.uniform(ours["joints"][n]["lower"], ours["joints"][n]["upper"])) for n in revolute})
    dist = np.zeros((len(poses), len(shared)))
    for i, q in enumerate(poses):
        a = frames_in_torso(ours, [r_ours[role] for role in shared], q)
        b = frames_in_torso(ref, [r_ref[role] for role in shared], q)
        dist[i] = [1000 * np.linalg.norm(a[r_ours[role]] - b[r_ref[role]]) for role in shared]
    fk = [{"role": role, "ours": r_ours[role], "ref": r_ref[role], "zero_pose_mm": float(dist[0, k]),
           "max_mm": float(dist[:, k].max())} for k, role in enumerate(shared)]
    ratios = np.concatenate([r["inertia_diag_ratio"] for r in links])
    summary = {"joints": len(joints), "mass_carrying_links_matched": len(links), "unmatched": unmatched,
               "worst_origin_mm": max(r["origin_mm"] for r in joints), "worst_limit_deg": max(r["limit_deg"] for r in joints),
               "worst_actuator_rel": max(max(abs(r["effort"][0] / r["effort"][1] - 1), abs(r["velocity"][0] / r["velocity"][1] - 1))
                                         for r in joints),
               "worst_com_mm": max(r["com_mm"] for r in links), "worst_fk_mm": max(r["max_mm"] for r in fk),
               "fk_frames": len(fk), "fk_poses": len(poses),
               "mass_ours_kg": sum(v["mass"] for v in ours["links"].values()),
               "mass_ref_kg": sum(v["mass"] for v in ref["links"].values()),
               "inertia_ratio_min": float(ratios.min()), "inertia_ratio_median": float(np.median(ratios)),
               "inertia_ratio_max": float(ratios.max())}
    return {"joints": joints, "links": links, "fk": fk, "summary": summary}


def report(ref: dict, out=print) -> dict:
    """Print every comparison of :func:`crosscheck`, each with its source; return the rows."""
    res = crosscheck(ref)
    prov = ref.get("provenance", {})
    ref_src = prov.get("source", REFERENCE_SOURCE)
    out(f"reference: {prov.get('file', '?')} (sha256 {prov.get('sha256', '?')[:16]}...), {ref_src}")
    out(f"ours: replication.robot.body (robot version {body.ROBOT_VERSION}); sources: lengths and limits "
        f"Aldebaran doc; masses {body.MASS_SOURCE}; centres of mass {body.COM_SOURCE}; "
        f"actuators {body.ACTUATOR_SOURCE}; inertias: this replication's primitive shapes")
    out("\njoints (revolute, by name): origin mm | axis | limits deg | effort N m, velocity rad/s ours / ref")
    for r in res["joints"]:
        out(f"  {r['joint']:16s} {r['origin_mm']:7.3f} | {'same' if r['axis_same'] else 'DIFF':4s} | {r['limit_deg']:6.2f}"
            f" | {r['effort'][0]} / {r['effort'][1]}, {r['velocity'][0]} / {r['velocity'][1]}")
    out(f"\nmass-carrying links (> {MASS_CARRYING_KG} kg), by role: mass kg ours ({body.ROBOT_VERSION} table) / "
        "ref | CoM difference mm | inertia diagonal ours (primitive shapes) / ref (SoftBank model) | "
        "ref's largest product of inertia / its largest moment")
    for r in res["links"]:
        ratio = " ".join(f"{x:5.2f}" for x in r["inertia_diag_ratio"])
        out(f"  {r['role']:16s} {r['ours']:10s} {r['ref']:12s} {r['mass'][0]:.4f} / {r['mass'][1]:.4f} "
            f"({100 * (r['mass'][0] / r['mass'][1] - 1):+5.1f} %) | {r['com_mm']:5.2f} | {ratio} | {r['ref_products_rel']:.2f}")
    for role, a, b in res["summary"]["unmatched"]:
        out(f"  UNMATCHED {role}: ours {a}, ref {b}")
    s = res["summary"]
    out(f"\nforward kinematics, frames matched by role, torso frame: zero pose and {s['fk_poses'] - 1} random poses "
        "(seeded), largest distance mm")
    for r in res["fk"]:
        out(f"  {r['role']:28s} {r['ours']:12s} {r['ref']:26s} zero {r['zero_pose_mm']:8.4f}  max {r['max_mm']:8.4f}")
    out(f"\nworst joint-origin difference {s['worst_origin_mm']:.3f} mm; worst limit difference {s['worst_limit_deg']:.2f} deg; "
        f"worst actuator (effort, velocity) difference {100 * s['worst_actuator_rel']:.2f} %")
    out(f"worst centre-of-mass difference {s['worst_com_mm']:.2f} mm over {s['mass_carrying_links_matched']} mass-carrying "
        f"links ({len(s['unmatched'])} unmatched); worst forward-kinematics difference {s['worst_fk_mm']:.4f} mm over "
        f"{s['fk_frames']} frames x {s['fk_poses']} poses")
    out(f"total mass ours {s['mass_ours_kg']:.3f} kg ({body.ROBOT_VERSION} table), ref {s['mass_ref_kg']:.3f} kg; "
        f"inertia diagonal ratio ours / ref: min {s['inertia_ratio_min']:.2f}, median {s['inertia_ratio_median']:.2f}, "
        f"max {s['inertia_ratio_max']:.2f}")
    return res
